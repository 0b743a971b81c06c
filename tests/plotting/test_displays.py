"""The displays draw what they are given, with labels, units and outside legends."""

import subprocess
import sys

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import FMPEC, EnvironmentClassifier, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.export import export_model, load_evaluator
from t2fmp_sklearn.plotting import (
    EnvironmentDisplay,
    TrajectoryDisplay,
    VelocityProfileDisplay,
)
from t2fmp_sklearn.plotting._base import axis_label, derived_unit
from t2fmp_sklearn.primitives import TrajectoryModulator


@pytest.fixture(autouse=True)
def _headless():
    """Draw with Agg, and close every figure a test opened."""
    matplotlib.use("Agg")
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def letter():
    X, y, groups = make_letter_demos("G", n_demos=4, n_points=60, random_state=0)
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    return X, y, groups, model


def _outside(fig, ax, legend):
    """Whether the legend lies right of the axes, off the data."""
    fig.canvas.draw()
    return legend.get_window_extent().x0 >= ax.get_window_extent().x1


def _labels(ax):
    return ax.get_legend_handles_labels()[1]


def test_path_view_draws_each_demonstration_the_reproduction_and_the_band(letter):
    X, y, groups, model = letter
    inputs = np.linspace(0, 2, 80)[:, None]
    display = TrajectoryDisplay.from_estimator(
        model, X, y, groups=groups, inputs=inputs, output_unit="cm", name="T2FMP"
    )
    assert len(display.demonstration_lines_) == 4
    np.testing.assert_allclose(display.line_.get_xydata(), model.predict(inputs))
    assert display.band_, "a T2FMP has a band"
    assert (display.ax_.get_xlabel(), display.ax_.get_ylabel()) == ("x [cm]", "y [cm]")
    labels = _labels(display.ax_)
    assert {"demonstrations (4)", "T2FMP", "±1.96σ band"} <= set(labels)
    assert _outside(display.figure_, display.ax_, display.ax_.get_legend())


def test_band_is_the_predicted_std_times_n_std(letter):
    X, y, groups, model = letter
    inputs = np.linspace(0, 2, 50)[:, None]
    mean, std = model.predict(inputs, return_std=True)
    display = TrajectoryDisplay.from_estimator(
        model, inputs, inputs=inputs, kind="time", n_std=1.96, input_unit="s"
    )
    assert len(display.ax_) == 2
    assert display.ax_[-1].get_xlabel() == "t [s]"
    for r, band in enumerate(display.band_):
        vertices = band.get_paths()[0].vertices[:, 1]
        assert vertices.min() == pytest.approx((mean[:, r] - 1.96 * std[:, r]).min())
        assert vertices.max() == pytest.approx((mean[:, r] + 1.96 * std[:, r]).max())


def test_via_points_of_a_modulator_are_drawn_and_labelled(letter):
    X, y, groups, model = letter
    via_in, via_out = np.array([[0.5], [1.5]]), np.array([[0.0, 1.0], [2.0, np.nan]])
    modulator = TrajectoryModulator(
        FrozenEstimator(model), via_inputs=via_in, via_outputs=via_out
    ).fit(X, y, groups=groups)
    display = TrajectoryDisplay.from_estimator(modulator, X, kind="time")
    x_markers = display.via_points_[0].get_xydata()
    np.testing.assert_array_equal(x_markers, np.c_[via_in, via_out[:, 0]])
    assert "via-points" in _labels(display.ax_[0])
    velocity = VelocityProfileDisplay.from_estimator(modulator, X[groups == 0])
    assert "via-point times" in _labels(velocity.ax_[0])


def test_three_outputs_draw_a_3d_path_without_a_band(letter):
    X, y, groups, _ = letter
    y3 = np.c_[y, 0.1 * y[:, 0]]
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y3, groups=groups)
    display = TrajectoryDisplay.from_estimator(
        model, X, y3, groups=groups, output_names=["x", "y", "z"], output_unit="m"
    )
    assert display.ax_.name == "3d"
    assert display.ax_.get_zlabel() == "z [m]"
    assert display.band_ == []
    with pytest.raises(ValueError, match="3-D axes"):
        TrajectoryDisplay.from_estimator(model, X, ax=plt.figure().add_subplot())


def test_an_exported_evaluator_is_drawn_without_a_band(letter, tmp_path):
    X, y, groups, model = letter
    export_model(model, tmp_path / "g.npz")
    evaluator = load_evaluator(tmp_path / "g.npz")
    display = TrajectoryDisplay.from_estimator(evaluator, X, kind="time")
    assert display.band_ == []
    np.testing.assert_allclose(
        display.line_[0].get_ydata(),
        model.predict(np.linspace(X.min(), X.max(), 500)[:, None])[:, 0],
    )


def test_wrong_shapes_and_kinds_are_errors(letter):
    X, y, groups, model = letter
    with pytest.raises(ValueError, match="3 output names given for 2"):
        TrajectoryDisplay.from_estimator(model, X, output_names=["x", "y", "z"])
    with pytest.raises(ValueError, match="kind"):
        TrajectoryDisplay.from_estimator(model, X, kind="phase")
    with pytest.raises(ValueError, match="one input"):
        TrajectoryDisplay.from_estimator(model, np.c_[X, X])
    display = TrajectoryDisplay(inputs=X[:5], trajectory=y[:5, :1])
    with pytest.raises(ValueError, match="2 or 3 outputs"):
        display.plot(kind="path")


def test_velocity_profile_is_the_norm_of_the_analytic_derivatives(letter):
    X, y, groups, model = letter
    t = np.linspace(0, 2, 120)[:, None]
    _, velocity, acceleration = model.predict_derivatives(t, order=2)
    display = VelocityProfileDisplay.from_estimator(
        model, t, output_unit="m", input_unit="s", name="T2FMP"
    )
    speed_line, acceleration_line = display.lines_
    np.testing.assert_allclose(
        speed_line.get_ydata(), np.linalg.norm(velocity[:, :, 0], axis=1)
    )
    np.testing.assert_allclose(
        acceleration_line.get_ydata(), np.linalg.norm(acceleration[..., 0, 0], axis=1)
    )
    assert [ax.get_ylabel() for ax in display.ax_] == [
        "speed [m/s]",
        "acceleration [m/s²]",
    ]
    # A second estimator on the same axes: one more curve on each.
    VelocityProfileDisplay.from_estimator(model, t, ax=display.ax_, name="again")
    assert [len(ax.get_lines()) for ax in display.ax_] == [2, 2]
    speed_only = VelocityProfileDisplay.from_estimator(model, t, kind="speed")
    assert speed_only.ax_.get_ylabel() == "speed"
    # An estimator without analytic derivatives is refused by name.
    from sklearn.linear_model import LinearRegression

    linear = LinearRegression().fit(t, model.predict(t))
    with pytest.raises(TypeError, match="predict_derivatives"):
        VelocityProfileDisplay.from_estimator(linear, t)


def test_units_of_labels_and_derivatives():
    assert axis_label("x", "m") == "x [m]"
    assert axis_label("x", None) == "x"
    assert derived_unit("m", "s", 1) == "m/s"
    assert derived_unit("m", "s", 2) == "m/s²"
    assert derived_unit(None, "s", 2) == "1/s²"  # positions without a unit
    assert derived_unit("m", None, 1) is None


@pytest.fixture(scope="module")
def ring():
    cloud = make_point_cloud("ring", 800, random_state=0)
    return cloud, EnvironmentClassifier(12, random_state=0).fit(cloud)


def test_environment_boundary_is_the_level_one_of_score_samples(ring):
    cloud, env = ring
    path = np.c_[np.linspace(-1.5, 1.5, 40), np.zeros(40)]
    display = EnvironmentDisplay.from_estimator(env, cloud, path=path, resolution=50)
    xs, ys = display.grid
    k, j = 10, 37
    assert display.gamma[k, j] == pytest.approx(env.score_samples([[xs[j], ys[k]]])[0])
    assert list(display.boundary_.levels) == [1.0]
    # The segments of the path with Γ < 1 at an end are marked, and only those.
    gamma = env.score_samples(path)
    expected = np.flatnonzero(np.minimum(gamma[:-1], gamma[1:]) < 1.0)
    assert len(display.not_free_) == expected.size > 0
    labels = _labels(display.ax_)
    assert "Γ < 1 at a sample" in labels and "Γ = 1 (boundary)" in labels
    assert _outside(display.figure_, display.ax_, display.ax_.get_legend())


def test_fmpec_path_is_drawn_by_its_certificate():
    t = np.linspace(0.0, 1.0, 60)
    X = np.tile(t, 3)[:, None]
    y = np.concatenate(
        [np.c_[4 * t - 2, 0.3 * np.sin(np.pi * t) + e] for e in (-0.02, 0.0, 0.02)]
    )
    disk = 0.5 * make_point_cloud("disk", 600, random_state=0)
    fmpec = FMPEC(
        Type2FuzzyRegressor(6, random_state=0),
        EnvironmentClassifier(10, random_state=0),
        cloud=disk,
        origin=[0.0, 1.5],
    ).fit(X, y, groups=np.repeat([0, 1, 2], 60))
    assert fmpec.converged_
    display = EnvironmentDisplay.from_estimator(fmpec, resolution=60)
    np.testing.assert_array_equal(display.line_.get_xydata(), fmpec.trajectory_)
    assert display.not_free_ == []
    assert "FMPEC: certified free" in _labels(display.ax_)
    assert "learnt path" in _labels(display.ax_)


def test_3d_scene_draws_the_boundary_on_slices_through_the_cloud():
    cloud = make_point_cloud("sphere", 800, random_state=0)
    env = EnvironmentClassifier(12, random_state=0).fit(cloud)
    path = np.c_[np.linspace(-2, 2, 30), np.zeros(30), np.zeros(30)]
    display = EnvironmentDisplay.from_estimator(
        env, cloud, path=path, n_slices=4, resolution=30, output_unit="m"
    )
    assert display.ax_.name == "3d"
    heights = display.grid[2]
    assert heights.size == 4 and np.all(np.abs(heights) < 1.2)
    assert len(display.boundary_) == 4  # every slice crosses the sphere's Γ = 1
    assert display.ax_.get_zlabel() == "z [m]"
    with pytest.raises(ValueError, match="3-D axes"):
        display.plot(ax=plt.figure().add_subplot())


def test_matplotlib_is_imported_only_to_draw():
    code = (
        "import sys, t2fmp_sklearn.plotting as p; p.TrajectoryDisplay; "
        "print('matplotlib' in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


def test_missing_matplotlib_names_the_plot_extra(letter, monkeypatch):
    X, y, groups, model = letter
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match=r"t2fmp-sklearn\[plot\]"):
        TrajectoryDisplay.from_estimator(model, X)
