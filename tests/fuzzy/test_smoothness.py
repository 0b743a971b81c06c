"""Smooth interval memberships, softened memberships and analytic derivatives."""

import numpy as np
import pytest

from t2fmp_sklearn import GKClustering, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import (
    INTERVALS,
    PAPER_PARAMETERS,
    ModelStack,
    Type2FuzzyModel,
    interval_memberships,
    membership_softening,
    predict_model,
)
from t2fmp_sklearn.fuzzy._intervals import smooth_max0, undamped_bounds
from t2fmp_sklearn.metrics import refinement_test


def _random_model(
    rng,
    n_rules,
    n_inputs,
    spread,
    interval,
    fuzzifier=2.0,
    pinned=False,
    softening=None,
):
    d = n_inputs + 1
    B = rng.normal(size=(n_rules, d, d))
    cov = B @ B.transpose(0, 2, 1) + 0.2 * np.eye(d)
    norm = np.linalg.det(cov)[:, None, None] ** (1 / d) * np.linalg.inv(cov)
    lower = rng.normal(size=(n_rules, d))
    pins = np.zeros(n_rules, dtype=bool)
    pins[0] = pinned
    return Type2FuzzyModel(
        centers=rng.normal(size=(n_rules, d)),
        covariances=cov,
        norm_matrices=norm,
        input_norms=np.ascontiguousarray(norm[:, :n_inputs, :n_inputs]),
        membership_spread=spread * rng.uniform(0.5, 1.5, n_rules),
        lower_coef=lower,
        upper_coef=lower + np.abs(rng.normal(size=(n_rules, d))),
        pinned=pins,
        fuzzifier=fuzzifier,
        interval=interval,
        softening=softening,
    )


@pytest.mark.parametrize("interval", INTERVALS)
def test_interval_memberships_bracket_the_type1_membership(interval):
    rng = np.random.default_rng(0)
    mu = rng.dirichlet(np.ones(5), size=300).T
    mu[:, :5] = np.eye(5)  # crisp points too
    spread = rng.uniform(0.0, 0.5, 5)
    for damping in (None, rng.uniform(0, 1, 300)):
        lower, upper = interval_memberships(mu, spread, damping, kind=interval)
        assert np.all(0 <= lower) and np.all(lower <= mu + 1e-15)
        assert np.all(mu <= upper + 1e-15) and np.all(upper <= 1)
    # No damping where c = 0: the interval collapses onto μ.
    lower, upper = interval_memberships(mu, spread, np.zeros(300), kind=interval)
    np.testing.assert_allclose(lower, mu, atol=1e-15)
    np.testing.assert_allclose(upper, mu, atol=1e-15)


def test_proportional_bounds_are_the_chords_of_eq9():
    mu = np.linspace(0, 1, 11)[None]
    spread = np.array([0.2])
    lower, upper = interval_memberships(mu, spread, kind="proportional")
    np.testing.assert_allclose(lower, 0.8 * mu)
    np.testing.assert_allclose(upper, mu + 0.2 * (1 - mu))
    # Equal to Eq. (9) where its clip does not bind, at the far ends.
    clip_lower, clip_upper = interval_memberships(mu, spread, kind="clip")
    assert lower[0, -1] == clip_lower[0, -1] and upper[0, 0] == clip_upper[0, 0]


def test_smooth_clip_equals_eq9_away_from_the_clip_points():
    mu = np.linspace(0, 1, 1001)[None]
    spread = np.array([0.2])
    lower, upper = interval_memberships(mu, spread, kind="smooth-clip")
    clip_lower, clip_upper = interval_memberships(mu, spread, kind="clip")
    far = np.abs(mu - 0.2) > 0.1  # outside |μ - Δμ| < ε = Δμ / 2
    np.testing.assert_allclose(lower[far], clip_lower[far], atol=1e-15)
    far = np.abs(mu - 0.8) > 0.1
    np.testing.assert_allclose(upper[far], clip_upper[far], atol=1e-15)


def test_smooth_max_is_c2_and_convex():
    x = np.linspace(-2, 2, 4001)
    value, first, second = smooth_max0(x, np.full_like(x, 0.5))
    assert np.all(value >= np.maximum(x, 0) - 1e-15)
    assert np.all(value <= np.maximum(x, 0) + 3 * 0.5 / 16 + 1e-15)
    np.testing.assert_allclose(np.gradient(value, x), first, atol=1e-5)
    np.testing.assert_allclose(np.gradient(first, x), second, atol=1e-2)
    assert np.all(second >= 0) and np.max(np.abs(np.diff(second))) < 0.01


@pytest.mark.parametrize("interval", ["proportional", "smooth-clip"])
def test_undamped_bound_derivatives_match_differences(interval):
    mu = np.linspace(0.001, 0.999, 999)
    spread = np.full_like(mu, 0.3)
    bounds, first, second = undamped_bounds(mu, spread, interval, derivatives=True)
    h = 1e-6
    plus = undamped_bounds(mu + h, spread, interval)
    minus = undamped_bounds(mu - h, spread, interval)
    np.testing.assert_allclose((plus - minus) / (2 * h), first, atol=1e-6)
    d_plus = undamped_bounds(mu + h, spread, interval, derivatives=True)[1]
    d_minus = undamped_bounds(mu - h, spread, interval, derivatives=True)[1]
    np.testing.assert_allclose((d_plus - d_minus) / (2 * h), second, atol=1e-4)


def _finite_differences(stack, X, h=1e-5):
    """Central differences of the outputs and of the analytic gradients."""
    n_inputs = X.shape[1]
    first = np.zeros(X.shape[:1] + (stack.shape[0], n_inputs))
    second = np.zeros(first.shape + (n_inputs,))
    for i in range(n_inputs):
        e = np.zeros(n_inputs)
        e[i] = h
        first[:, :, i] = (stack.predict(X + e) - stack.predict(X - e)) / (2 * h)
        grad_plus = stack.predict_derivatives(X + e, 1)[1]
        grad_minus = stack.predict_derivatives(X - e, 1)[1]
        second[:, :, :, i] = (grad_plus - grad_minus) / (2 * h)
    return first, second


@pytest.mark.parametrize("interval", INTERVALS)
@pytest.mark.parametrize("n_inputs", [1, 3])
@pytest.mark.parametrize("fuzzifier", [1.5, 2.0])
@pytest.mark.parametrize("pinned", [False, True])
def test_derivatives_match_finite_differences(interval, n_inputs, fuzzifier, pinned):
    rng = np.random.default_rng(n_inputs + 10 * pinned)
    models = [
        _random_model(
            rng,
            5,
            n_inputs,
            0.2,
            interval,
            fuzzifier,
            pinned,
            softening=rng.uniform(0, 0.3, 5),
        ),
        _random_model(rng, 3, n_inputs, 0.05, interval, fuzzifier),
    ]
    stack = ModelStack(models)
    X = rng.normal(size=(9, n_inputs))
    Y, dY, d2Y = stack.predict_derivatives(X, order=2)
    np.testing.assert_allclose(Y, stack.predict(X), atol=1e-12)
    first, second = _finite_differences(stack, X)
    np.testing.assert_allclose(dY, first, rtol=1e-5, atol=1e-6 * np.abs(first).max())
    np.testing.assert_allclose(d2Y, second, rtol=1e-4, atol=1e-5 * np.abs(second).max())
    np.testing.assert_allclose(d2Y, d2Y.swapaxes(2, 3), atol=1e-12)


@pytest.mark.parametrize("fuzzifier", [1.5, 2.0, 3.0])
def test_derivatives_are_finite_at_a_crisp_centre(fuzzifier):
    """At a rule's own centre (D = 0, a via-point rule) nothing divides by zero."""
    rng = np.random.default_rng(3)
    model = _random_model(rng, 4, 1, 0.2, "proportional", fuzzifier, pinned=True)
    at = model.centers[:1, :1]
    derivatives = ModelStack([model]).predict_derivatives(at, order=2)
    assert all(np.all(np.isfinite(d)) for d in derivatives)
    np.testing.assert_allclose(derivatives[0][0, 0], predict_model(model, at)[0])
    if fuzzifier <= 2.0:  # C² at the centre: the mean of the two sides' values
        near = at + np.array([[-1e-8], [1e-8]])
        limit = ModelStack([model]).predict_derivatives(near, order=2)
        for side, centre in zip(limit[1:], derivatives[1:], strict=True):
            scale = np.abs(centre).max() + 1.0
            np.testing.assert_allclose(side.mean(axis=0), centre[0], atol=1e-6 * scale)


def test_softening_is_the_scaled_spread_of_the_cluster_inputs():
    rng = np.random.default_rng(4)
    model = _random_model(rng, 4, 2, 0.1, "proportional")
    delta = membership_softening(model, 3.0)
    F = model.covariances[:, :2, :2]
    expected = [
        3.0 * np.trace(A @ f) / 2 for A, f in zip(model.input_norms, F, strict=True)
    ]
    np.testing.assert_allclose(delta, expected)
    assert membership_softening(model, 0.0) is None


@pytest.fixture(scope="module")
def letter():
    return make_letter_demos("S", n_demos=6, random_state=1)


def _refine(estimator, X):
    return refinement_test(estimator.predict, X.min(), X.max(), n_points=1000)


@pytest.mark.parametrize(
    "params",
    [
        {},
        {"interval": "smooth-clip"},
        {"membership_spread": 0.0},
        {"clusterer": GKClustering(tol=1e-2, fuzzifier=1.5)},
        # softened memberships: no cusp at the centres
        {"clusterer": GKClustering(tol=1e-2, fuzzifier=3.0)},
        {"consequent": "local", "antecedent": "paper"},
    ],
)
def test_reproduction_is_c2_by_refinement(letter, params):
    X, y, groups = letter
    model = Type2FuzzyRegressor(8, random_state=0, **params).fit(X, y, groups=groups)
    result = _refine(model, X)
    assert result.velocity_ratio > 3.5 and result.acceleration_ratio > 2.5


def test_printed_intervals_make_the_velocity_jump(letter):
    X, y, groups = letter
    paper = Type2FuzzyRegressor(8, random_state=0, **PAPER_PARAMETERS)
    result = _refine(paper.fit(X, y, groups=groups), X)
    assert result.velocity_ratio < 2.0


def test_regressor_derivatives_match_finite_differences(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    t = np.linspace(X.min(), X.max(), 50)[:, None]
    Y, dY, d2Y = model.predict_derivatives(t)
    assert Y.shape == (50, 2) and dY.shape == (50, 2, 1) and d2Y.shape == (50, 2, 1, 1)
    h = 1e-5
    np.testing.assert_allclose(
        dY[:, :, 0],
        (model.predict(t + h) - model.predict(t - h)) / (2 * h),
        rtol=1e-5,
        atol=1e-6,
    )
    curvature = model.predict(t + h) - 2 * model.predict(t) + model.predict(t - h)
    np.testing.assert_allclose(d2Y[:, :, 0, 0], curvature / h**2, rtol=1e-3, atol=1e-2)
    assert len(model.predict_derivatives(t, order=0)) == 1
    with pytest.raises(ValueError, match="order must be 0, 1 or 2"):
        model.predict_derivatives(t, order=3)


def test_single_output_derivatives_keep_the_output_axis():
    t = np.linspace(0, 1, 60)[:, None]
    model = Type2FuzzyRegressor(4, membership_spread=0.1, random_state=0)
    model.fit(t, np.sin(4 * t[:, 0]))
    Y, dY = model.predict_derivatives(t[:5], order=1)
    assert Y.shape == (5, 1) and dY.shape == (5, 1, 1)
    np.testing.assert_allclose(Y[:, 0], model.predict(t[:5]))


def test_paper_parameters_give_eqs_9_and_15_as_printed(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(6, random_state=0, **PAPER_PARAMETERS)
    model.fit(X, y, groups=groups)
    assert all(m.interval == "clip" and m.softening is None for m in model.models_)


def test_curvature_design_is_the_hessian_of_the_output():
    """H_lo a̲ + H_up ā (standardised coefficients) is the analytic Hessian."""
    from t2fmp_sklearn.fuzzy._consequents import curvature_design
    from t2fmp_sklearn.fuzzy._units import input_transform

    rng = np.random.default_rng(8)
    model = _random_model(rng, 5, 2, 0.2, "proportional", softening=np.full(5, 0.1))
    grid = rng.normal(size=(20, 2))
    mean, scale = np.array([0.3, -0.2]), np.array([2.0, 0.5])
    lower_design, upper_design = curvature_design(model, grid, mean, scale)
    inverse = np.linalg.inv(input_transform(mean, scale))
    lower = (model.lower_coef @ inverse.T).ravel()
    upper = (model.upper_coef @ inverse.T).ravel()
    hessian = (lower_design @ lower + upper_design @ upper).reshape(20, 2, 2)
    expected = ModelStack([model]).predict_derivatives(grid)[2][:, 0]
    np.testing.assert_allclose(
        hessian,
        expected * np.outer(scale, scale),
        rtol=1e-9,
        atol=1e-9 * np.abs(expected).max(),
    )
