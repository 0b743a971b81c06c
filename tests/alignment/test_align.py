"""align_demonstrations: DTW to a reference, smooth monotone warps, re-timing undone."""

import importlib

import numpy as np
import pytest
from dtaidistance import dtw_ndim

from t2fmp_sklearn.alignment import (
    MIN_SLOPE,
    align_demonstrations,
    monotone_warp,
    resample_along,
)
from t2fmp_sklearn.alignment._dtw import warping_path
from t2fmp_sklearn.datasets import make_letter_demos, make_retimed_demos
from t2fmp_sklearn.metrics import refinement_test


@pytest.fixture(scope="module")
def retimed():
    return make_retimed_demos("G", n_demos=6, random_state=0, return_phase=True)


@pytest.fixture(scope="module")
def aligned(retimed):
    X, y, groups, _ = retimed
    return align_demonstrations(X, y, groups)


def _phases_on_axis(retimed, aligned):
    """The true stroke phase of every aligned sample, (n_demos, n_reference)."""
    X, _, groups, phase = retimed
    return np.array(
        [
            np.interp(warp, X[groups == h, 0], phase[groups == h])
            for h, warp in enumerate(aligned.warps)
        ]
    )


def test_every_demonstration_lands_on_the_reference_time_axis(retimed, aligned):
    X, y, groups, _ = retimed
    n_reference = np.count_nonzero(groups == aligned.reference)
    assert aligned.X.shape == (6 * n_reference, 1)
    np.testing.assert_array_equal(np.bincount(aligned.groups), [n_reference] * 6)
    for h in range(6):
        np.testing.assert_array_equal(
            aligned.X[aligned.groups == h], X[groups == aligned.reference]
        )
    # Each warp runs from the start to the end of its demonstration, increasing.
    ends = np.array([X[groups == h, 0].max() for h in range(6)])
    np.testing.assert_allclose(aligned.warps[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(aligned.warps[:, -1], ends, rtol=1e-12)
    assert np.all(np.diff(aligned.warps, axis=1) > 0)


def test_alignment_undoes_the_retiming(retimed, aligned):
    """At a sample of the common axis every aligned demonstration is at about the
    same point of the stroke; on the raw time stamps (normalised) they are not."""
    X, _, groups, phase = retimed
    on_axis = _phases_on_axis(retimed, aligned)
    spread_aligned = np.mean(np.ptp(on_axis, axis=0))
    u = np.linspace(0.0, 1.0, 200)
    raw = np.array(
        [
            np.interp(u, np.linspace(0, 1, np.sum(groups == h)), phase[groups == h])
            for h in range(6)
        ]
    )
    spread_raw = np.mean(np.ptp(raw, axis=0))
    # The synchronised demonstrations have their own small timing variation, so
    # the true phases of the points of a stroke spread a little too.
    assert spread_aligned < 0.5 * spread_raw


def test_the_reference_is_the_dtw_medoid(retimed, aligned):
    X, y, groups, _ = retimed
    z = (y - y.mean(axis=0)) / y.std(axis=0)
    demos = [z[groups == h] for h in range(6)]
    totals = [sum(dtw_ndim.distance(a, b) for b in demos) for a in demos]
    assert aligned.reference == int(np.argmin(totals))


def test_a_label_or_the_barycenter_can_be_the_reference(retimed):
    X, y, groups, _ = retimed
    chosen = align_demonstrations(X, y, groups, reference=3, timing="reference")
    assert chosen.reference == 3
    assert chosen.X.shape[0] == 6 * np.count_nonzero(groups == 3)
    # The reference's own warp is the identity when it is its own target.
    np.testing.assert_allclose(
        chosen.warps[3], X[groups == 3, 0], atol=1e-3 * X[groups == 3, 0].max()
    )
    dba = align_demonstrations(X, y, groups, reference="barycenter")
    assert dba.reference == align_demonstrations(X, y, groups).reference
    assert np.all(np.isfinite(dba.y))


def test_aligned_demonstrations_are_smooth_not_staircases(retimed, aligned):
    """The refinement test on an aligned demonstration's interpolant: C² with the
    smoothed warp; the raw DTW path (a staircase) makes its velocity jump."""
    X, y, groups, _ = retimed
    target = (y - y.mean(axis=0)) / y.std(axis=0)
    reference = target[groups == aligned.reference]
    h = (aligned.reference + 1) % 6
    series, own = target[groups == h], y[groups == h]
    path = warping_path(reference, series)
    warp = monotone_warp(path, len(reference), len(series), 24)
    smooth = refinement_test(
        lambda t: resample_along(own, warp(t.ravel())), 0.0, 1.0, n_points=4000
    )
    assert 3.0 < smooth.velocity_ratio < 5.0
    assert 3.0 < smooth.acceleration_ratio < 5.0
    tau = path[:, 0] / (len(reference) - 1)
    position = path[:, 1] / (len(series) - 1)
    first = np.unique(tau, return_index=True)[1]  # the staircase, read as it is

    def staircase(t):
        return resample_along(own, np.interp(t.ravel(), tau[first], position[first]))

    stepped = refinement_test(staircase, 0.0, 1.0, n_points=4000)
    assert stepped.velocity_ratio < 2.0


def test_the_warp_slope_keeps_its_lower_bound():
    path = np.c_[
        np.r_[np.arange(50), np.full(50, 49)], np.r_[np.zeros(50), np.arange(50)]
    ]
    warp = monotone_warp(path.astype(int), 50, 50, 10)
    tau = np.linspace(0.0, 1.0, 2001)
    slope = warp.derivative()(tau)
    assert warp(0.0) == pytest.approx(0.0, abs=1e-12)
    assert warp(1.0) == pytest.approx(1.0)
    assert slope.min() >= 0.5 * MIN_SLOPE


def test_the_same_stroke_at_other_rates_aligns_onto_itself():
    """One demonstration sampled at three rates: aligned, they coincide."""
    X, y, _ = make_letter_demos("S", n_demos=1, n_points=150, noise=0.0, random_state=0)
    parts = [resample_along(y, np.linspace(0, 1, n)) for n in (150, 220, 300)]
    X3 = np.concatenate([np.arange(n) * 0.01 for n in (150, 220, 300)])[:, None]
    groups = np.repeat([0, 1, 2], [150, 220, 300])
    aligned = align_demonstrations(X3, np.concatenate(parts), groups, reference=0)
    demos = aligned.y.reshape(3, 150, 2)
    extent = np.ptp(y, axis=0).max()
    assert np.max(np.abs(demos[1:] - demos[0])) < 0.02 * extent


def test_one_output_and_any_row_order(retimed, aligned):
    X, y, groups, _ = retimed
    order = np.random.default_rng(0).permutation(len(X))
    shuffled = align_demonstrations(X[order], y[order], groups[order])
    np.testing.assert_allclose(shuffled.y, aligned.y, atol=1e-12)
    single = align_demonstrations(X, y[:, 0], groups)
    n_reference = np.count_nonzero(groups == single.reference)
    assert single.y.shape == (6 * n_reference,)


def test_bad_input_names_what_was_expected(retimed):
    X, y, groups, _ = retimed
    with pytest.raises(ValueError, match="reference"):
        align_demonstrations(X, y, groups, reference=17)
    with pytest.raises(ValueError, match="groups is required"):
        align_demonstrations(X, y, None)
    with pytest.raises(ValueError, match="at least 2 samples"):
        align_demonstrations(X[:201], y[:201], np.r_[np.zeros(200), 1])
    with pytest.raises(ValueError, match="warp_knots"):
        align_demonstrations(X, y, groups, warp_knots=0)
    with pytest.raises(ValueError, match="timing"):
        align_demonstrations(X, y, groups, timing="median")
    with pytest.raises(ValueError, match="NaN"):
        align_demonstrations(np.where(X > 1, np.nan, X), y, groups)


def test_without_dtaidistance_the_error_names_it(retimed, monkeypatch):
    X, y, groups, _ = retimed
    real = importlib.import_module

    def refuse(name, *args):
        if name.startswith("dtaidistance"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", refuse)
    with pytest.raises(ImportError, match=r"dtaidistance.*\[alignment\]"):
        align_demonstrations(X, y, groups)
