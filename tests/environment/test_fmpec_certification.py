"""The certified check of FMPEC: the bound of Γ on segments, the bisection, and the
paths that a check at the evaluation points alone declared free."""

import warnings
from functools import cache

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from sklearn.base import BaseEstimator
from test_fmpec import _curve_demos, dense_inputs, fitted, scene, wall_scene

from t2fmp_sklearn import GKClustering, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_point_cloud
from t2fmp_sklearn.environment import (
    FMPEC,
    EnvironmentClassifier,
    FMPECConvergenceWarning,
)
from t2fmp_sklearn.environment._certification import (
    check_path,
    classifier_form,
    core_surface,
    segment_distance_minima,
    segment_lower_bounds,
)
from t2fmp_sklearn.environment._classifier import loss_from_distances

REGULATIONS = ["minimal", "paper"]


def _environment(dim, fuzzifier=2.0):
    shape = "c" if dim == 2 else "torus"
    cloud = make_point_cloud(shape, 1500, random_state=0)
    clusterer = GKClustering(tol=1e-3, max_condition=100.0, fuzzifier=fuzzifier)
    return EnvironmentClassifier(12, clusterer=clusterer, random_state=0).fit(cloud)


def _segments(dim, n, seed=0):
    rng = np.random.default_rng(seed)
    start = rng.uniform(-1.5, 1.5, (n, dim))
    return start, start + rng.normal(0.0, 0.4, (n, dim))


def _naive_distances(points, env):
    """``D_i = (p - e_i)ᵀ A_i (p - e_i)`` by a loop over the clusters."""
    return np.stack(
        [
            np.einsum("ni,ij,nj->n", points - e, A, points - e)
            for e, A in zip(env.cluster_centers_, env.norm_matrices_, strict=True)
        ],
        axis=1,
    )


# ---------------------------------------------------------------------------
# The closed form and the bound
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("fuzzifier", [2.0, 1.5, 3.0])
@pytest.mark.parametrize("dim", [2, 3])
def test_closed_form_loss_is_the_classifiers(dim, fuzzifier):
    # J = Σ μ^m D (Eq. (28) with the memberships of Eq. (5)) = (Σ D^-q)^-(m-1).
    env = _environment(dim, fuzzifier)
    points = np.random.default_rng(1).uniform(-1.5, 1.5, (500, dim))
    D = _naive_distances(points, env)
    q = 1.0 / (fuzzifier - 1.0)
    memberships = 1.0 / np.sum((D[:, :, None] / D[:, None, :]) ** q, axis=2)
    naive = np.sum(memberships**fuzzifier * D, axis=1)
    np.testing.assert_allclose(loss_from_distances(D, fuzzifier), naive, rtol=1e-10)
    np.testing.assert_allclose(naive, env.distance_loss(points), rtol=1e-10)
    # A segment of zero length is a point: its bound is Γ.
    form = classifier_form(env)
    np.testing.assert_allclose(
        segment_lower_bounds(points, points, form),
        env.score_samples(points),
        rtol=1e-10,
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_segment_minima_are_the_minima_along_the_segment(dim):
    env = _environment(dim)
    form = classifier_form(env)
    start, end = _segments(dim, 40)
    minima = segment_distance_minima(start, end, form)
    for k in range(start.shape[0]):  # naive reference: a scalar minimisation
        for i in range(form.centers.shape[0]):

            def distance(tau, k=k, i=i):
                point = start[k] + tau * (end[k] - start[k])
                return _naive_distances(point[None], env)[0, i]

            found = minimize_scalar(
                distance, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12}
            )
            reference = min(found.fun, distance(0.0), distance(1.0))
            assert minima[k, i] <= reference * (1 + 1e-12) + 1e-15
            assert minima[k, i] == pytest.approx(reference, rel=1e-8, abs=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_bound_holds_on_the_segment_and_in_its_tube(dim):
    env = _environment(dim)
    form = classifier_form(env)
    start, end = _segments(dim, 60, seed=2)
    rng = np.random.default_rng(3)
    radius = rng.uniform(0.0, 0.1, start.shape[0])
    plain = segment_lower_bounds(start, end, form)
    tube = segment_lower_bounds(start, end, form, radius)
    assert np.all(tube <= plain)
    tau = np.linspace(0.0, 1.0, 401)
    for k in range(start.shape[0]):
        on = start[k] + tau[:, None] * (end[k] - start[k])
        assert plain[k] <= env.score_samples(on).min() * (1 + 1e-12)
        offsets = rng.normal(size=on.shape)
        offsets /= np.linalg.norm(offsets, axis=1, keepdims=True)
        offsets *= radius[k] * rng.uniform(0, 1, (on.shape[0], 1))
        assert tube[k] <= env.score_samples(on + offsets).min() * (1 + 1e-12)


def test_core_surface_lies_in_the_collision_area():
    for dim in (2, 3):
        env = _environment(dim)
        form = classifier_form(env)
        points = core_surface(form).reshape(form.centers.shape[0], -1, dim)
        for i, cluster in enumerate(points):
            own = _naive_distances(cluster, env)[:, i]
            np.testing.assert_allclose(own, form.threshold, rtol=1e-9)
        assert env.score_samples(points.reshape(-1, dim)).max() <= 1.0 + 1e-9


# ---------------------------------------------------------------------------
# The check of a path, and its bisection
# ---------------------------------------------------------------------------


@cache
def _wall_path():
    """The learnt T2FMP of the wall scene, its 300 evaluation inputs and Γ."""
    X, y, groups, _, env = wall_scene(-0.02)
    t2fmp = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    return t2fmp, np.linspace(X.min(), X.max(), 300)[:, None], env


def test_check_finds_the_wall_between_evaluation_points():
    t2fmp, inputs, env = _wall_path()
    assert env.score_samples(t2fmp.predict(inputs)).min() >= 1.0  # all points free
    check = check_path(t2fmp, env, classifier_form(env), inputs)
    assert not check.certified and check.min_score < 1.0
    (segment,) = np.flatnonzero(check.inner)
    assert check.colliding_inputs.shape[0] >= 1
    found = check.colliding_inputs[:, 0]
    assert np.all((inputs[segment, 0] < found) & (found < inputs[segment + 1, 0]))
    # min_score_ is a Γ that was found, on the trajectory.
    gamma = env.score_samples(t2fmp.predict(check.colliding_inputs))
    assert check.min_score == pytest.approx(gamma.min())
    np.testing.assert_allclose(
        t2fmp.predict(check.colliding_inputs), check.colliding_points
    )
    assert check.segment_scores[segment] == pytest.approx(gamma.min())


def test_depth_limit_leaves_an_unresolved_segment_uncertified():
    t2fmp, inputs, env = _wall_path()
    check = check_path(t2fmp, env, classifier_form(env), inputs, max_depth=0)
    # Nothing found in collision, but the segment across the wall has no
    # certificate: min_score_ is its bound, below one.
    assert check.colliding_inputs.shape[0] == 0 and check.inner.sum() == 1
    assert not check.certified
    assert check.min_score == pytest.approx(check.segment_scores.min())
    assert check.min_score < 1.0 <= check.scores.min()


@pytest.mark.parametrize("n_inputs", [12, 150])
def test_certified_bound_is_below_the_path_everywhere(n_inputs):
    # A path near an obstacle, free: the certified bound is at most the Γ of
    # every point of the curve, between evaluation inputs too.
    fmpec = fitted("disk")
    X = scene("disk")[0]
    inputs = np.linspace(X.min(), X.max(), n_inputs)[:, None]
    env = fmpec.environment_
    check = check_path(fmpec.estimator_, env, classifier_form(env), inputs)
    assert check.certified
    dense = dense_inputs(X)
    gamma = env.score_samples(fmpec.predict(dense))
    assert check.min_score <= gamma.min()
    # Per segment too: each segment's bound is below Γ on it.
    segment = np.searchsorted(inputs[:, 0], dense[:, 0], side="right") - 1
    segment = np.minimum(segment, n_inputs - 2)
    assert np.all(check.segment_scores[segment] <= gamma)


def test_environment_without_the_fuzzy_form_is_rejected():
    class Distance(BaseEstimator):
        """An environment with a Γ but no clusters to certify it with."""

        n_features_in_ = 2

        def fit(self, X):
            return self

        def score_samples(self, X):
            return np.linalg.norm(X, axis=1) / 0.5

        def __sklearn_is_fitted__(self):
            return True

    X, y, groups, *_ = scene("disk")
    with pytest.raises(TypeError, match="EnvironmentClassifier.*cluster_centers_"):
        FMPEC(Type2FuzzyRegressor(4), Distance(), origin=[0.0, 1.6]).fit(
            X, y, groups=groups
        )


# ---------------------------------------------------------------------------
# Paths the check at the evaluation points alone called free
# ---------------------------------------------------------------------------


def _regulated(X, y, groups, env, regulation, **params):
    with warnings.catch_warnings():
        warnings.simplefilter("error", FMPECConvergenceWarning)
        return FMPEC(
            Type2FuzzyRegressor(8, random_state=0),
            env,
            regulation=regulation,
            **params,
        ).fit(X, y, groups=groups)


def _assert_free_along(fmpec, X):
    """Converged, and every point of a dense sampling of the path is free."""
    gamma = fmpec.environment_.score_samples(fmpec.predict(dense_inputs(X, 200001)))
    assert fmpec.converged_ and 1.0 <= fmpec.min_score_ <= gamma.min()


@pytest.mark.parametrize("regulation", REGULATIONS)
def test_thin_wall_crossed_between_300_evaluation_inputs(regulation):
    X, y, groups, _, env = wall_scene(-0.02)
    fmpec = _regulated(
        X, y, groups, env, regulation, origin=[0.0, 1.6], evaluation_inputs=300
    )
    # Every evaluation point of the learnt path is free; the path is not.
    assert env.score_samples(fmpec.original_trajectory_).min() >= 1.0
    learnt = fmpec.original_estimator_.predict(dense_inputs(X, 200001))
    assert env.score_samples(learnt).min() < 1.0
    assert fmpec.n_iter_ >= 1
    _assert_free_along(fmpec, X)


@cache
def shell_scene():
    """A line through a thin spherical shell; demonstrations of 50 points."""
    X, y, groups = _curve_demos(
        3, (-3, -0.3, 0), (3, 0.3, 0), 0.2, lift=0.1, n_points=50
    )
    shell = 0.6 * make_point_cloud("sphere", 3000, random_state=0)
    return X, y, groups, EnvironmentClassifier(40, random_state=0).fit(shell)


@pytest.mark.parametrize("regulation", REGULATIONS)
def test_thin_shell_crossed_between_default_inputs(regulation):
    X, y, groups, env = shell_scene()
    fmpec = _regulated(X, y, groups, env, regulation, origin=[0.0, 0.0, 3.0])
    # The learnt path enters and leaves the shell; one of the crossings (where it
    # enters with the default T2FMP, where it leaves with the paper's
    # identification) lies between two default evaluation inputs (the first
    # demonstration's), with no evaluation point in it.
    dense = dense_inputs(X, 200001)
    colliding = env.score_samples(fmpec.original_estimator_.predict(dense)) < 1.0
    assert not colliding[0]
    edges = np.flatnonzero(np.diff(colliding.astype(int)))
    crossings = np.split(dense[:, 0], edges + 1)[1::2]
    inputs = fmpec.evaluation_inputs_[:, 0]
    missed = [c for c in crossings if not np.any((inputs >= c[0]) & (inputs <= c[-1]))]
    assert len(crossings) == 2 and len(missed) >= 1
    _assert_free_along(fmpec, X)


@cache
def disc_scene(depth=0.057, radius=0.15):
    """A disc that the learnt path enters ``depth`` deep between the 6th and 7th
    of 12 evaluation inputs, whose points are all outside the collision area."""
    X, y, groups = _curve_demos(2, (-2, -0.3), (2, 0.3), 0.2)
    t2fmp = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    middle = np.array([[0.5 * (5 + 6) / 11]])
    point, velocity, _ = t2fmp.predict_derivatives(middle)
    tangent = velocity[0, :, 0] / np.linalg.norm(velocity[0, :, 0])
    centre = point[0] + (radius - depth) * np.array([-tangent[1], tangent[0]])
    disc = centre + radius * make_point_cloud("disk", 1000, random_state=0)
    env = EnvironmentClassifier(10, random_state=0).fit(disc)
    return X, y, groups, env, centre, radius


@pytest.mark.parametrize("regulation", REGULATIONS)
def test_disc_entered_between_coarse_evaluation_inputs(regulation):
    X, y, groups, env, centre, radius = disc_scene()
    fmpec = _regulated(
        X, y, groups, env, regulation, origin=[0.0, 1.6], evaluation_inputs=12
    )
    learnt = fmpec.original_estimator_.predict(dense_inputs(X, 200001))
    depth = radius - np.linalg.norm(learnt - centre, axis=1).min()
    # 0.057 deep by construction for the default T2FMP (deeper with the paper's
    # identification, a slightly different path), between free evaluation points.
    assert depth >= 0.057 - 1e-3
    assert env.score_samples(fmpec.original_trajectory_).min() >= 1.0
    _assert_free_along(fmpec, X)
    regulated = fmpec.predict(dense_inputs(X, 200001))
    assert np.linalg.norm(regulated - centre, axis=1).min() > radius


# ---------------------------------------------------------------------------
# Invariance to an offset of the input
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("disk", {}),
        ("sphere", {}),
        ("letter", {"keep_shape": True}),
        ("disk", {"regulation": "paper"}),
    ],
)
def test_same_result_with_the_time_axis_shifted(name, params):
    X, y, groups, _, _, origin = scene(name)
    reference = fitted(name, **params)
    shifted = FMPEC(
        Type2FuzzyRegressor(8, random_state=0),
        reference.environment_,
        origin=origin,
        **params,
    ).fit(X + 1e5, y, groups=groups)
    extent = float(np.ptp(reference.original_trajectory_, axis=0).max())
    assert shifted.converged_ and shifted.n_iter_ == reference.n_iter_
    np.testing.assert_allclose(
        shifted.trajectory_, reference.trajectory_, rtol=0, atol=1e-3 * extent
    )
    queries = dense_inputs(X, 2001)
    np.testing.assert_allclose(
        shifted.predict(queries + 1e5),
        reference.predict(queries),
        rtol=0,
        atol=1e-3 * extent,
    )
