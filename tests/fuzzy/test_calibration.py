"""Robust demonstration weights and the calibrated band of the T2FMP."""

import warnings

import numpy as np
import pytest

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn._fuzzy_math import fuzzy_memberships, squared_norm_distances
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import PAPER_PARAMETERS, leave_one_out_residuals
from t2fmp_sklearn.fuzzy._calibration import (
    ConsequentProblem,
    coverage_scale,
    demonstration_starts,
    fit_variance,
)
from t2fmp_sklearn.fuzzy._units import data_units, to_standard_units
from t2fmp_sklearn.metrics import band_coverage
from t2fmp_sklearn.primitives import TrajectoryModulator


def _noisy_curve(n_demos=12, n_points=150, noise=0.1, seed=0):
    """Demonstrations of one smooth curve with i.i.d. Gaussian noise of ``noise``."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, n_points)
    curve = np.c_[np.sin(2.0 * t), np.cos(3.0 * t) + t]
    X = np.tile(t, n_demos)[:, None]
    y = np.tile(curve, (n_demos, 1)) + rng.normal(scale=noise, size=(X.shape[0], 2))
    return X, y, np.repeat(np.arange(n_demos), n_points)


def _problem(model, X, y, groups, output, consequent="global"):
    """The identification's consequent problem of a fitted model's output."""
    units = data_units(X, y)[output]
    standard = to_standard_units(model.rules_[output], units)
    Z = (X - units.x_mean) / units.x_scale
    target = (y[:, output] - units.y_mean) / units.y_scale
    memberships = fuzzy_memberships(
        squared_norm_distances(
            np.c_[Z, target], standard.centers, standard.norm_matrices
        ),
        standard.fuzzifier,
    )
    problem = ConsequentProblem(
        standard, Z, target, memberships, None, demonstration_starts(groups),
        consequent,
    )
    return problem, standard, Z, target, memberships


@pytest.mark.parametrize("consequent", ["global", "local"])
def test_leave_one_out_residuals_equal_explicit_refits(consequent):
    """The downdated Gram matrices give the consequents of the other demos."""
    X, y, groups = make_letter_demos("G", n_demos=5, random_state=1)
    model = Type2FuzzyRegressor(6, consequent=consequent, random_state=0)
    model.fit(X, y, groups=groups)
    problem, standard, Z, target, memberships = _problem(
        model, X, y, groups, 0, consequent
    )
    weights = np.array([1.0, 0.5, 1.0, 0.2, 1.0])
    centre, delta = problem.solve(weights)
    residuals = problem.loo_residuals(weights, centre, delta)
    for held in range(5):
        keep = groups != held
        other = ConsequentProblem(
            standard, Z[keep], target[keep], memberships[keep], None,
            demonstration_starts(groups[keep]), consequent,
        )
        other_centre, _ = other.solve(np.delete(weights, held), delta=delta)
        # The spreads are those of all demonstrations (held fixed).
        expected = (
            target[~keep]
            - problem.fitted(other_centre, delta)[~keep]
        )
        np.testing.assert_allclose(residuals[~keep], expected, atol=1e-9)


def test_leave_one_out_residuals_without_groups_use_the_hat_matrix():
    X, y, groups = make_letter_demos("A", n_demos=3, random_state=0)
    X, y = X[::4], y[::4]
    model = Type2FuzzyRegressor(5, random_state=0).fit(X, y)
    problem, standard, Z, target, memberships = _problem(model, X, y, None, 1)
    problem.starts = None  # each sample on its own
    centre, delta = problem.solve()
    residuals = problem.loo_residuals(None, centre, delta)
    for k in [0, 7, 31]:
        keep = np.arange(X.shape[0]) != k
        other = ConsequentProblem(
            standard, Z[keep], target[keep], memberships[keep], None, None, "global"
        )
        other_centre, _ = other.solve(delta=delta)
        expected = target[k] - problem.fitted(other_centre, delta)[k]
        assert residuals[k] == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_public_leave_one_out_residuals_in_row_order():
    X, y, groups = make_letter_demos("B", n_demos=4, random_state=0)
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    residuals = leave_one_out_residuals(model, X, y, groups)
    shuffled = np.random.default_rng(0).permutation(X.shape[0])
    again = leave_one_out_residuals(model, X[shuffled], y[shuffled], groups[shuffled])
    np.testing.assert_allclose(again, residuals[shuffled], atol=1e-10)
    # Held-out residuals exceed the in-sample ones.
    assert np.mean(residuals**2) > np.mean((y - model.predict(X)) ** 2)


def test_a_bad_demonstration_is_named_and_discarded():
    X, y, groups = _noisy_curve(n_demos=8)
    labels = np.array(list("abcdefgh"))[groups]
    bad = labels == "e"
    corrupted = y.copy()
    corrupted[bad] += np.array([1.5, -1.0]) * np.linspace(0, 1, bad.sum())[:, None]
    with pytest.warns(UserWarning, match=r"Demonstration 'e' .* discarded"):
        model = Type2FuzzyRegressor(8, random_state=0).fit(X, corrupted, groups=labels)
    weights = model.demonstration_weights_
    assert weights.shape == (8,)
    assert weights[4] < 0.1  # 'e', in the sorted order of the labels
    assert np.all(np.delete(weights, 4) == 1.0)
    # The primitive follows the consistent demonstrations.
    others = Type2FuzzyRegressor(8, random_state=0).fit(X[~bad], y[~bad],
                                                        groups=labels[~bad])
    plain = Type2FuzzyRegressor(8, random_state=0, robust_threshold=None)
    plain.fit(X, corrupted, groups=labels)
    t = np.linspace(0, 2, 100)[:, None]
    robust_gap = np.abs(model.predict(t) - others.predict(t)).max()
    plain_gap = np.abs(plain.predict(t) - others.predict(t)).max()
    assert robust_gap < 0.2 * plain_gap
    assert np.all(plain.demonstration_weights_ == 1.0)


def test_consistent_demonstrations_keep_their_weights():
    X, y, groups = _noisy_curve(n_demos=8)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        model = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    np.testing.assert_array_equal(model.demonstration_weights_, np.ones(8))
    plain = Type2FuzzyRegressor(8, random_state=0, robust_threshold=None)
    np.testing.assert_allclose(
        model.predict(X[:150]), plain.fit(X, y, groups=groups).predict(X[:150])
    )


def test_type1_variant_gets_the_same_weights():
    X, y, groups = _noisy_curve(n_demos=6)
    corrupted = y.copy()
    corrupted[groups == 2] += 2.0
    with pytest.warns(UserWarning, match="Demonstration 2"):
        type1 = Type2FuzzyRegressor(
            8, membership_spread=0.0, output_spread=False, random_state=0
        ).fit(X, corrupted, groups=groups)
    assert type1.demonstration_weights_[2] < 0.1


def test_no_groups_no_weights():
    X, y, _ = _noisy_curve(n_demos=4)
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y)
    assert model.demonstration_weights_ is None
    std = model.predict(X[:150], return_std=True)[1]
    assert np.all(np.isfinite(std)) and np.all(std > 0)


def test_band_matches_a_known_spread():
    """Demonstrations = curve + N(0, σ²): the band is about σ and covers at 95 %."""
    X, y, groups = _noisy_curve(n_demos=12, noise=0.1)
    held = groups == 11
    model = Type2FuzzyRegressor(8, random_state=0).fit(
        X[~held], y[~held], groups=groups[~held]
    )
    mean, std = model.predict(X[held], return_std=True)
    assert np.median(std) == pytest.approx(0.1, rel=0.25)
    assert 0.9 <= band_coverage(y[held], mean, std) <= 0.99
    # Eq. (19) as printed holds the clusters' whole output spread: far wider.
    paper = Type2FuzzyRegressor(8, random_state=0, band="paper").fit(
        X[~held], y[~held], groups=groups[~held]
    )
    assert np.median(paper.predict(X[held], return_std=True)[1]) > 1.3 * np.median(std)


def test_band_follows_the_units():
    X, y, groups = make_letter_demos("S", n_demos=6, random_state=0)
    t = np.linspace(0, 2, 50)[:, None]
    base = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    std = base.predict(t, return_std=True)[1]
    scaled = Type2FuzzyRegressor(6, random_state=0).fit(
        1e3 * X + 1.7e9, 1e-3 * y + 5.0, groups=groups
    )
    std_scaled = scaled.predict(1e3 * t + 1.7e9, return_std=True)[1]
    np.testing.assert_allclose(std_scaled, 1e-3 * std, rtol=1e-5)


def test_paper_parameters_give_eq_19():
    X, y, groups = make_letter_demos("A", n_demos=5, random_state=0)
    model = Type2FuzzyRegressor(6, random_state=0, **PAPER_PARAMETERS)
    model.fit(X, y, groups=groups)
    assert all(m.band_coef is None for m in model.rules_)
    assert model.demonstration_weights_ is not None
    np.testing.assert_array_equal(model.demonstration_weights_, 1.0)
    t = np.linspace(0, 2, 40)[:, None]
    std = model.predict(t, return_std=True)[1]
    memberships = model.rules_.memberships(t)
    for r, m in enumerate(model.rules_):
        expected = np.sqrt(memberships[r, : m.n_rules].T @ m.covariances[:, -1, -1])
        np.testing.assert_allclose(std[:, r], expected, rtol=1e-12)


def test_identical_demonstrations_give_a_finite_positive_band():
    X, y, groups = _noisy_curve(n_demos=5, noise=0.0)
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    std = model.predict(X[:150], return_std=True)[1]
    assert np.all(np.isfinite(std)) and np.all(std > 0)
    # What remains is the rules' approximation error of the curve.
    assert np.all(std < 0.02 * np.ptp(y, axis=0))


def test_modulated_band_closes_at_the_via_points():
    X, y, groups = make_letter_demos("G", n_demos=8, random_state=0)
    via_t = np.array([[0.5], [1.3]])
    modulator = TrajectoryModulator(
        Type2FuzzyRegressor(8, random_state=0),
        via_inputs=via_t,
        via_outputs=[[0.0, 0.0], [3.0, np.nan]],
    ).fit(X, y, groups=groups)
    learned = modulator.estimator_.predict(via_t, return_std=True)[1]
    std = modulator.predict(via_t, return_std=True)[1]
    assert np.all(std[0] <= 1e-5 * learned[0])
    assert std[1, 0] <= 1e-5 * learned[1, 0]
    assert std[1, 1] > 0.1 * learned[1, 1]  # the free output keeps its band
    # The band opens again away from the via-points, continuously.
    t = np.linspace(0.3, 0.7, 401)[:, None]
    band = modulator.predict(t, return_std=True)[1][:, 0]
    assert band[0] > 0.2 * modulator.estimator_.predict(t[:1], return_std=True)[1][0, 0]
    assert np.max(np.abs(np.diff(band))) < 0.05 * band.max()


def test_coverage_scale_meets_the_level():
    rng = np.random.default_rng(0)
    z = np.abs(rng.standard_t(4, size=20000))
    weights = np.ones_like(z)
    scale = coverage_scale(z, weights)
    assert np.mean(z <= 1.96 * scale) == pytest.approx(0.95, abs=1e-3)
    assert coverage_scale(np.zeros(10), np.ones(10)) == 1.0


def test_variance_cross_fit_equals_leaving_a_demonstration_out():
    rng = np.random.default_rng(1)
    design = np.abs(rng.normal(size=(4, 60)))
    squared = rng.gamma(2.0, size=60)
    weights = np.ones(60)
    segments = [(0, 20), (20, 40), (40, 60)]
    coef, variance, cross = fit_variance(design, squared, weights, segments)
    assert np.all(coef >= 0)
    np.testing.assert_allclose(variance, np.maximum(coef @ design, 0), rtol=1e-9)
    for a, b in segments:
        keep = np.r_[0:a, b:60]
        left, _, _ = fit_variance(design[:, keep], squared[keep], weights[keep])
        if np.all(left > 0) == np.all(coef > 0):
            np.testing.assert_allclose(cross[a:b], left @ design[:, a:b], rtol=1e-6)
