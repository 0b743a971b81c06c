"""Tests of ProMPRegressor and DMPRegressor (wrapping movement_primitives)."""

import pickle
import sys
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from t2fmp_sklearn.baselines import DMPRegressor, GMRRegressor, ProMPRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import refinement_test, trajectory_error

pytest.importorskip("movement_primitives")

ESTIMATORS = [ProMPRegressor, DMPRegressor]


@pytest.fixture(scope="module")
def letter():
    """Five demonstrations of G on a 100-point grid (t = 0 ... 1.98)."""
    return make_letter_demos("G", n_demos=5, n_points=100, random_state=0)


@pytest.fixture(scope="module")
def promp(letter):
    return ProMPRegressor().fit(*letter)


def _extent(y):
    return float(np.max(np.ptp(y, axis=0)))


# The DMP starts at rest and the generated letters do not: it lags their first
# stroke (on the PbDlib letters it reproduces within 1.0x GMR's Et,
# benchmarks/results/table_4_methods.md).
@pytest.mark.parametrize(
    "Estimator, bound", [(ProMPRegressor, 1.1), (DMPRegressor, 1.2)]
)
def test_reproduction_is_as_close_as_gmr(letter, Estimator, bound):
    X, y, groups = letter
    query = X[:100]
    gmr = GMRRegressor(8, random_state=0).fit(X, y)
    reference = trajectory_error(y, gmr.predict(query), groups=groups)
    model = Estimator().fit(X, y, groups)
    error = trajectory_error(y, model.predict(query), groups=groups)
    assert error <= bound * reference


@pytest.mark.parametrize("Estimator", ESTIMATORS)
def test_reproduction_is_c2(letter, Estimator):
    X, y, groups = letter
    model = Estimator().fit(X, y, groups)
    result = refinement_test(model.predict, 0.0, 1.98, n_points=400, factor=4)
    assert 3.5 < result["velocity_ratio"] < 4.5
    assert 3.5 < result["acceleration_ratio"] < 4.5


def test_promp_via_points_are_met_and_the_original_kept(letter, promp):
    X, y, _ = letter
    before = promp.predict(X[:100])
    via_t = np.array([[0.3], [1.01], [1.7]])
    via_y = np.array([[2.0, -4.0], [5.0, 1.0], [-6.0, 3.0]])
    modulated = promp.modulate(via_t, via_y)
    assert np.max(np.abs(modulated.predict(via_t) - via_y)) <= 1e-3 * _extent(y)
    assert_allclose(promp.predict(X[:100]), before, rtol=0, atol=0)
    assert modulated.get_params() == promp.get_params()
    # The band shrinks at the via-points.
    _, std = modulated.predict(via_t, return_std=True)
    _, prior_std = promp.predict(via_t, return_std=True)
    assert np.all(std < 0.05 * prior_std)


def test_promp_nan_via_outputs_are_left_free(letter, promp):
    via_t = np.array([[0.5]])
    free = promp.modulate(via_t, [[3.0, np.nan]])
    # Gaussian conditioning on the first output alone: the second follows its
    # prior correlation with the first, ξ₁ = μ₁ + Σ₁₀/Σ₀₀ (3 − μ₀).
    phase = promp._phase(via_t[:, 0])
    cov = promp.promp_.cov_trajectory(np.append(phase, 1.0))  # dims-major
    mean = promp.predict(via_t)[0]
    expected = mean[1] + cov[2, 0] / cov[0, 0] * (3.0 - mean[0])
    assert_allclose(free.predict(via_t)[0], [3.0, expected], rtol=1e-5, atol=1e-6)


def test_promp_std_and_outside_the_range(letter, promp):
    X, _, _ = letter
    mean, std = promp.predict(X[:100], return_std=True)
    assert mean.shape == std.shape == (100, 2)
    assert np.all(std > 0)
    # Outside the demonstrated times the phase is clamped: the ends are held.
    assert_allclose(promp.predict([[-1.0], [5.0]]), promp.predict([[0.0], [1.98]]))


def test_dmp_derivatives_are_the_splines(letter):
    X, y, groups = letter
    dmp = DMPRegressor().fit(X, y, groups)
    t = np.array([[0.31], [1.11]])  # between the rollout's samples
    value, velocity, acceleration = dmp.predict_derivatives(t)
    h = 1e-4
    step = dmp.predict(t + h) - dmp.predict(t - h)
    assert_allclose(velocity[:, :, 0], step / (2 * h), rtol=1e-4, atol=1e-4)
    curvature = dmp.predict(t + h) - 2 * value + dmp.predict(t - h)
    assert_allclose(acceleration[:, :, 0, 0], curvature / h**2, rtol=1e-3, atol=1e-2)
    with pytest.raises(ValueError, match="return_std"):
        dmp.predict(t, return_std=True)


def test_dmp_obstacle_coupling_moves_the_path_away(letter):
    from movement_primitives.dmp import CouplingTermObstacleAvoidance2D

    X, y, groups = letter
    dmp = DMPRegressor().fit(X, y, groups)
    path = dmp.predict(X[:100])
    obstacle = path[50] + [0.3, 0.0]
    coupled = dmp.avoid(CouplingTermObstacleAvoidance2D(obstacle))
    new_path = coupled.predict(X[:100])
    distance = np.min(np.linalg.norm(path - obstacle, axis=1))
    assert np.min(np.linalg.norm(new_path - obstacle, axis=1)) > distance
    assert_allclose(dmp.predict(X[:100]), path)  # the original is kept
    with pytest.raises(TypeError, match="coupling"):
        dmp.avoid(object())


@pytest.mark.parametrize("Estimator", ESTIMATORS)
def test_estimator_conventions_on_time_inputs(letter, Estimator):
    """What the generic checks test, on one time column (they use several)."""
    X, y, groups = letter
    model = Estimator()
    with pytest.raises(NotFittedError):
        model.predict(X[:5])
    assert model.fit(X, y, groups) is model
    assert model.n_features_in_ == 1
    prediction = model.predict(X[:100])
    # Idempotent, independent of the row order, pickled and cloned.
    assert_allclose(clone(model).fit(X, y, groups).predict(X[:100]), prediction)
    order = np.random.default_rng(0).permutation(X.shape[0])
    shuffled = clone(model).fit(X[order], y[order], groups[order])
    assert_allclose(shuffled.predict(X[:100]), prediction, atol=1e-8 * _extent(y))
    restored = pickle.loads(pickle.dumps(model))
    assert_allclose(restored.predict(X[:100]), prediction)
    # Subsets and lists predict the same; a 1-D y gives 1-D predictions.
    assert_allclose(model.predict(X[10:20]), prediction[10:20], atol=1e-10)
    assert_allclose(model.predict(X[:100].tolist()), prediction)
    single = clone(model).fit(X, y[:, 0], groups)
    assert single.predict(X[:3]).shape == (3,)


@pytest.mark.parametrize("Estimator", ESTIMATORS)
def test_bad_inputs_are_refused_with_clear_errors(letter, Estimator):
    X, y, groups = letter
    with pytest.raises(ValueError, match="one column"):
        Estimator().fit(np.hstack([X, X]), y, groups)
    bad = X.copy()
    bad[3, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        Estimator().fit(bad, y, groups)
    with pytest.raises(ValueError, match="groups"):
        Estimator().fit(X, y, groups[:-1])
    fitted = Estimator().fit(X, y, groups)
    with pytest.raises(ValueError, match="features"):
        fitted.predict(np.hstack([X, X]))


def test_missing_package_names_the_extra(letter, monkeypatch):
    monkeypatch.setitem(sys.modules, "movement_primitives", None)
    with pytest.raises(ImportError, match=r"t2fmp-sklearn\[baselines\]"):
        ProMPRegressor().fit(*letter)


def test_promp_predictions_are_the_packages_trajectories(letter, promp):
    X, _, _ = letter
    phase = np.linspace(0.0, 1.0, 100)
    mean, std = promp.predict(X[:100], return_std=True)
    standard_mean = promp.promp_.mean_trajectory(phase)
    standard_var = promp.promp_.var_trajectory(phase)
    assert_allclose(mean, promp.output_offset_ + promp.output_scale_ * standard_mean)
    assert_allclose(std, promp.output_scale_ * np.sqrt(standard_var), rtol=1e-7)


@pytest.mark.parametrize("n_via", [60, 100, 200])
def test_promp_conditions_stably_through_many_of_its_own_points(letter, promp, n_via):
    X, y, _ = letter
    extent = _extent(y)
    times = np.linspace(0.0, 1.98, n_via)[:, None]
    dense = np.linspace(0.0, 1.98, 500)[:, None]
    # A trajectory of the primitive: one of its weight samples, through the
    # package's own sampler at the via-phases.
    rng = np.random.RandomState(n_via)
    phases = np.append(times[:, 0] / 1.98, 1.0)
    sample = promp.promp_.sample_trajectories(phases, 1, rng)[0, :-1]
    for target in (
        promp.predict(times),
        promp.output_offset_ + promp.output_scale_ * sample,
    ):
        modulated = promp.modulate(times, target)
        assert np.max(np.abs(modulated.predict(times) - target)) <= 1e-3 * extent
        path, std = modulated.predict(dense, return_std=True)
        assert np.all(np.isfinite(std))
        assert np.max(np.abs(path)) <= 2.0 * np.max(np.abs(y))


def test_promp_refuses_conflicting_via_points_and_merges_repeated_ones(promp):
    with pytest.raises(ValueError, match="Conflicting via-points \\[0, 2\\]"):
        promp.modulate([[0.5], [1.0], [0.5]], [[1.0, 2.0], [0.0, 0.0], [1.5, 2.0]])
    repeated = promp.modulate(
        [[0.5], [1.0], [0.5]], [[1.0, 2.0], [0.0, 0.0], [1.0, 2.0]]
    )
    once = promp.modulate([[0.5], [1.0]], [[1.0, 2.0], [0.0, 0.0]])
    assert_allclose(repeated.predict([[0.3], [0.5]]), once.predict([[0.3], [0.5]]))
    # A free output does not conflict with an asked one.
    both = promp.modulate([[0.5], [0.5]], [[1.0, np.nan], [np.nan, 2.0]])
    assert_allclose(both.predict([[0.5]]), [[1.0, 2.0]], atol=1e-6)


def test_promp_is_the_same_in_any_output_units_and_offsets(letter, promp):
    X, y, groups = letter
    base = promp.predict(X[:100])
    for factor, offset in ((1.0, 1e3), (1e300, 0.0), (1e-300, 0.0)):
        moved = ProMPRegressor().fit(X, factor * y + offset, groups)
        mean, std = moved.predict(X[:100], return_std=True)
        assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))
        assert np.max(np.abs((mean - offset) / factor - base)) <= 1e-3 * _extent(y)
        via = moved.modulate([[1.0]], [[factor * 2.0 + offset, np.nan]])
        assert_allclose(via.predict([[1.0]])[0, 0], factor * 2.0 + offset, rtol=1e-6)


def test_promp_validates_y_and_its_groups(letter):
    X, y, groups = letter
    with_none = y.astype(object)
    with_none[3, 0] = None
    with pytest.raises(ValueError, match="finite"):
        ProMPRegressor().fit(X, with_none, groups)
    with pytest.raises(ValueError, match="at least 2 samples"):
        ProMPRegressor().fit(X, y, np.arange(X.shape[0]))
    lonely = groups.copy()
    lonely[0] = 99
    with pytest.raises(ValueError, match="at least 2 samples"):
        ProMPRegressor().fit(X, y, lonely)


def test_promp_sizes_are_bounded_before_allocation():
    import tracemalloc

    t = np.linspace(0.0, 1.0, 100_000)[:, None]
    y = np.column_stack([np.sin(t[:, 0]), np.cos(t[:, 0])])
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match="Resample"):
            ProMPRegressor().fit(t, y)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 100 * 2**20
    with pytest.raises(ValueError, match="n_weights_per_dim"):
        ProMPRegressor(n_weights_per_dim=201).fit(t[::1000], y[::1000])
    with pytest.raises(ValueError, match="at most 100"):
        ProMPRegressor(n_weights_per_dim=150).fit(t[::1000], y[::1000])


@pytest.mark.parametrize("Estimator", ESTIMATORS)
def test_demonstrations_of_different_durations_give_the_synchronised_shape(
    letter, Estimator
):
    X, y, groups = letter
    durations = np.array([0.6, 0.8, 1.0, 1.3, 1.7])[groups]
    stretched = X * durations[:, None]
    phase = np.linspace(0.0, 1.0, 300)[:, None]
    synchronised = Estimator().fit(X, y, groups).predict(phase * X.max())
    varied = Estimator().fit(stretched, y, groups).predict(phase * stretched.max())
    assert np.max(np.abs(varied - synchronised)) <= 0.01 * _extent(y)


def test_dmp_holds_its_end_state_beyond_the_rollout(letter):
    X, y, groups = letter
    dmp = DMPRegressor().fit(X, y, groups)
    start, end = dmp.predict([[X.min()], [X.max()]])
    far = dmp.predict([[-5.0], [-1.0], [3.0], [50.0]])
    assert_allclose(far, [start, start, end, end])
    assert np.all(np.abs(far) <= np.max(np.abs(y)))
    _, velocity, acceleration = dmp.predict_derivatives([[-1.0], [3.0]])
    assert_allclose(velocity, 0.0)
    assert_allclose(acceleration, 0.0)
    assert dmp.rollout_[0][-1] == pytest.approx(X.max())


@pytest.mark.parametrize(
    "time_factor, time_offset, output_factor",
    [(1e150, 0.0, 1.0), (1e-150, 0.0, 1.0), (1.0, 1e6, 1.0), (1.0, 0.0, 1e300)],
)
def test_dmp_is_the_same_in_any_units_and_offsets(
    letter, time_factor, time_offset, output_factor
):
    X, y, groups = letter
    query = X[:100]
    base = DMPRegressor().fit(X, y, groups).predict(query)
    moved = DMPRegressor().fit(X * time_factor + time_offset, y * output_factor, groups)
    result = moved.predict(query * time_factor + time_offset) / output_factor
    assert np.all(np.isfinite(result))
    assert np.max(np.abs(result - base)) <= 1e-6 * _extent(y)


@pytest.mark.parametrize("Estimator", ESTIMATORS)
def test_times_that_lost_their_precision_are_refused(letter, Estimator):
    X, y, groups = letter
    with pytest.raises(ValueError, match="float resolution"):
        Estimator().fit(X + 1e15, y, groups)
    # Times with a moderate offset keep their precision.
    assert np.all(np.isfinite(Estimator().fit(X + 1e6, y, groups).predict(X + 1e6)))
    with pytest.raises(ValueError, match="at least 2 samples"):
        Estimator().fit(X, y, np.arange(X.shape[0]))


def test_dmp_rollout_length_is_bounded_before_allocation(letter):
    import tracemalloc

    X, y, groups = letter
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match="1000000 steps"):
            DMPRegressor(dt=1e-12).fit(X, y, groups)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20
    with pytest.raises(ValueError, match="half"):
        DMPRegressor(dt=5.0).fit(X, y, groups)
    fine = DMPRegressor(dt=0.002).fit(X, y, groups)
    assert fine.rollout_[0].size == pytest.approx(1.98 / 0.002 + 1, abs=1)


def test_dmp_is_saved_by_skops(letter):
    sio = pytest.importorskip("skops.io")
    from movement_primitives.dmp import CouplingTermObstacleAvoidance2D

    X, y, groups = letter
    dmp = DMPRegressor().fit(X, y, groups)
    coupled = dmp.avoid(CouplingTermObstacleAvoidance2D(dmp.predict(X[50:51])[0]))
    for model in (dmp, coupled):
        data = sio.dumps(model)
        restored = sio.loads(data, trusted=sio.get_untrusted_types(data=data))
        assert_allclose(restored.predict(X[:100]), model.predict(X[:100]), rtol=0)
        assert_allclose(
            restored.primitive().get_weights(), model.primitive().get_weights()
        )


def test_dmp_without_groups_learns_the_mean_at_repeated_times(letter):
    X, y, groups = letter
    stacked = DMPRegressor().fit(X, y)  # one demonstration, each time 5 times
    grouped = DMPRegressor().fit(X, y, groups)
    query = X[:100]
    assert np.max(np.abs(stacked.predict(query) - grouped.predict(query))) <= (
        1e-9 * _extent(y)
    )


def test_derived_estimators_keep_the_feature_names(letter):
    pd = pytest.importorskip("pandas")
    from movement_primitives.dmp import CouplingTermObstacleAvoidance2D

    X, y, groups = letter
    frame = pd.DataFrame({"t": X[:, 0]})
    promp = ProMPRegressor().fit(frame, y, groups)
    dmp = DMPRegressor().fit(frame, y, groups)
    derived = [
        promp.modulate([[1.0]], [[0.0, 0.0]]),
        dmp.avoid(CouplingTermObstacleAvoidance2D(np.array([50.0, 50.0]))),
    ]
    for model in derived:
        assert list(model.feature_names_in_) == ["t"]
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert model.predict(frame[:3]).shape == (3, 2)
