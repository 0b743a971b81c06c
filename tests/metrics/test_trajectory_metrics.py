"""Tests of the trajectory metrics against naive per-sample reference loops."""

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn.metrics import (
    demonstration_mean,
    demonstration_median,
    modulation_error,
    smoothness,
    trajectory_error,
)

# --------------------------------------------------------------------------
# Naive references: explicit loops over demonstrations and samples.
# --------------------------------------------------------------------------


def _split(rows, groups):
    """Demonstrations as lists of rows, in order of first appearance."""
    demos = {}
    for row, label in zip(rows, groups, strict=True):
        demos.setdefault(label, []).append(row)
    return list(demos.values())


def _distance(a, b):
    return math.sqrt(sum((float(u) - float(v)) ** 2 for u, v in zip(a, b, strict=True)))


def naive_trajectory_error(y_true, y_pred, groups):
    total = 0.0
    demos_true = _split(y_true, groups)
    demos_pred = _split(y_pred, groups)
    for demo_true, demo_pred in zip(demos_true, demos_pred, strict=True):
        distances = [_distance(a, b) for a, b in zip(demo_true, demo_pred, strict=True)]
        total += sum(distances) / len(demo_true)
    return total / len(demos_true)


def naive_one_trajectory_error(y_true, trajectory, groups):
    total = 0.0
    demos = _split(y_true, groups)
    for demo in demos:
        distances = [_distance(demo[n], trajectory[n]) for n in range(len(demo))]
        total += sum(distances) / len(demo)
    return total / len(demos)


def naive_smoothness(trajectory, groups):
    values = []
    for demo in _split(trajectory, groups):
        steps = 0.0
        for n in range(len(demo) - 1):
            steps += _distance(demo[n + 1], demo[n]) ** 2
        values.append(steps / len(demo))
    return sum(values) / len(values)


def naive_demonstration_mean(y, groups):
    demos = _split(y, groups)
    n_points, n_outputs = len(demos[0]), len(demos[0][0])
    mean = np.zeros((n_points, n_outputs))
    for n in range(n_points):
        for r in range(n_outputs):
            mean[n, r] = sum(demo[n][r] for demo in demos) / len(demos)
    return mean


def sum_of_distances(z, points):
    return sum(_distance(z, p) for p in points)


# --------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------


def _stacked_demos(rng, lengths, n_outputs=2, labels=None):
    """Random demonstrations with given lengths, stacked, and their labels."""
    y = rng.normal(size=(sum(lengths), n_outputs))
    if labels is None:
        labels = np.arange(len(lengths))
    groups = np.repeat(labels, lengths)
    return y, groups


@pytest.fixture
def rng():
    return np.random.default_rng(0)


# --------------------------------------------------------------------------
# trajectory_error
# --------------------------------------------------------------------------


def test_trajectory_error_matches_naive_loop_with_unequal_demos(rng):
    # Labels neither sorted nor starting at 0: only contiguity matters.
    y_true, groups = _stacked_demos(rng, [4, 7, 2], n_outputs=3, labels=[9, 2, 5])
    y_pred = rng.normal(size=y_true.shape)
    expected = naive_trajectory_error(y_true, y_pred, groups)
    assert trajectory_error(y_true, y_pred, groups=groups) == pytest.approx(expected)


def test_trajectory_error_one_trajectory_against_every_demo(rng):
    y_true, groups = _stacked_demos(rng, [6, 6, 6, 6])
    trajectory = rng.normal(size=(6, 2))
    expected = naive_one_trajectory_error(y_true, trajectory, groups)
    assert trajectory_error(y_true, trajectory, groups=groups) == pytest.approx(
        expected
    )
    # Same as predicting the trajectory for every demonstration row by row.
    tiled = np.tile(trajectory, (4, 1))
    assert trajectory_error(y_true, tiled, groups=groups) == pytest.approx(expected)


def test_trajectory_error_one_trajectory_needs_equal_lengths(rng):
    y_true, groups = _stacked_demos(rng, [3, 5, 3])
    with pytest.raises(ValueError, match=r"lengths: \[3, 5\]"):
        trajectory_error(y_true, np.zeros((3, 2)), groups=groups)


def test_trajectory_error_without_groups_is_one_demonstration(rng):
    y_true = rng.normal(size=(10, 2))
    y_pred = rng.normal(size=(10, 2))
    expected = naive_trajectory_error(y_true, y_pred, [0] * 10)
    assert trajectory_error(y_true, y_pred) == pytest.approx(expected)


def test_trajectory_error_groups_irrelevant_for_equal_lengths(rng):
    y_true, groups = _stacked_demos(rng, [5, 5, 5])
    y_pred = rng.normal(size=y_true.shape)
    assert trajectory_error(y_true, y_pred, groups=groups) == pytest.approx(
        trajectory_error(y_true, y_pred)
    )


def test_trajectory_error_1d_equals_single_column(rng):
    y_true, groups = _stacked_demos(rng, [4, 3], n_outputs=1)
    y_pred = rng.normal(size=y_true.shape)
    error_2d = trajectory_error(y_true, y_pred, groups=groups)
    error_1d = trajectory_error(y_true.ravel(), y_pred.ravel(), groups=groups)
    assert error_1d == pytest.approx(error_2d)
    assert error_1d == pytest.approx(
        naive_trajectory_error(y_true, y_pred, groups)
    )
    # A 1-D prediction is one output column, as scikit-learn regressors return.
    mixed = trajectory_error(y_true, y_pred.ravel(), groups=groups)
    assert mixed == pytest.approx(error_2d)


def test_trajectory_error_is_zero_only_on_the_demonstration(rng):
    y_true, groups = _stacked_demos(rng, [4, 4])
    assert trajectory_error(y_true, y_true, groups=groups) == 0.0
    assert trajectory_error(y_true, y_true + 1e-3, groups=groups) > 0.0


@pytest.mark.parametrize(
    "y_true, y_pred, groups, match",
    [
        ([[0.0, np.nan]], [[0.0, 0.0]], None, "NaN"),
        ([[0.0, 0.0]], [[0.0, np.inf]], None, "infinity"),
        ([[0.0, 0.0], [1.0, 1.0]], [[0.0], [1.0]], None, "number of outputs"),
        ([0.0, 1.0], [[0.0, 0.0], [1.0, 1.0]], None, "number of outputs"),
        ([[0.0], [1.0], [2.0]], [[0.0], [1.0], [2.0]], [0, 1], "must have shape"),
        ([[0.0], [1.0], [2.0]], [[0.0], [1.0], [2.0]], [0, 1, 0], "contiguous"),
        ([[0.0], [1.0]], [[0.0], [1.0]], [[0, 0]], "groups must have shape"),
        (np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), None, "dim 3"),
    ],
)
def test_trajectory_error_rejects_bad_input(y_true, y_pred, groups, match):
    with pytest.raises(ValueError, match=match):
        trajectory_error(y_true, y_pred, groups=groups)


# --------------------------------------------------------------------------
# smoothness
# --------------------------------------------------------------------------


def test_smoothness_matches_naive_loop(rng):
    trajectory, groups = _stacked_demos(rng, [5, 1, 8], n_outputs=3, labels=[3, 1, 2])
    expected = naive_smoothness(trajectory, groups)
    assert smoothness(trajectory, groups=groups) == pytest.approx(expected)
    assert smoothness(trajectory) == pytest.approx(
        naive_smoothness(trajectory, [0] * len(trajectory))
    )


def test_smoothness_divides_by_n_not_n_minus_one():
    # Three unit steps over four samples: 3 / 4, as printed in the paper.
    assert smoothness([[0.0], [1.0], [2.0], [3.0]]) == pytest.approx(0.75)


def test_smoothness_never_differences_across_groups(rng):
    first = rng.normal(size=(6, 2))
    second = rng.normal(size=(4, 2)) + 1e3  # a jump that must not count
    stacked = np.vstack([first, second])
    groups = np.repeat([0, 1], [6, 4])
    expected = (smoothness(first) + smoothness(second)) / 2
    assert smoothness(stacked, groups=groups) == pytest.approx(expected)
    assert smoothness(stacked) > 1e4 * expected


def test_smoothness_of_a_single_sample_or_a_constant_is_zero():
    assert smoothness([[1.0, 2.0]]) == 0.0
    assert smoothness(np.ones((5, 3))) == 0.0


def test_smoothness_rejects_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        smoothness([0.0, np.nan])
    with pytest.raises(ValueError, match="contiguous"):
        smoothness([0.0, 1.0, 2.0], groups=["a", "b", "a"])


# --------------------------------------------------------------------------
# modulation_error
# --------------------------------------------------------------------------


def test_modulation_error_matches_naive_loop(rng):
    original = rng.normal(size=(12, 3))
    modulated = original + rng.normal(scale=0.1, size=original.shape)
    expected = sum(
        _distance(a, b) for a, b in zip(original, modulated, strict=True)
    ) / len(original)
    assert modulation_error(original, modulated) == pytest.approx(expected)
    assert modulation_error(original, original) == 0.0


def test_modulation_error_rejects_shape_mismatch():
    with pytest.raises(ValueError, match="same shape"):
        modulation_error(np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="same shape"):
        modulation_error(np.zeros((4, 2)), np.zeros((4, 3)))


# --------------------------------------------------------------------------
# demonstration_mean / demonstration_median
# --------------------------------------------------------------------------


def test_demonstration_mean_matches_naive_loop(rng):
    y, groups = _stacked_demos(rng, [7, 7, 7], n_outputs=3, labels=[4, 0, 8])
    np.testing.assert_allclose(
        demonstration_mean(y, groups), naive_demonstration_mean(y, groups)
    )


def test_demonstration_summaries_keep_1d_shape(rng):
    y, groups = _stacked_demos(rng, [5, 5, 5], n_outputs=1)
    assert demonstration_mean(y.ravel(), groups).shape == (5,)
    assert demonstration_median(y.ravel(), groups).shape == (5,)
    assert demonstration_mean(y, groups).shape == (5, 1)


@pytest.mark.parametrize("summary", [demonstration_mean, demonstration_median])
def test_demonstration_summaries_need_aligned_demos(rng, summary):
    y, groups = _stacked_demos(rng, [5, 6, 5])
    with pytest.raises(ValueError, match=r"lengths \[5, 6\]"):
        summary(y, groups)
    with pytest.raises(ValueError, match="groups is required"):
        summary(y, None)


@pytest.mark.parametrize("n_demos", [4, 7])
def test_geometric_median_of_one_output_is_the_median(rng, n_demos):
    y, groups = _stacked_demos(rng, [9] * n_demos, n_outputs=1)
    expected = np.median(y.reshape(n_demos, 9), axis=0)
    np.testing.assert_allclose(demonstration_median(y.ravel(), groups), expected)
    np.testing.assert_allclose(demonstration_median(y, groups)[:, 0], expected)


@pytest.mark.parametrize("n_outputs", [2, 3])
def test_geometric_median_matches_scipy_minimize(rng, n_outputs):
    n_demos, n_points = 7, 4
    y, groups = _stacked_demos(rng, [n_points] * n_demos, n_outputs=n_outputs)
    median = demonstration_median(y, groups)
    points = y.reshape(n_demos, n_points, n_outputs)
    for n in range(n_points):
        at_step = points[:, n]
        result = minimize(
            sum_of_distances,
            at_step.mean(axis=0),
            args=(at_step,),
            method="Nelder-Mead",
            options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 20000},
        )
        assert sum_of_distances(median[n], at_step) <= result.fun + 1e-9
        np.testing.assert_allclose(median[n], result.x, atol=1e-5)


def test_geometric_median_when_the_mean_is_a_demonstration_point():
    # The iterate starts on a data point that is not the median: the
    # Vardi-Zhang step must move it off without dividing by zero.
    offsets = np.array([0.1, 0.2, 0.3, 0.4])
    cluster = np.column_stack([-np.ones(8), np.concatenate([offsets, -offsets])])
    at_step = np.vstack([[0.0, 0.0], [8.0, 0.0], cluster])
    assert np.allclose(at_step.mean(axis=0), 0.0)
    groups = np.arange(len(at_step))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        median = demonstration_median(at_step, groups)
    result = minimize(
        sum_of_distances, [-0.5, 0.0], args=(at_step,), method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-12},
    )
    assert np.all(np.isfinite(median))
    assert sum_of_distances(median[0], at_step) <= result.fun + 1e-9


def test_geometric_median_close_to_a_demonstration_point_converges():
    # Unit vectors from the origin to the others sum to 1.02 > 1: the median is
    # not the origin but very close to it, where plain Weiszfeld crawls.
    angle = np.arccos(0.01)
    at_step = np.array(
        [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0 * np.cos(angle), 2.0 * np.sin(angle)],
            [3.0 * np.cos(angle), -3.0 * np.sin(angle)],
        ]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        median = demonstration_median(at_step, np.arange(4))
    result = minimize(
        sum_of_distances, [0.01, 0.0], args=(at_step,), method="Nelder-Mead",
        options={"xatol": 1e-12, "fatol": 1e-14},
    )
    assert 0.0 < np.linalg.norm(median[0]) < 0.05
    assert sum_of_distances(median[0], at_step) <= result.fun + 1e-12
    np.testing.assert_allclose(median[0], result.x, atol=1e-6)


def test_geometric_median_converges_on_noisy_demonstrations(rng):
    t = np.linspace(0.0, 1.0, 200)
    figure = np.column_stack([np.sin(np.pi * t), np.cos(np.pi * t), t])
    noise = rng.normal(scale=0.02, size=(8, *figure.shape))
    y = (figure + noise).reshape(-1, 3)
    groups = np.repeat(np.arange(8), 200)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        median = demonstration_median(y, groups)
    points = y.reshape(8, 200, 3)
    # First-order optimality at every time step not on a demonstration point.
    diff = median - points
    dist = np.linalg.norm(diff, axis=2)
    off_points = np.all(dist > 1e-9, axis=0)
    assert off_points.sum() > 100
    unit = diff[:, off_points] / dist[:, off_points, None]
    assert np.all(np.linalg.norm(unit.sum(axis=0), axis=1) < 1e-5)


def test_geometric_median_of_repeated_point_is_that_point():
    # A majority of coinciding demonstrations pins the median on them exactly.
    at_step = np.array([[1.0, 2.0], [1.0, 2.0], [1.0, 2.0], [5.0, -3.0], [0.0, 9.0]])
    median = demonstration_median(at_step, np.arange(5))
    np.testing.assert_array_equal(median, [[1.0, 2.0]])


def test_geometric_median_of_identical_and_collinear_demos(rng):
    y = np.tile(rng.normal(size=(6, 2)), (3, 1))
    groups = np.repeat([0, 1, 2], 6)
    np.testing.assert_array_equal(demonstration_median(y, groups), y[:6])
    # Collinear points: the median is the middle one along the line.
    along = np.array([0.0, 0.3, 2.0, 5.0, 9.0])
    on_line = np.column_stack([along, 2.0 * along])
    median = demonstration_median(on_line, np.arange(5))
    np.testing.assert_allclose(median, [[2.0, 4.0]])


def test_geometric_median_is_the_lower_bound_of_et(rng):
    y, groups = _stacked_demos(rng, [10] * 6, n_outputs=2)
    median = demonstration_median(y, groups)
    best = trajectory_error(y, median, groups=groups)
    assert best <= trajectory_error(y, demonstration_mean(y, groups), groups=groups)
    for _ in range(20):
        other = median + rng.normal(scale=0.05, size=median.shape)
        assert best <= trajectory_error(y, other, groups=groups) + 1e-12


def test_geometric_median_warns_when_not_converged(rng):
    y, groups = _stacked_demos(rng, [3] * 6, n_outputs=2)
    with pytest.warns(ConvergenceWarning, match="max_iter=1"):
        median = demonstration_median(y, groups, max_iter=1, tol=0.0)
    assert np.all(np.isfinite(median))


def test_geometric_median_rejects_bad_parameters(rng):
    y, groups = _stacked_demos(rng, [3, 3])
    with pytest.raises(ValueError, match="max_iter"):
        demonstration_median(y, groups, max_iter=0)
    with pytest.raises(ValueError, match="tol"):
        demonstration_median(y, groups, tol=-1.0)
