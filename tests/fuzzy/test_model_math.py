"""The type-2 fuzzy model's equations against naive per-sample loops."""

import numpy as np
import pytest

from t2fmp_sklearn.fuzzy import (
    Type2FuzzyModel,
    interval_memberships,
    local_consequents,
    membership_spread,
    output_spread,
    predict_model,
)


def _random_model(
    rng, n_rules=4, n_inputs=1, spread=0.1, interval="clip", softening=None
):
    d = n_inputs + 1
    B = rng.normal(size=(n_rules, d, d))
    cov = B @ B.transpose(0, 2, 1) + 0.2 * np.eye(d)
    norm = np.linalg.det(cov)[:, None, None] ** (1 / d) * np.linalg.inv(cov)
    lower = rng.normal(size=(n_rules, d))
    return Type2FuzzyModel(
        centers=rng.normal(size=(n_rules, d)),
        covariances=cov,
        norm_matrices=norm,
        input_norms=np.ascontiguousarray(norm[:, :n_inputs, :n_inputs]),
        membership_spread=np.full(n_rules, spread) * rng.uniform(0.5, 1.5, n_rules),
        lower_coef=lower,
        upper_coef=lower + np.abs(rng.normal(size=(n_rules, d))),
        pinned=np.zeros(n_rules, dtype=bool),
        fuzzifier=2.0,
        interval=interval,
        softening=softening,
    )


def _smooth_max(x, eps):
    """The C² smooth max(0, x) of "smooth-clip", one value at a time."""
    if eps == 0 or x >= eps:
        return max(x, 0.0)
    if x <= -eps:
        return 0.0
    t = (x / eps + 1) / 2
    return eps * (2 * t**3 - t**4)


def _naive_bounds(mu, spread, interval):
    """Eqs. (9)/(16) of each construction, one membership at a time."""
    lo, up = np.empty_like(mu), np.empty_like(mu)
    for l, (m, d) in enumerate(zip(mu, spread, strict=True)):
        if interval == "clip":
            lo[l], up[l] = max(0.0, m - d), min(1.0, m + d)
        elif interval == "proportional":
            lo[l], up[l] = (1 - d) * m + 1e-12 * m, m + d * (1 - m)
        else:
            lo[l] = _smooth_max(m - d, d / 2) + 1e-12 * m
            up[l] = 1 - _smooth_max(1 - m - d, d / 2)
    if interval == "clip":
        lo = np.maximum(lo, 1e-12 * mu)  # the documented floor of the lower term
    return lo, up


def _naive_predict(model, X):
    """Eqs. (15)-(19), one sample at a time."""
    n_inputs = X.shape[1]
    m = model.fuzzifier
    soft = np.zeros(model.n_rules) if model.softening is None else model.softening
    out, std = [], []
    for s in X:
        D = np.array(
            [
                (s - c[:n_inputs]) @ A @ (s - c[:n_inputs]) + delta
                for c, A, delta in zip(
                    model.centers, model.input_norms, soft, strict=True
                )
            ]
        )
        mu = np.array([1 / np.sum((D[l] / D) ** (1 / (m - 1))) for l in range(len(D))])
        lo, up = _naive_bounds(mu, model.membership_spread, model.interval)
        x = np.r_[1.0, s]
        lo_out = model.lower_coef @ x
        up_out = model.upper_coef @ x
        out.append(lo @ lo_out / (2 * lo.sum()) + up @ up_out / (2 * up.sum()))
        std.append(np.sqrt(mu @ model.covariances[:, -1, -1]))
    return np.array(out), np.array(std)


@pytest.mark.parametrize("interval", ["clip", "proportional", "smooth-clip"])
@pytest.mark.parametrize("n_inputs", [1, 2, 4])
@pytest.mark.parametrize("spread", [0.0, 0.05, 0.6])
def test_predict_matches_eqs_15_to_19(n_inputs, spread, interval):
    rng = np.random.default_rng(n_inputs)
    model = _random_model(
        rng,
        n_inputs=n_inputs,
        spread=spread,
        interval=interval,
        softening=rng.uniform(0.0, 0.5, 4),
    )
    X = rng.normal(size=(30, n_inputs))
    y, std = predict_model(model, X, return_std=True)
    expected_y, expected_std = _naive_predict(model, X)
    np.testing.assert_allclose(y, expected_y, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(std, expected_std, rtol=1e-9)


def test_membership_spread_matches_eq8():
    rng = np.random.default_rng(0)
    H, N, L = 5, 7, 3
    U = rng.dirichlet(np.ones(L), size=H * N)
    alignment = np.tile(np.arange(N), H)
    expected = np.zeros(L)
    Uh = U.reshape(H, N, L)
    for n in range(N):
        expected += (Uh[:, n].max(axis=0) - Uh[:, n].min(axis=0)) / 2
    np.testing.assert_allclose(membership_spread(U, alignment), expected / N)
    # A single demonstration has no spread.
    assert np.all(membership_spread(U[:N], np.arange(N)) == 0)


def test_output_spread_matches_eq10():
    rng = np.random.default_rng(1)
    U = rng.dirichlet(np.ones(3), size=20)
    cov = np.stack([np.diag([1.0, f]) for f in (0.25, 1.0, 4.0)])
    expected = [
        sum(U[k, l] * np.sqrt(cov[l, 1, 1]) for l in range(3)) for k in range(20)
    ]
    np.testing.assert_allclose(output_spread(U, cov), expected)


def test_local_consequents_match_weighted_least_squares():
    rng = np.random.default_rng(2)
    S = np.c_[np.ones(50), rng.normal(size=(50, 2))]
    W = rng.random((50, 4))
    target = rng.normal(size=50)
    coef = local_consequents(S, W, target)
    for l in range(4):
        sqrt_w = np.sqrt(W[:, l])
        expected = np.linalg.lstsq(S * sqrt_w[:, None], target * sqrt_w, rcond=None)[0]
        np.testing.assert_allclose(coef[l], expected, rtol=1e-8)


def test_interval_memberships_are_ordered_and_clipped():
    rng = np.random.default_rng(3)
    mu = rng.dirichlet(np.ones(5), size=40).T
    lower, upper = interval_memberships(mu, np.full(5, 0.3))
    assert np.all(lower <= mu) and np.all(mu <= upper)
    assert lower.min() >= 0 and upper.max() <= 1
    np.testing.assert_allclose(lower, np.maximum(0, mu - 0.3))
    # A damping factor of zero collapses the interval onto the type-1 membership.
    lower, upper = interval_memberships(mu, np.full(5, 0.3), damping=np.zeros(40))
    np.testing.assert_array_equal(lower, mu)
    np.testing.assert_array_equal(upper, mu)


def test_wide_spreads_fall_back_to_the_type1_blend():
    """Where every lower membership vanishes, Eq. (18)'s lower term is 0/0: it takes
    the type-1 blend of the lower local outputs, and the output stays finite."""
    rng = np.random.default_rng(5)
    model = _random_model(rng, n_rules=4, interval="clip")
    model = model._replace(membership_spread=np.full(4, 0.5))  # lower sums reach 0
    X = np.linspace(-3, 3, 2001)[:, None]
    y = predict_model(model, X)
    assert np.all(np.isfinite(y))
    mu = _memberships(model, X)
    empty = np.maximum(0, mu - 0.5).sum(axis=0) == 0
    assert empty.any()  # the case occurs on this grid
    regressors = np.c_[np.ones(len(X)), X]
    lower = np.sum(mu * (model.lower_coef @ regressors.T), axis=0)
    up = np.minimum(1, mu + 0.5)
    upper = np.sum(up * (model.upper_coef @ regressors.T), axis=0) / up.sum(axis=0)
    np.testing.assert_allclose(y[empty], 0.5 * (lower + upper)[empty], rtol=1e-9)


def _memberships(model, X):
    from t2fmp_sklearn.fuzzy import type2_weights

    return type2_weights(model, X)[0]


def test_pinned_rule_is_matched_exactly_where_crisp():
    rng = np.random.default_rng(4)
    model = _random_model(rng, n_rules=5, spread=0.2)
    pinned = np.zeros(5, dtype=bool)
    pinned[2] = True
    model = model._replace(pinned=pinned, upper_coef=model.lower_coef.copy())
    at = model.centers[2:3, :1]
    np.testing.assert_allclose(
        predict_model(model, at), model.lower_coef[2] @ np.r_[1.0, at[0]], rtol=1e-12
    )
    # ... and the output stays continuous around it.
    near = at + np.array([[-1e-6], [1e-6]])
    np.testing.assert_allclose(
        predict_model(model, near), predict_model(model, at)[0], atol=1e-4
    )
