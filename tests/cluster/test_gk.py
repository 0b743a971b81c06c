"""GKClustering: the G-K iteration against a naive loop, invariants, degenerate data."""

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn import GKClustering
from t2fmp_sklearn.cluster import gustafson_kessel


def _crossing_bars(n=100, seed=0):
    """Two thin elongated clusters crossing each other: a case for adaptive norms."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-5, 5, n)
    bar1 = np.c_[a, 0.1 * rng.normal(size=n)]
    bar2 = np.c_[0.1 * rng.normal(size=n) + 2.0, rng.uniform(-5, 5, n)]
    return np.vstack([bar1, bar2]), np.repeat([0, 1], n)


def _naive_gk(X, U, m, n_iter):
    """Eqs. (4)-(7) with per-sample loops, in the original units (no regularisation)."""
    n, d = X.shape
    L = U.shape[1]
    for _ in range(n_iter):
        W = U**m
        centers = np.array([W[:, l] @ X / W[:, l].sum() for l in range(L)])
        A = []
        for l in range(L):
            F = np.zeros((d, d))
            for k in range(n):
                diff = X[k] - centers[l]
                F += W[k, l] * np.outer(diff, diff)
            F /= W[:, l].sum()
            A.append(np.linalg.det(F) ** (1 / d) * np.linalg.inv(F))
        D = np.array(
            [[(x - c) @ A[l] @ (x - c) for l, c in enumerate(centers)] for x in X]
        )
        U = np.array(
            [
                [1 / np.sum((D[k, l] / D[k]) ** (1 / (m - 1))) for l in range(L)]
                for k in range(n)
            ]
        )
    return centers, np.array(A), U


def test_gk_iterations_match_naive_loop():
    rng = np.random.default_rng(0)
    X = np.vstack(
        [
            rng.normal([0, 0], [2.0, 0.3], (30, 2)),
            rng.normal([3, 3], [0.4, 1.5], (30, 2)),
            rng.normal([-3, 4], [1.0, 1.0], (30, 2)),
        ]
    ) * [10.0, 0.1]
    init = X[[0, 30, 60]] + 0.01  # off the data: no zero initial distance
    for n_iter in (1, 2, 5):
        gk = GKClustering(3, init=init, tol=0.0, max_iter=n_iter, accelerate=False)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gk.fit(X)
        # The first memberships come from the Euclidean norm on standardised data.
        Z = (X - X.mean(0)) / X.std(0)
        Zc = (init - X.mean(0)) / X.std(0)
        D0 = ((Z[:, None] - Zc[None]) ** 2).sum(-1)
        U0 = (1 / D0) / (1 / D0).sum(1, keepdims=True)
        centers, A, U = _naive_gk(X, U0, 2.0, n_iter)
        order = np.lexsort(centers.T[::-1])  # the estimator's canonical cluster order
        centers, A, U = centers[order], A[order], U[:, order]
        # The estimator reports the centres and norms the final memberships come from.
        np.testing.assert_allclose(gk.cluster_centers_, centers, rtol=1e-8)
        np.testing.assert_allclose(gk.norm_matrices_, A, rtol=1e-7)
        np.testing.assert_allclose(gk.memberships_, U, atol=1e-9)


@pytest.mark.parametrize("accelerate", [False, True])
def test_objective_never_increases_with_more_iterations(accelerate):
    X, _ = _crossing_bars(seed=1)
    objectives = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for max_iter in range(1, 30):
            gk = GKClustering(
                4, max_iter=max_iter, tol=0.0, accelerate=accelerate, random_state=0
            ).fit(X)
            objectives.append(gk.objective_)
    assert np.all(np.diff(objectives) <= 1e-10 * objectives[0])
    assert objectives[-1] < objectives[0]


def test_acceleration_reaches_the_plain_fixed_point_faster():
    # A trajectory-like data set (time, position): slow plain convergence.
    rng = np.random.default_rng(2)
    t = np.tile(np.linspace(0, 2, 100), 6)
    X = np.c_[t, 8 * np.sin(3 * t) + rng.normal(0, 0.5, t.size)]
    plain = GKClustering(
        6, accelerate=False, tol=1e-8, max_iter=5000, random_state=0
    ).fit(X)
    fast = GKClustering(
        6, accelerate=True, tol=1e-8, max_iter=5000, random_state=0
    ).fit(X)
    assert fast.converged_ and plain.converged_
    assert fast.n_iter_ < plain.n_iter_
    assert fast.objective_ == pytest.approx(plain.objective_, rel=1e-8)


def test_adaptive_norms_separate_crossing_bars():
    X, truth = _crossing_bars(seed=3)
    gk = GKClustering(2, n_init=3, random_state=0).fit(X)
    agreement = np.mean(gk.labels_ == truth)
    assert max(agreement, 1 - agreement) > 0.95


def test_fitted_invariants():
    X, _ = _crossing_bars(seed=4)
    gk = GKClustering(5, random_state=0).fit(X)
    U = gk.memberships_
    assert U.shape == (len(X), 5)
    assert U.min() >= 0 and U.max() <= 1
    np.testing.assert_allclose(U.sum(axis=1), 1.0)
    assert np.all(np.linalg.eigvalsh(gk.covariances_) > 0)
    np.testing.assert_allclose(np.linalg.det(gk.norm_matrices_), 1.0, rtol=1e-8)
    np.testing.assert_allclose(gk.transform(X), U, atol=1e-10)
    np.testing.assert_array_equal(gk.predict(X), gk.labels_)
    assert -gk.score(X) == pytest.approx(gk.objective_, rel=1e-9)
    assert gk.converged_ and 0 < gk.n_iter_ <= gk.max_iter


def test_memberships_are_invariant_to_feature_scaling():
    X, _ = _crossing_bars(seed=5)
    init = X[[0, 150]]
    scale = np.array([1000.0, 0.001])
    a = GKClustering(2, init=init).fit(X)
    b = GKClustering(2, init=init * scale).fit(X * scale)
    np.testing.assert_allclose(a.memberships_, b.memberships_, atol=1e-8)
    np.testing.assert_allclose(
        b.cluster_centers_, a.cluster_centers_ * scale, rtol=1e-7
    )


# Units (x1e-3 to x1e150, including ones whose squares the old standardisation
# took for constant data) and origins (time stamps of 1e5 and 1.7e9 s).
UNITS = [(1e-3, 0.0), (1e3, 0.0), (1.0, 1e5), (1.0, 1.7e9), (1e3, 1e5)]
UNITS += [(1e-150, 0.0), (1e150, 0.0)]


@pytest.mark.parametrize(("unit", "origin"), UNITS)
def test_partition_does_not_depend_on_units_or_origin(unit, origin):
    X, _ = _crossing_bars(seed=5)
    probes = np.random.default_rng(1).uniform(-6, 6, (200, 2))
    a = GKClustering(3, random_state=0).fit(X)
    b = GKClustering(3, random_state=0).fit(X * unit + origin)
    np.testing.assert_array_equal(b.labels_, a.labels_)
    np.testing.assert_allclose(
        b.transform(probes * unit + origin), a.transform(probes), atol=1e-5
    )
    # Centres far from the origin carry the round-off of their magnitude.
    np.testing.assert_allclose(
        (b.cluster_centers_ - origin) / unit,
        a.cluster_centers_,
        atol=1e-8 + 1e-15 * origin / unit,
    )
    np.testing.assert_allclose(b.covariances_ / unit**2, a.covariances_, rtol=1e-6)
    assert b.objective_ / unit**2 == pytest.approx(a.objective_, rel=1e-6)


@pytest.mark.parametrize("unit", [1e300, 1e-300])
def test_units_whose_squares_leave_float64_raise(unit):
    X, _ = _crossing_bars(seed=5)
    with pytest.raises(ValueError, match=r"X column\(s\) \[0, 1\] have a spread"):
        GKClustering(3, random_state=0).fit(X * unit)


def test_points_too_far_for_float64_raise():
    X, _ = _crossing_bars(seed=5)
    gk = GKClustering(3, random_state=0).fit(X)
    assert np.all(np.isfinite(gk.transform([[1e100, 0.0]])))
    for method in (gk.transform, gk.predict, gk.score):
        with pytest.raises(ValueError, match="so far from the clusters"):
            method([[1e200, 0.0]])


def test_fewer_positive_weights_than_clusters_raise():
    X, _ = _crossing_bars(seed=5)
    weights = np.zeros(len(X))
    weights[:2] = 1.0
    with pytest.raises(ValueError, match="2 positive weight"):
        GKClustering(3, random_state=0).fit(X, sample_weight=weights)


def test_cluster_volume_scales_objective_only():
    X, _ = _crossing_bars(seed=6)
    a = GKClustering(3, random_state=0).fit(X)
    b = GKClustering(3, cluster_volume=8.0, random_state=0).fit(X)
    np.testing.assert_allclose(a.memberships_, b.memberships_, atol=1e-10)
    assert b.objective_ == pytest.approx(8.0**0.5 * a.objective_)  # ρ^(1/d), d = 2


def test_integer_sample_weights_equal_repeated_samples():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(40, 2))
    w = rng.integers(1, 4, size=40)
    init = X[:3]
    a = GKClustering(3, init=init).fit(X, sample_weight=w)
    b = GKClustering(3, init=init).fit(np.repeat(X, w, axis=0))
    np.testing.assert_allclose(a.cluster_centers_, b.cluster_centers_, rtol=1e-6)
    assert a.objective_ == pytest.approx(b.objective_, rel=1e-6)


def test_n_init_keeps_the_best_run():
    X, _ = _crossing_bars(seed=8)
    single = [GKClustering(6, random_state=s).fit(X).objective_ for s in range(4)]
    best = GKClustering(6, n_init=8, random_state=0).fit(X).objective_
    assert best <= np.median(single) + 1e-9


def _assert_finite_fit(gk, X):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        gk.fit(X)
        U = gk.transform(X)
    for value in (
        gk.cluster_centers_,
        gk.covariances_,
        gk.norm_matrices_,
        U,
        gk.objective_,
    ):
        assert np.all(np.isfinite(value))
    np.testing.assert_allclose(U.sum(axis=1), 1.0)


@pytest.mark.parametrize(
    "X",
    [
        np.c_[np.linspace(0, 1, 60), 2 * np.linspace(0, 1, 60) + 1],  # straight line
        np.full((30, 3), 4.2),  # constant data
        np.repeat(np.random.default_rng(0).normal(size=(5, 2)), 12, axis=0),  # dups
        np.c_[np.random.default_rng(1).normal(size=(50, 2)), np.zeros(50)],  # plane
        np.c_[np.linspace(0, 1, 40), np.zeros(40)] + 1e8,  # far from the origin
    ],
    ids=["line", "constant", "duplicates", "plane", "offset-line"],
)
def test_degenerate_data_gives_finite_results(X):
    _assert_finite_fit(GKClustering(4, random_state=0), X)


def test_as_many_clusters_as_distinct_points():
    X = np.repeat(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [3.0, 3.0]]), 5, axis=0)
    gk = GKClustering(4, random_state=0)
    _assert_finite_fit(gk, X)
    assert len(np.unique(gk.labels_)) == 4


def test_convergence_warning_at_max_iter():
    X, _ = _crossing_bars(seed=9)
    with pytest.warns(ConvergenceWarning, match="did not converge"):
        gk = GKClustering(4, max_iter=2, tol=1e-12, random_state=0).fit(X)
    assert not gk.converged_ and gk.n_iter_ == 2


def test_pandas_output_names_membership_columns():
    pd = pytest.importorskip("pandas")
    X, _ = _crossing_bars(seed=10)
    gk = GKClustering(3, random_state=0).set_output(transform="pandas")
    out = gk.fit_transform(X)
    assert isinstance(out, pd.DataFrame)
    assert list(out.columns) == ["gkclustering0", "gkclustering1", "gkclustering2"]


def test_bad_input_raises():
    X, _ = _crossing_bars(seed=11)
    with pytest.raises(ValueError, match="n_clusters=500"):
        GKClustering(500).fit(X)
    with pytest.raises(ValueError, match="init centres must have shape"):
        GKClustering(3, init=np.zeros((2, 2))).fit(X)
    bad = X.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        GKClustering(3).fit(bad)
    with pytest.raises(ValueError, match="fuzzifier"):
        GKClustering(3, fuzzifier=1.0).fit(X)
    with pytest.raises(ValueError, match="init centres must be finite"):
        GKClustering(2, init=[[np.nan, 0.0], [1.0, 1.0]]).fit(X)
    gk = GKClustering(3, random_state=0).fit(X)
    with pytest.raises(ValueError, match="features"):
        gk.predict(X[:, :1])


def test_function_interface_matches_estimator():
    X, _ = _crossing_bars(seed=12)
    result = gustafson_kessel(X, 3, random_state=0)
    gk = GKClustering(3, random_state=0).fit(X)
    np.testing.assert_allclose(result.centers, gk.cluster_centers_)
    assert result.objective == gk.objective_
