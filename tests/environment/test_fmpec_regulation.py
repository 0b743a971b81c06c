"""FMPEC's minimal regulation: the least change of the learnt T2FMP.

The learnt model is kept (antecedents, defaults), the colliding segments are put
beyond their planes, the ends stay, the trajectory stays smooth, and the path far
from the obstacle stays where it was.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree
from test_fmpec import dense_inputs, fitted, scene

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier
from t2fmp_sklearn.environment._certification import PathCheck
from t2fmp_sklearn.environment._planes import colliding_runs
from t2fmp_sklearn.environment._regulation import (
    ChangeBasis,
    least_distance,
    refined_inputs,
)
from t2fmp_sklearn.fuzzy import OutputBounds
from t2fmp_sklearn.fuzzy._constraints import solve_constrained_lsq
from t2fmp_sklearn.metrics import refinement_test

# Learnt points this far from the obstacle (in units of the trajectory's extent)
# are clearly free: the regulated path stays within FREE_DEVIATION of them.
FREE_MARGIN, FREE_DEVIATION = 0.2, 0.02


def _extent(trajectory):
    return float(np.ptp(trajectory, axis=0).max())


# ---------------------------------------------------------------------------
# The pieces
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(5))
def test_least_distance_matches_clarabel(seed):
    rng = np.random.default_rng(seed)
    n_vars, n_rows = 12, 40
    M = rng.standard_normal((n_rows, n_vars))
    d = rng.standard_normal(n_rows)  # feasible: y = t u with M u > 0 for some u
    M[:, 0] = np.abs(M[:, 0]) + 0.1
    y = least_distance(M, d)
    reference = solve_constrained_lsq(np.eye(n_vars), np.zeros(n_vars), M, d)
    np.testing.assert_allclose(y, reference, atol=1e-6)
    assert np.all(M @ y >= d - 1e-9)


def test_least_distance_reports_infeasible_rows():
    M = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    assert least_distance(M, np.array([1.0, 0.0, 0.0])) is None  # x >= 1, x <= 0
    np.testing.assert_allclose(least_distance(M, np.array([1.0, -2.0, 0.5])), [1, 0.5])


def test_change_basis_is_the_change_of_the_trajectory():
    # δξ = B x: the output of Eq. (18) is linear in the coefficients (to the
    # round-off of intercepts of size 1e5 times the slopes, the input shifted).
    X, y, groups, *_ = scene("sphere")
    t2fmp = Type2FuzzyRegressor(8, random_state=0).fit(X + 1e5, y, groups=groups)
    queries = dense_inputs(X + 1e5, 501)
    rules = [np.array([0, 3, 5]), np.arange(8), np.array([], dtype=int)]
    basis = ChangeBasis(t2fmp, rules, queries)
    x = np.random.default_rng(0).normal(0, 0.1, basis.n_vars)
    changed = basis.apply(x).predict(queries) - t2fmp.predict(queries)
    designs = basis.designs(queries)
    for r, design in enumerate(designs):
        np.testing.assert_allclose(
            changed[:, r], design @ x[basis.slices[r]], rtol=0, atol=1e-8
        )
    np.testing.assert_array_equal(changed[:, 2], 0.0)


def test_refined_inputs_keep_the_inputs_and_split_every_step():
    inputs = np.array([[0.0, 1.0], [1.0, 1.0], [3.0, 2.0]])
    refined = refined_inputs(inputs, 4)
    assert refined.shape == (9, 2)
    np.testing.assert_array_equal(refined[::4], inputs)
    np.testing.assert_allclose(refined[5], [1.5, 1.25])


# ---------------------------------------------------------------------------
# The regulated T2FMP
# ---------------------------------------------------------------------------

SCENES_2D_3D = ["disk", "c noisy", "sphere", "box", "cup", "torus", "letter 3-D"]


@pytest.mark.parametrize("name", ["disk", "sphere", "letter"])
def test_learnt_model_is_kept_but_its_coefficients(name):
    fmpec = fitted(name)
    assert fmpec.n_iter_ >= 1
    for before, after in zip(
        fmpec.original_estimator_.models_, fmpec.estimator_.models_, strict=True
    ):
        for field in ("centers", "norm_matrices", "input_norms", "softening"):
            np.testing.assert_array_equal(getattr(after, field), getattr(before, field))
        np.testing.assert_array_equal(after.membership_spread, before.membership_spread)
        assert after.interval == before.interval == "proportional"
    assert not np.allclose(
        fmpec.estimator_.models_[0].lower_coef,
        fmpec.original_estimator_.models_[0].lower_coef,
    )


@pytest.mark.parametrize("name", SCENES_2D_3D + ["letter"])
def test_ends_stay_where_they_were(name):
    fmpec = fitted(name)
    extent = _extent(fmpec.original_trajectory_)
    np.testing.assert_allclose(
        fmpec.trajectory_[[0, -1]],
        fmpec.original_trajectory_[[0, -1]],
        rtol=0,
        atol=1e-9 * extent,
    )


@pytest.mark.parametrize("name", ["disk", "c", "sphere", "torus", "letter 3-D"])
def test_colliding_segments_lie_beyond_their_planes(name):
    fmpec = fitted(name)
    extent = _extent(fmpec.original_trajectory_)
    inputs = fmpec.evaluation_inputs_
    for plane in fmpec.planes_:
        segment = refined_inputs(inputs[plane.first : plane.last + 1], 2)
        side = fmpec.predict(segment) @ plane.normal + plane.offset
        assert side.min() >= -1e-6 * extent  # on the origin's side of Λc


@pytest.mark.parametrize(
    ("name", "keep_shape"),
    [("disk", False), ("c", False), ("sphere", False), ("torus", False)]
    + [("letter", True), ("letter 3-D", False), ("letter 3-D", True)],
)
def test_regulated_trajectory_is_twice_differentiable(name, keep_shape):
    X = scene(name)[0]
    fmpec = fitted(name, keep_shape)
    assert fmpec.converged_ and fmpec.n_iter_ >= 1
    result = refinement_test(fmpec.predict, X.min(), X.max(), n_points=1000)
    assert result.velocity_ratio > 3.5 and result.acceleration_ratio > 3.5


def test_paper_regulation_keeps_the_printed_kinks():
    # The paper's Step C works on the clipped memberships of Eq. (9): the velocity
    # of its trajectory jumps (steps that do not shrink with the sampling).
    X = scene("disk")[0]
    fmpec = fitted("disk", regulation="paper")
    result = refinement_test(fmpec.predict, X.min(), X.max(), n_points=1000)
    assert result.velocity_ratio < 2.0


@pytest.mark.parametrize("name", SCENES_2D_3D)
def test_free_part_stays_on_the_learnt_path(name):
    X, y, groups, cloud, clean, _ = scene(name)
    fmpec = fitted(name)
    queries = dense_inputs(X, 4001)
    learnt, regulated = (
        fmpec.original_estimator_.predict(queries),
        fmpec.predict(queries),
    )
    extent = _extent(learnt)
    free = cKDTree(clean).query(learnt)[0] >= FREE_MARGIN * extent
    assert free.mean() > 0.2
    deviation = np.linalg.norm(regulated - learnt, axis=1)
    assert deviation[free].max() <= FREE_DEVIATION * extent
    # ... while the path near the obstacle moved (it had to).
    assert deviation.max() > 5 * FREE_DEVIATION * extent


def _self_crossings(path):
    """Proper crossings of non-adjacent segments of a 2-D polyline (naive pairs)."""
    a, b = path[:-1], path[1:]
    i, j = np.triu_indices(a.shape[0], k=2)
    r, s, qp = b[i] - a[i], b[j] - a[j], a[j] - a[i]
    cross = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    safe = np.where(cross == 0.0, 1.0, cross)
    t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / safe
    u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / safe
    return int(np.sum((cross != 0.0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)))


@pytest.mark.parametrize("name", ["disk", "c noisy", "sphere", "torus", "letter"])
def test_no_longer_than_half_again_and_no_new_self_crossing(name):
    X = scene(name)[0]
    fmpec = fitted(name)
    queries = dense_inputs(X, 1501)
    learnt, regulated = (
        fmpec.original_estimator_.predict(queries),
        fmpec.predict(queries),
    )
    length = [
        np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in (learnt, regulated)
    ]
    assert length[1] <= 1.5 * length[0]
    # Crossings in the plane of the learnt path (its two principal axes).
    frame = np.linalg.svd(learnt - learnt.mean(axis=0), full_matrices=False)[2][:2]
    assert _self_crossings(regulated @ frame.T) <= _self_crossings(learnt @ frame.T)


def test_estimator_constraints_hold_on_the_changed_local_models():
    X, y, groups, _, _, origin = scene("disk")
    bound = OutputBounds(lower=-0.6, output=1)  # below the path: feasible
    fmpec = FMPEC(
        Type2FuzzyRegressor(8, random_state=0, constraints=[bound]),
        fitted("disk").environment_,
        origin=origin,
    ).fit(X, y, groups=groups)
    assert fmpec.converged_ and fmpec.n_iter_ >= 1
    model = fmpec.estimator_.models_[1]
    ends = np.array([[1.0, X.min()], [1.0, X.max()]])
    for coef in (model.lower_coef, model.upper_coef):
        assert np.all(ends @ coef.T >= -0.6 - 1e-7)


# ---------------------------------------------------------------------------
# Separate collisions (Step A)
# ---------------------------------------------------------------------------


def _check_with(colliding, n_points=20):
    """A PathCheck whose evaluation points ``colliding`` collide."""
    scores = np.full(n_points, 2.0)
    scores[colliding] = 0.5
    empty = np.empty(0, dtype=int)
    return PathCheck(
        scores=scores,
        segment_scores=np.full(n_points - 1, 2.0),
        inner=np.zeros(n_points - 1, dtype=bool),
        colliding_inputs=np.empty((0, 1)),
        colliding_points=np.empty((0, 2)),
        colliding_segments=empty,
        min_score=0.5,
        certified=False,
        n_evaluations=0,
    )


def test_separate_collisions_are_kept_apart_by_a_clear_stretch():
    trajectory = np.c_[np.arange(20.0), np.zeros(20)]
    check = _check_with([3, 4, 5, 12, 13])
    near = colliding_runs(check, trajectory, lambda p: np.zeros(len(p), dtype=bool))
    assert near == [(3, 13)]  # the inside of a shell: one segment, as printed
    away = colliding_runs(check, trajectory, lambda p: p[:, 0] == 9.0)
    assert away == [(3, 5), (12, 13)]
    inner = _check_with([3])._replace(inner=np.eye(1, 19, 15, dtype=bool)[0])
    assert colliding_runs(inner, trajectory, lambda p: p[:, 0] > 0) == [
        (3, 3),
        (15, 16),
    ]


def test_a_stroke_out_of_the_obstacle_and_back_stays():
    # The letter F: its path goes up the stem into a C at the top corner, out
    # along the top bar and back, and down the stem through the C again. The two
    # crossings get a plane each; the top bar, far from the C, stays.
    X, y, groups = make_letter_demos("F", n_demos=5, n_points=300, random_state=0)
    y = y / 10.0
    learnt = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    path = learnt.predict(X[groups == 0])
    corner = path[np.argmin(np.linalg.norm(path - [-0.6, 0.85], axis=1))]
    cloud = corner + 0.25 * make_point_cloud("c", 2000, random_state=0)
    env = EnvironmentClassifier(20, random_state=0).fit(cloud)
    fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=0), env).fit(X, y, groups=groups)
    assert fmpec.converged_
    first = [p for p in fmpec.planes_ if p.first < 150]
    assert len(first) >= 1 and any(p.first >= 150 for p in fmpec.planes_)
    queries = dense_inputs(X, 4001)
    before, after = learnt.predict(queries), fmpec.predict(queries)
    extent = _extent(before)
    free = cKDTree(cloud).query(before)[0] >= FREE_MARGIN * extent
    deviation = np.linalg.norm(after - before, axis=1)
    assert deviation[free].max() <= FREE_DEVIATION * extent
