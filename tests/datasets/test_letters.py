"""Tests of the synthetic letter demonstrations."""

from itertools import combinations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from t2fmp_sklearn.datasets import LETTERS, make_letter_demos
from t2fmp_sklearn.datasets._letters import _random_time_warp

NO_VARIATION = {"noise": 0.0, "time_warp": 0.0, "deformation": 0.0}


def _demos(y, groups):
    """Split stacked outputs into an array of shape (n_demos, n_points, 2)."""
    n_demos = groups.max() + 1
    return y.reshape(n_demos, -1, y.shape[1])


def test_the_letters_of_the_paper_are_available():
    assert set("ABCDEFGPQRT") <= set(LETTERS)
    assert list(LETTERS) == sorted(LETTERS)


@pytest.mark.parametrize("letter", ["A", "Q", "T"])
@pytest.mark.parametrize(
    ("n_demos", "n_points", "duration"), [(3, 50, 1.0), (1, 2, 4.0)]
)
def test_shapes_dtypes_time_grid_and_groups(letter, n_demos, n_points, duration):
    X, y, groups = make_letter_demos(
        letter, n_demos, n_points, duration=duration, random_state=0
    )
    n_samples = n_demos * n_points
    assert X.shape == (n_samples, 1) and y.shape == (n_samples, 2)
    assert groups.shape == (n_samples,)
    assert X.dtype == np.float64 and y.dtype == np.float64
    assert np.issubdtype(groups.dtype, np.integer)
    # Contiguous blocks 0, 0, ..., 1, 1, ... of n_points each.
    np.testing.assert_array_equal(groups, np.repeat(np.arange(n_demos), n_points))
    for h in range(n_demos):
        np.testing.assert_allclose(
            X[groups == h, 0], np.arange(n_points) * duration / n_points
        )
    assert np.all(np.isfinite(y))


def test_default_grid_is_the_2dletters_time_step():
    X, _, groups = make_letter_demos("B", n_demos=2, random_state=0)
    t = X[groups == 1, 0]
    assert t.size == 200
    np.testing.assert_allclose(np.diff(t), 0.01)
    assert t[0] == 0.0


def test_same_seed_same_demos_and_other_seed_other_demos():
    first = make_letter_demos("E", n_demos=4, random_state=7)
    second = make_letter_demos("E", n_demos=4, random_state=7)
    other = make_letter_demos("E", n_demos=4, random_state=8)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.allclose(first[1], other[1])


def test_no_variation_gives_identical_demos_through_the_stroke_ends():
    _, y, groups = make_letter_demos("R", n_demos=5, random_state=0, **NO_VARIATION)
    demos = _demos(y, groups)
    for demo in demos[1:]:
        np.testing.assert_array_equal(demo, demos[0])
    # The clamped spline starts and ends at the first and last control points of R.
    np.testing.assert_allclose(demos[0, 0], [-6, -9], atol=1e-9)
    np.testing.assert_allclose(demos[0, -1], [7, -9.5], atol=1e-9)


@pytest.mark.parametrize("amount", ["noise", "time_warp", "deformation"])
def test_each_variation_alone_makes_demos_differ(amount):
    params = {**NO_VARIATION, amount: 0.05}
    _, y, groups = make_letter_demos("D", n_demos=4, random_state=0, **params)
    demos = _demos(y, groups)
    for a, b in combinations(demos, 2):
        assert np.max(np.linalg.norm(a - b, axis=1)) > 0.05


def test_noise_is_additive_gaussian_with_the_given_std():
    common = {"time_warp": 0.05, "deformation": 0.05, "random_state": 3}
    _, clean, _ = make_letter_demos("G", n_demos=10, noise=0.0, **common)
    _, noisy, _ = make_letter_demos("G", n_demos=10, noise=0.3, **common)
    # The other variations use the same random draws, so only the noise differs.
    residual = noisy - clean
    assert abs(residual.std() - 0.3) < 0.02
    assert abs(residual.mean()) < 0.02


def test_constant_pen_speed_without_variation():
    # A smooth letter without corners: equal arc-length steps between samples.
    _, y, _ = make_letter_demos("O", n_demos=1, n_points=300, **NO_VARIATION)
    steps = np.linalg.norm(np.diff(y, axis=0), axis=1)
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-2)


def test_time_warp_changes_timing_but_not_the_traced_shape():
    X, y, groups = make_letter_demos(
        "G", n_demos=6, random_state=0, noise=0.0, deformation=0.0, time_warp=0.05
    )
    _, reference, _ = make_letter_demos("G", n_demos=1, n_points=20000, **NO_VARIATION)
    tree = cKDTree(reference)
    distance, _ = tree.query(y)
    # Every warped sample lies on the un-warped curve...
    assert distance.max() < 0.01
    # ...and the same grid of times is used by every demonstration...
    t = X[groups == 0, 0]
    for h in range(1, 6):
        np.testing.assert_array_equal(X[groups == h, 0], t)
    # ...but the landmark halfway along the stroke is reached at different times.
    landmark = reference[len(reference) // 2]
    times = [
        t[np.argmin(np.linalg.norm(demo - landmark, axis=1))]
        for demo in _demos(y, groups)
    ]
    assert np.ptp(times) >= 0.03


@pytest.mark.parametrize("time_warp", [0.0, 0.05, 1.0, 5.0])
def test_time_warp_is_strictly_increasing_from_0_to_1(time_warp):
    phase = np.linspace(0.0, 1.0, 101)
    rng = np.random.RandomState(0)
    for _ in range(20):
        warped = _random_time_warp(phase, time_warp, rng.standard_normal(2))
        assert warped[0] == 0.0 and warped[-1] == pytest.approx(1.0)
        assert np.all(np.diff(warped) > 0)
        if time_warp == 0.0:
            np.testing.assert_allclose(warped, phase, atol=1e-12)


def test_letters_differ_from_one_another():
    curves = {
        letter: make_letter_demos(letter, n_demos=1, n_points=100, **NO_VARIATION)[1]
        for letter in LETTERS
    }
    for a, b in combinations(LETTERS, 2):
        # Mean distance between the two strokes at equal phase, in position units.
        assert np.linalg.norm(curves[a] - curves[b], axis=1).mean() > 1.0, (a, b)


@pytest.mark.parametrize("letter", LETTERS)
def test_letters_fill_the_2dletters_box(letter):
    _, y, _ = make_letter_demos(letter, n_demos=1, **NO_VARIATION)
    assert np.all(np.abs(y) <= 10.5)
    assert np.ptp(y[:, 1]) > 15.0


@pytest.mark.parametrize("letter", list("AGEBFQPRT"))
def test_letter_size_matches_the_real_demonstrations(data_file, letter):
    from scipy.io import loadmat

    demos = loadmat(data_file(f"2Dletters/{letter}.mat"))["demos"]
    real = np.hstack([demos[0, i]["pos"][0, 0] for i in range(demos.shape[1])]).T
    _, ours, _ = make_letter_demos(letter, n_demos=1, **NO_VARIATION)
    ratio = np.ptp(ours, axis=0) / np.ptp(real, axis=0)
    assert np.all((ratio > 0.7) & (ratio < 1.4)), ratio


def test_as_frame_holds_the_same_values_in_long_format():
    X, y, groups = make_letter_demos("P", n_demos=3, n_points=20, random_state=1)
    frame = make_letter_demos(
        "P", n_demos=3, n_points=20, random_state=1, as_frame=True
    )
    assert frame.columns.tolist() == ["demo", "t", "x", "y"]
    np.testing.assert_array_equal(frame["demo"], groups)
    np.testing.assert_array_equal(frame["t"], X[:, 0])
    np.testing.assert_array_equal(frame[["x", "y"]].to_numpy(), y)


def test_unknown_letter_lists_the_available_ones():
    with pytest.raises(ValueError, match="available letters: A, B, C"):
        make_letter_demos("?")


@pytest.mark.parametrize(
    "params",
    [
        {"noise": -0.1},
        {"time_warp": -1.0},
        {"deformation": -0.5},
        {"n_points": 1},
        {"n_demos": 0},
        {"duration": 0.0},
    ],
)
def test_invalid_parameters_raise(params):
    with pytest.raises(ValueError):
        make_letter_demos("A", **params)
