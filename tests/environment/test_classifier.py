"""EnvironmentClassifier: Eqs. (26)-(29) against loops, quality, degenerate clouds."""

import tracemalloc
import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn import GKClustering
from t2fmp_sklearn.datasets import load_point_cloud, make_point_cloud
from t2fmp_sklearn.environment import EnvironmentClassifier, distance_losses

# Margins of the exact answer, in units of the largest bounding-box width W:
# "near" positions (inside the shape or touching it) should be collision, "far"
# positions free. The query box is the cloud's, grown by 0.25 W on every side.
NEAR, FAR = 0.01, 0.1


def _clusterer(**params):
    """The classifier's default clusterer with some parameters changed."""
    return GKClustering(**{"tol": 1e-3, "max_condition": 100.0, **params})


def _naive_gamma(X, P, centers, norms, m, gain, weights=None):
    """Eqs. (5), (26)-(29) with per-point loops: memberships, J, η², Γ."""

    def memberships_and_loss(p):
        D = np.array(
            [(p - c) @ A @ (p - c) for c, A in zip(centers, norms, strict=True)]
        )
        if np.any(D == 0):
            mu = (D == 0) / np.sum(D == 0)
        else:
            mu = np.array(
                [1 / np.sum((D[i] / D) ** (1 / (m - 1))) for i in range(len(D))]
            )
        return mu, float(np.sum(mu**m * D))

    cloud_losses = np.array([memberships_and_loss(p)[1] for p in P])
    eta2 = np.average(cloud_losses, weights=weights)
    rows = [memberships_and_loss(x) for x in X]
    mu = np.array([r[0] for r in rows])
    J = np.array([r[1] for r in rows])
    return mu, J, eta2, J / (gain * eta2)


def _query_truth(clean, n_query, seed):
    """Query positions in the grown box and their distance to the clean cloud / W."""
    low, high = clean.min(axis=0), clean.max(axis=0)
    width = np.max(high - low)
    rng = np.random.default_rng(seed)
    queries = rng.uniform(
        low - 0.25 * width, high + 0.25 * width, (n_query, clean.shape[1])
    )
    return queries, cKDTree(clean).query(queries)[0] / width, width


def _fractions(env, queries, truth, far=FAR):
    collision = env.predict(queries) == -1
    return collision[truth <= NEAR].mean(), 1.0 - collision[truth >= far].mean()


# ---------------------------------------------------------------------------
# The definition of Γ
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("fuzzifier", [2.0, 1.6, 3.0])
@pytest.mark.parametrize("n_features", [2, 3])
def test_gamma_matches_naive_loops(fuzzifier, n_features):
    rng = np.random.default_rng(0)
    P = rng.normal(size=(120, n_features)) * np.arange(1, n_features + 1)
    env = EnvironmentClassifier(
        4, clusterer=_clusterer(fuzzifier=fuzzifier), gain=1.5, random_state=0
    ).fit(P)
    X = rng.normal(size=(30, n_features)) * 3
    mu, J, eta2, gamma = _naive_gamma(
        X, P, env.cluster_centers_, env.norm_matrices_, fuzzifier, 1.5
    )
    np.testing.assert_allclose(env.transform(X), mu, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(env.distance_loss(X), J, rtol=1e-10)
    assert env.eta2_ == pytest.approx(eta2, rel=1e-10)
    assert env.threshold_ == pytest.approx(1.5 * eta2, rel=1e-10)
    np.testing.assert_allclose(env.score_samples(X), gamma, rtol=1e-10)


def test_eta2_is_the_weighted_mean_loss_of_the_whole_cloud():
    rng = np.random.default_rng(1)
    P = rng.normal(size=(400, 2))
    w = rng.uniform(0.0, 2.0, 400)
    env = EnvironmentClassifier(5, max_samples=100, random_state=0).fit(
        P, sample_weight=w
    )
    assert env.max_samples_ == 100  # clustered on a subsample ...
    _, _, eta2, _ = _naive_gamma(
        P[:1], P, env.cluster_centers_, env.norm_matrices_, 2.0, 2.0, weights=w
    )
    assert env.eta2_ == pytest.approx(eta2, rel=1e-10)  # ... η² over all points


def test_distance_loss_is_zero_on_a_centre_and_at_most_the_nearest_distance():
    rng = np.random.default_rng(2)
    centers = rng.normal(size=(5, 3))
    A = np.stack([np.diag(rng.uniform(0.5, 2.0, 3)) for _ in range(5)])
    X = np.vstack([centers, rng.normal(size=(50, 3))])
    loss = distance_losses(X, centers, A, fuzzifier=2.5)
    assert np.all(loss[:5] == 0.0)
    D = np.einsum("nli,lij,nlj->nl", X[:, None] - centers, A, X[:, None] - centers)
    assert np.all(loss[5:] > 0) and np.all(loss <= D.min(axis=1) * (1 + 1e-12))


def test_decision_function_and_predict_follow_gamma():
    X = make_point_cloud("c", 1000, random_state=0)
    env = EnvironmentClassifier(10, random_state=0).fit(X)
    Q = np.random.default_rng(3).uniform(-1.5, 1.5, (500, 2))
    gamma = env.score_samples(Q)
    np.testing.assert_array_equal(env.decision_function(Q), gamma - 1.0)
    np.testing.assert_array_equal(env.predict(Q), np.where(gamma >= 1.0, 1, -1))
    assert set(np.unique(env.predict(Q))) == {-1, 1}
    # A position exactly on the boundary (Γ = 1) is free.
    env.threshold_ = env.distance_loss(Q[:1])[0]
    assert env.score_samples(Q[:1])[0] == 1.0 and env.predict(Q[:1])[0] == 1


def test_larger_gain_gives_a_larger_collision_area():
    X = make_point_cloud("u", 1500, random_state=0)
    Q = np.random.default_rng(4).uniform(-1.5, 1.5, (4000, 2))
    collisions = []
    for gain in (0.5, 1.0, 2.0, 4.0, 8.0):
        env = EnvironmentClassifier(10, gain=gain, random_state=0).fit(X)
        collisions.append(env.predict(Q) == -1)
    for smaller, larger in zip(collisions[:-1], collisions[1:], strict=True):
        assert np.all(larger[smaller])  # nested areas ...
        assert larger.sum() > smaller.sum()  # ... strictly growing


def test_gamma_does_not_depend_on_units_or_cluster_volume():
    X = make_point_cloud("torus", 800, random_state=0)
    Q = np.random.default_rng(12).uniform(-1.5, 1.5, (300, 3))
    metres = EnvironmentClassifier(8, random_state=0).fit(X)
    millimetres = EnvironmentClassifier(8, random_state=0).fit(1000 * X)
    np.testing.assert_allclose(
        millimetres.score_samples(1000 * Q), metres.score_samples(Q), rtol=1e-6
    )
    volume = EnvironmentClassifier(
        8, clusterer=_clusterer(cluster_volume=5.0), random_state=0
    ).fit(X)
    np.testing.assert_allclose(volume.score_samples(Q), metres.score_samples(Q))
    assert volume.eta2_ == pytest.approx(5.0 ** (1 / 3) * metres.eta2_)


@pytest.mark.parametrize(
    ("unit", "origin"),
    [(1e-3, 0.0), (1e3, 0.0), (1.0, 1e5), (1.0, 1.7e9), (1e-150, 0.0), (1e150, 0.0)],
)
def test_gamma_does_not_depend_on_units_or_origin(unit, origin):
    X = make_point_cloud("c", 1500, random_state=0)
    Q = np.random.default_rng(1).uniform(X.min(0) - 0.5, X.max(0) + 0.5, (500, 2))
    reference = EnvironmentClassifier(8, random_state=0).fit(X)
    moved = EnvironmentClassifier(8, random_state=0).fit(X * unit + origin)
    np.testing.assert_allclose(
        moved.score_samples(Q * unit + origin), reference.score_samples(Q), rtol=1e-4
    )
    np.testing.assert_array_equal(
        moved.predict(Q * unit + origin), reference.predict(Q)
    )


@pytest.mark.parametrize("unit", [1e300, 1e-300])
def test_units_whose_squares_leave_float64_raise(unit):
    X = make_point_cloud("c", 500, random_state=0)
    with pytest.raises(ValueError, match="have a spread"):
        EnvironmentClassifier(5, random_state=0).fit(X * unit)


def test_positions_far_beyond_float64_distances_are_free():
    X = make_point_cloud("c", 500, random_state=0)
    env = EnvironmentClassifier(5, random_state=0).fit(X)
    far = [[1e200, 0.0], [0.0, -1e160], [1e100, 1e100]]
    with warnings.catch_warnings():
        # Γ = J / (λ η²) may overflow to infinity there: free all the same.
        warnings.filterwarnings("ignore", "overflow", RuntimeWarning)
        gamma = env.score_samples(far)
        labels = env.predict(far)
    assert not np.any(np.isnan(gamma)) and np.all(gamma > 1e100)
    np.testing.assert_array_equal(labels, 1)  # NaN distances said "collision"


def test_transform_supports_set_output():
    pd = pytest.importorskip("pandas")
    X = make_point_cloud("ring", 300, random_state=0)
    env = EnvironmentClassifier(4, random_state=0).set_output(transform="pandas")
    frame = env.fit_transform(X)
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == [f"environmentclassifier{i}" for i in range(4)]
    np.testing.assert_allclose(frame.sum(axis=1), 1.0)


def test_integer_sample_weights_equal_repeated_points():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(60, 2))
    w = rng.integers(1, 4, size=60)
    env = EnvironmentClassifier(3, clusterer=_clusterer(init=X[:3]))
    a = clone(env).fit(X, sample_weight=w)
    b = clone(env).fit(np.repeat(X, w, axis=0))
    np.testing.assert_allclose(a.cluster_centers_, b.cluster_centers_, rtol=1e-6)
    assert a.eta2_ == pytest.approx(b.eta2_, rel=1e-6)


def test_zero_weight_points_are_left_out_of_the_clustering():
    rng = np.random.default_rng(6)
    X = rng.normal(size=(80, 2))
    w = np.r_[np.ones(50), np.zeros(30)]
    a = EnvironmentClassifier(3, random_state=0).fit(X, sample_weight=w)
    b = EnvironmentClassifier(3, random_state=0).fit(X[:50])
    np.testing.assert_allclose(a.cluster_centers_, b.cluster_centers_)
    assert a.eta2_ == pytest.approx(b.eta2_)


# ---------------------------------------------------------------------------
# Classification quality against the exact answer
# ---------------------------------------------------------------------------

SHAPES = ["c", "ring", "u", "torus", "cup", "wall"]


@pytest.fixture(scope="module")
def shape_results():
    """Near-collision and far-free fractions per shape and outlier fraction."""
    results = {}
    for shape in SHAPES:
        clean = make_point_cloud(shape, 3000, random_state=0)
        queries, truth, width = _query_truth(clean, 4000, seed=1)
        for fraction in (0.0, 0.1, 0.3):
            cloud = make_point_cloud(
                shape, 3000, outlier_fraction=fraction, random_state=0
            )
            with warnings.catch_warnings():
                # Clouds with flat parts and outliers may need more than max_iter
                # iterations to meet tol; the partition is the best one reached.
                warnings.simplefilter("ignore", ConvergenceWarning)
                env = EnvironmentClassifier(random_state=0).fit(cloud)
            near, far = _fractions(env, queries, truth)
            _, far2 = _fractions(env, queries, truth, far=2 * FAR)
            centre_distance = cKDTree(clean).query(env.cluster_centers_)[0] / width
            results[shape, fraction] = near, far, far2, centre_distance
    return results


@pytest.mark.parametrize("shape", SHAPES)
def test_clean_clouds_are_classified_like_the_exact_answer(shape_results, shape):
    near, far, _, _ = shape_results[shape, 0.0]
    assert near >= 0.85  # inside the shape or touching it: collision
    assert far >= 0.97  # beyond 0.1 W: free


@pytest.mark.parametrize("shape", SHAPES)
def test_noisy_clouds_are_classified_well(shape_results, shape):
    near, far, _, _ = shape_results[shape, 0.1]
    assert near >= 0.95 and far >= 0.9
    near, _, far2, _ = shape_results[shape, 0.3]
    assert near >= 0.95 and far2 >= 0.7  # 30 %: the boundary moves out, < 0.2 W


@pytest.mark.parametrize("shape", SHAPES)
def test_ten_percent_outliers_barely_change_the_free_area(shape_results, shape):
    """The paper's robustness claim: the far-free fraction stays close to clean."""
    clean_far = shape_results[shape, 0.0][1]
    noisy_far = shape_results[shape, 0.1][1]
    assert clean_far - noisy_far <= 0.08


@pytest.mark.parametrize("shape", ["c", "ring", "u"])
def test_cluster_centres_stay_in_the_dense_part_of_a_noisy_cloud(shape_results, shape):
    # Outliers cover 4x the shape's area here, so centres drawn among all points
    # would be on the shape only about half of the time.
    assert np.mean(shape_results[shape, 0.1][3] <= 0.02) >= 0.8
    assert np.mean(shape_results[shape, 0.3][3] <= 0.02) >= 0.6


def test_real_bunny_scan_is_classified_like_the_exact_answer(data_file):
    clean = load_point_cloud(data_file("pointclouds-probreg/bunny-x.txt"))
    queries, truth, _ = _query_truth(clean, 4000, seed=2)
    env = EnvironmentClassifier(random_state=0).fit(clean)
    near, far = _fractions(env, queries, truth)
    assert near >= 0.95 and far >= 0.97
    silhouette = clean[:, :2]  # the 2-D view, as the paper's 2-D clouds
    queries, truth, _ = _query_truth(silhouette, 4000, seed=3)
    near, far = _fractions(
        EnvironmentClassifier(random_state=0).fit(silhouette), queries, truth
    )
    assert near >= 0.85 and far >= 0.97


def test_one_dimensional_cloud():
    rng = np.random.default_rng(7)
    X = np.r_[rng.uniform(0, 1, 300), rng.uniform(3, 4, 300)][:, None]
    env = EnvironmentClassifier(2, random_state=0).fit(X)
    inside, outside = [[0.5], [0.3], [3.5], [3.7]], [[2.0], [-1.0], [6.0]]
    assert np.all(env.predict(inside) == -1)
    assert np.all(env.predict(outside) == 1)


# ---------------------------------------------------------------------------
# Large clouds and degenerate clouds
# ---------------------------------------------------------------------------


def test_million_point_cloud_fits_quickly_in_linear_memory():
    rng = np.random.default_rng(8)
    n = 10**6
    X = np.c_[rng.uniform(-1, 1, n), 0.01 * rng.normal(size=n), rng.uniform(-1, 1, n)]
    tracemalloc.start()
    try:
        env = EnvironmentClassifier(random_state=0).fit(X)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert env.max_samples_ == 250 * 20
    # A single (n_clusters, n) array would take 160 MB; the cloud is 24 MB.
    assert peak < 64 * 2**20
    chunk = X[::1000]
    assert np.all(np.isfinite(env.score_samples(chunk)))
    assert env.eta2_ == pytest.approx(np.mean(env.distance_loss(X)), rel=1e-12)


@pytest.mark.parametrize(
    ("max_samples", "expected"), [("auto", 750), (400, 400), (None, 1000), (5000, 1000)]
)
def test_subsample_size(max_samples, expected):
    X = make_point_cloud("disk", 1000, random_state=0)
    env = EnvironmentClassifier(3, max_samples=max_samples, random_state=0).fit(X)
    assert env.max_samples_ == expected
    again = EnvironmentClassifier(3, max_samples=max_samples, random_state=0).fit(X)
    np.testing.assert_array_equal(env.cluster_centers_, again.cluster_centers_)


def _degenerate_clouds():
    rng = np.random.default_rng(9)
    return {
        "wall": make_point_cloud("wall", 600, random_state=0),
        "table top": np.c_[rng.uniform(-1, 1, (600, 2)), np.full(600, 0.7)],
        "collinear": np.outer(rng.uniform(-1, 1, 300), [1.0, 2.0, -1.0]),
        "duplicated": np.repeat(rng.normal(size=(6, 3)), 50, axis=0),
        "identical": np.ones((60, 3)),
        "as many points as clusters": rng.normal(size=(20, 3)),
        "far from the origin": make_point_cloud("c", 500, random_state=0) + 1e6,
    }


@pytest.mark.parametrize("name", list(_degenerate_clouds()))
def test_degenerate_clouds_give_finite_gamma_without_warnings(name):
    X = _degenerate_clouds()[name]
    scale = np.max(np.abs(X - X.mean(axis=0))) + 1.0
    Q = np.vstack(
        [
            X[:20],
            X.mean(axis=0)
            + scale * np.random.default_rng(10).normal(size=(50, X.shape[1])),
        ]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = EnvironmentClassifier(random_state=0).fit(X)
        gamma = env.score_samples(Q)
        memberships = env.transform(Q)
    assert np.all(np.isfinite(gamma)) and np.all(gamma >= 0)
    assert np.all(np.isfinite(memberships))
    assert np.isfinite(env.eta2_) and env.eta2_ > 0
    assert np.mean(gamma[:20] < 1.0) >= 0.5  # the cloud itself is mostly collision
    far = X.mean(axis=0) + 10 * scale
    assert env.predict(far[None])[0] == 1


def test_flat_wall_gets_a_collision_slab_not_a_membrane():
    """max_condition bounds flatness: positions just off a plane are collision."""
    X = make_point_cloud("wall", 2000, random_state=0)  # the plane y = 0
    rng = np.random.default_rng(11)
    off = np.c_[
        rng.uniform(-0.8, 0.8, 500), np.full(500, 0.01), rng.uniform(-0.8, 0.8, 500)
    ]
    assert (
        np.mean(EnvironmentClassifier(random_state=0).fit(X).predict(off) == -1) > 0.9
    )
    membrane = EnvironmentClassifier(
        clusterer=_clusterer(max_condition=1e15), random_state=0
    ).fit(X)
    assert np.mean(membrane.predict(off) == -1) < 0.1


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("X", "match"),
    [
        (np.empty((0, 3)), "0 sample"),
        (np.array([[0.0, np.nan, 1.0]] * 30), "NaN"),
        (np.array([[0.0, np.inf, 1.0]] * 30), "infinity"),
        (np.ones((5, 3)), "n_samples=5 should be >= n_clusters=20"),
        (np.ones(30), "Expected 2D array"),
    ],
)
def test_bad_clouds_raise_clear_errors(X, match):
    with pytest.raises(ValueError, match=match):
        EnvironmentClassifier().fit(X)


def test_bad_positions_and_parameters_raise_clear_errors():
    X = make_point_cloud("torus", 500, random_state=0)
    env = EnvironmentClassifier(5, random_state=0).fit(X)
    with pytest.raises(ValueError, match="3 features"):
        env.predict(X[:, :2])
    with pytest.raises(ValueError, match="NaN"):
        env.score_samples([[0.0, np.nan, 0.0]])
    with pytest.raises(ValueError, match="init centres must have shape"):
        EnvironmentClassifier(5, clusterer=_clusterer(init=X[:4])).fit(X)
    with pytest.raises(ValueError, match="max_samples=3 should be >= n_clusters=5"):
        EnvironmentClassifier(5, max_samples=3).fit(X)
    with pytest.raises(ValueError, match="gain"):
        EnvironmentClassifier(gain=0.0).fit(X)
    with pytest.raises(ValueError, match="with positive weight"):
        EnvironmentClassifier(5).fit(X, sample_weight=np.r_[np.ones(4), np.zeros(496)])


@pytest.mark.parametrize("gain, unit", [(5e-324, 1.0), (1e-310, 1.0), (1e308, 100.0)])
def test_gains_for_which_gamma_leaves_the_float_range_are_refused(gain, unit):
    X = unit * make_point_cloud("torus", 500, random_state=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a clear error, not a RuntimeWarning
        with pytest.raises(ValueError, match="gain=.* is out of range"):
            EnvironmentClassifier(5, gain=gain, random_state=0).fit(X)


@pytest.mark.parametrize("gain", [1e-300, 1e-6, 1e6])
def test_extreme_gains_within_range_keep_the_cloud_classified(gain):
    X = make_point_cloud("torus", 500, random_state=0)
    env = EnvironmentClassifier(5, gain=gain, random_state=0).fit(X)
    gamma = env.score_samples(X)
    assert np.all(np.isfinite(gamma))
    # A tiny gain shrinks the collision area to the centres, a huge one grows it
    # over the whole cloud.
    fraction = np.mean(env.predict(X) == -1)
    assert fraction < 0.05 if gain < 1 else fraction == 1.0


# ---------------------------------------------------------------------------
# The clusterer
# ---------------------------------------------------------------------------


def test_default_clusterer_is_the_stated_one_and_is_searchable():
    X = make_point_cloud("ring", 600, random_state=0)
    Q = np.random.default_rng(3).uniform(-1.5, 1.5, (200, 2))
    default = EnvironmentClassifier(6, random_state=0).fit(X)
    explicit = EnvironmentClassifier(6, clusterer=_clusterer(), random_state=0).fit(X)
    np.testing.assert_array_equal(default.score_samples(Q), explicit.score_samples(Q))
    assert default.fuzzifier_ == 2.0
    params = explicit.get_params()
    assert params["clusterer__max_condition"] == 100.0
    explicit.set_params(clusterer__fuzzifier=1.5)
    assert explicit.clusterer.fuzzifier == 1.5


def test_clusterer_is_not_changed_and_its_clusters_are_overridden():
    X = make_point_cloud("ring", 600, random_state=0)
    clusterer = _clusterer(n_clusters=2, fuzzifier=1.8)
    env = EnvironmentClassifier(5, clusterer=clusterer, random_state=0).fit(X)
    assert env.cluster_centers_.shape == (5, 2) and env.fuzzifier_ == 1.8
    assert clusterer.n_clusters == 2 and not hasattr(clusterer, "cluster_centers_")
    with pytest.raises(ValueError, match="tol"):
        EnvironmentClassifier(5, clusterer=_clusterer(tol=-1.0)).fit(X)
    with pytest.warns(ConvergenceWarning, match="EnvironmentClassifier.*max_iter=1"):
        EnvironmentClassifier(5, clusterer=_clusterer(max_iter=1)).fit(X)
