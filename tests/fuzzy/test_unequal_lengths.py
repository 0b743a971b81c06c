"""Eq. (8) on demonstrations of different lengths: samples matched by phase."""

import numpy as np
import pytest

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import demonstration_alignment
from t2fmp_sklearn.metrics import refinement_test


def _naive_correspondence(lengths):
    """For every point n of Eq. (8) and demonstration h, the sample nearest in phase."""
    n_points = min(lengths)
    labels = []
    for length in lengths:
        label = [None] * length
        phases = np.arange(length) / max(length - 1, 1)
        for n in range(n_points):
            target = n / max(n_points - 1, 1)
            label[int(np.argmin(np.abs(phases - target)))] = n
        labels.append(label)
    return labels


def _resampled(y, n_points):
    """One demonstration resampled at ``n_points`` equally spaced phases."""
    phase = np.linspace(0.0, 1.0, len(y))
    new = np.linspace(0.0, 1.0, n_points)
    return np.column_stack([np.interp(new, phase, column) for column in y.T])


@pytest.mark.parametrize("lengths", [(3, 5), (7, 7, 7), (4, 9, 13, 6), (1, 4)])
def test_phase_correspondence_takes_the_sample_nearest_in_phase(lengths):
    groups = np.repeat(np.arange(len(lengths)), lengths)
    X = np.concatenate([np.arange(n) * 0.01 for n in lengths])[:, None]
    alignment = demonstration_alignment(X, groups)
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    n_points = min(lengths)
    for start, length, expected in zip(
        starts, lengths, _naive_correspondence(lengths), strict=True
    ):
        labels = alignment[start : start + length]
        for label, wanted in zip(labels, expected, strict=True):
            if wanted is None:  # a sample no point of Eq. (8) takes: a label alone
                assert label >= n_points
                assert np.count_nonzero(alignment == label) == 1
            else:
                assert label == wanted


def test_equal_lengths_keep_the_rank_of_each_sample():
    X, _, groups = make_letter_demos("A", n_demos=3, n_points=50, random_state=0)
    np.testing.assert_array_equal(
        demonstration_alignment(X, groups), np.tile(np.arange(50), 3)
    )


def test_the_same_stroke_sampled_twice_as_fast_has_no_membership_spread():
    """Demonstration 1 is demonstration 0 at double rate: Eq. (8) compares each
    sample of 0 with the sample of 1 at the same phase, the same point, so Δμ = 0
    (by rank alone, the two would be compared at different points)."""
    X, y, _ = make_letter_demos("G", n_demos=1, n_points=101, random_state=0)
    fine = _resampled(y, 201)
    X2 = np.r_[X, np.linspace(X[0, 0], X[-1, 0], 201)[:, None]]
    y2 = np.r_[y, fine]
    groups = np.repeat([0, 1], [101, 201])
    model = Type2FuzzyRegressor(6, random_state=0).fit(X2, y2, groups=groups)
    np.testing.assert_allclose(model.membership_spread_, 0.0, atol=1e-12)


def test_demonstrations_of_different_lengths_fit_with_a_finite_smooth_output():
    X, y, _ = make_letter_demos("A", n_demos=5, n_points=200, random_state=1)
    lengths = [140, 200, 260, 320, 170]
    demos = [_resampled(y[200 * h : 200 * (h + 1)], n) for h, n in enumerate(lengths)]
    X_unequal = np.concatenate([np.arange(n) * 0.01 for n in lengths])[:, None]
    groups = np.repeat(np.arange(5), lengths)
    model = Type2FuzzyRegressor(8, random_state=0).fit(
        X_unequal, np.concatenate(demos), groups=groups
    )
    prediction = model.predict(np.linspace(0.0, 3.2, 400)[:, None])
    assert np.all(np.isfinite(prediction))
    assert np.all((model.membership_spread_ >= 0) & (model.membership_spread_ <= 0.5))
    assert np.any(model.membership_spread_ > 0)
    result = refinement_test(model.predict, 0.0, 3.2, n_points=200, factor=4)
    assert 3.0 < result.velocity_ratio < 5.0
    assert 3.0 < result.acceleration_ratio < 5.0
