"""FMPEC (Algorithm 3): collision-free results, plane geometry, Step D, failures."""

import warnings
from functools import cache

import numpy as np
import pytest
from scipy.spatial import cKDTree
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.environment import (
    FMPEC,
    EnvironmentClassifier,
    FMPECConvergenceWarning,
)
from t2fmp_sklearn.environment._planes import _plane_normal
from t2fmp_sklearn.environment._reidentification import _supporting_rows
from t2fmp_sklearn.environment._shape import _scaled_regressor
from t2fmp_sklearn.fuzzy import refit_consequents, type2_weights

# Smallest distance to the clean cloud, in scene units (obstacles of size 0.3 to
# 1.4): the boundary Γ = 1 (gain 2) lies about a tenth of a cluster's size away
# from a surface, 0.015 for the sphere of radius 0.15.
CLEARANCE = 0.01
CONTACT = 0.05  # the original trajectories come closer than this (point spacing)


# ---------------------------------------------------------------------------
# Scenes: demonstrations crossing an obstacle
# ---------------------------------------------------------------------------


def _curve_demos(dim, start, end, bend, lift=0.0, n_demos=4, n_points=150, seed=0):
    """Noisy demonstrations of a bent line from ``start`` to ``end``."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n_points)
    start, end = np.asarray(start, float), np.asarray(end, float)
    demos = []
    for _ in range(n_demos):
        path = start + np.outer(t, end - start)
        path[:, 1] += bend * np.sin(np.pi * t)
        if dim == 3:
            path[:, 2] += lift * np.sin(np.pi * t)
        path += 0.03 * rng.standard_normal(dim)  # a shifted demonstration
        path += 0.005 * rng.standard_normal(path.shape)
        demos.append(path)
    X = np.tile(t, n_demos)[:, None]
    return X, np.concatenate(demos), np.repeat(np.arange(n_demos), n_points)


def _cloud(shape, scale, centre=0.0, outliers=0.0, n_points=1500):
    """``(cloud, clean cloud)`` of a scaled synthetic shape."""
    cloud, inliers = make_point_cloud(
        shape,
        n_points,
        outlier_fraction=outliers,
        random_state=0,
        return_inlier_mask=True,
    )
    cloud = centre + scale * cloud
    return cloud, cloud[inliers]


def _letter(dim):
    """Demonstrations of a letter G of unit size (3-D: in a tilted plane)."""
    X, y, groups = make_letter_demos("G", n_demos=4, n_points=150, random_state=0)
    y = y / 10.0
    if dim == 3:
        tilt = np.array([[1.0, 0.0], [0.0, np.cos(0.6)], [0.0, np.sin(0.6)]])
        y = y @ tilt.T
    return X, y, groups


def _letter_obstacle(X, y, groups, shape, size):
    """A small cloud on the far part of the letter's local-mode reproduction."""
    t2fmp = Type2FuzzyRegressor(
        8, consequent="local", interval="clip", softening=0.0, random_state=0
    )
    trajectory = t2fmp.fit(X, y, groups=groups).predict(X[groups == 0])
    far = trajectory[np.argmax(np.linalg.norm(trajectory - trajectory[0], axis=1))]
    return _cloud(shape, size, centre=far, n_points=800)


@cache
def scene(name):
    """``(X, y, groups, cloud, clean cloud, origin)`` of a named scene."""
    if name in ("disk", "c", "c noisy"):
        end, shape, scale = (
            ((2, 0.3), "disk", 0.6)
            if name == "disk"
            else (
                (2, 0.1),
                "c",
                0.7,
            )
        )
        X, y, groups = _curve_demos(2, (-2, -0.3), end, 0.2)
        cloud, clean = _cloud(shape, scale, outliers=0.1 if "noisy" in name else 0.0)
        return X, y, groups, cloud, clean, np.array([0.0, 1.6])
    if name in ("sphere", "box", "cup"):
        X, y, groups = _curve_demos(3, (-2, -0.3, 0), (2, 0.3, 0), 0.2, lift=0.1)
        scale = {"sphere": 0.6, "box": 0.5, "cup": 0.6}[name]
        cloud, clean = _cloud(name, scale)
        origin = {"sphere": [0, 1.5, 0.5], "box": [0, 1.5, 1.0], "cup": [0, 0, 2.0]}
        return X, y, groups, cloud, clean, np.array(origin[name], float)
    if name in ("torus", "torus noisy"):
        X, y, groups = _curve_demos(3, (-2, 0.3, 0), (2, 0.5, 0), 0.1)
        cloud, clean = _cloud("torus", 0.7, outliers=0.1 if "noisy" in name else 0.0)
        return X, y, groups, cloud, clean, np.array([0.0, -1.5, 0.8])
    if name in ("letter", "letter 3-D"):
        dim = 3 if "3-D" in name else 2
        X, y, groups = _letter(dim)
        shape = "sphere" if dim == 3 else "disk"
        cloud, clean = _letter_obstacle(X, y, groups, shape, 0.15)
        return X, y, groups, cloud, clean, None
    raise KeyError(name)


@cache
def environment(name):
    return EnvironmentClassifier(20, random_state=0).fit(scene(name)[3])


@cache
def fitted(name, keep_shape=False, **params):
    X, y, groups, _, _, origin = scene(name)
    fmpec = FMPEC(
        Type2FuzzyRegressor(8, random_state=0),
        environment(name),
        origin=origin,
        keep_shape=keep_shape,
        **params,
    )
    with warnings.catch_warnings():
        if "max_iter" in params:  # a single step is not meant to converge
            warnings.simplefilter("ignore", FMPECConvergenceWarning)
        return fmpec.fit(X, y, groups=groups)


def _extent(trajectory):
    return float(np.ptp(trajectory, axis=0).max())


def dense_inputs(X, n=20001):
    """Inputs far denser than the evaluation inputs, over the same range."""
    return np.linspace(X.min(), X.max(), n)[:, None]


# ---------------------------------------------------------------------------
# Collision-free results
# ---------------------------------------------------------------------------

SCENES = [
    ("disk", False),
    ("c", False),
    ("c noisy", False),
    ("sphere", False),
    ("box", False),
    ("cup", False),
    ("torus", False),
    ("torus noisy", False),
    ("letter", False),
    ("letter", True),
    ("letter 3-D", False),
    ("letter 3-D", True),
]


@pytest.mark.parametrize("regulation", ["minimal", "paper"])
@pytest.mark.parametrize(("name", "keep_shape"), SCENES)
def test_result_is_collision_free_by_gamma_and_by_clearance(
    name, keep_shape, regulation
):
    X, y, groups, cloud, clean, _ = scene(name)
    fmpec = fitted(name, keep_shape, regulation=regulation)
    env = fmpec.environment_
    tree = cKDTree(clean)
    # The scene is a real test: the original trajectory collides.
    original = fmpec.original_trajectory_
    assert env.score_samples(original).min() < 1.0
    assert tree.query(original)[0].min() < CONTACT
    assert fmpec.converged_ and fmpec.n_iter_ >= 1
    regulated = fmpec.predict(fmpec.evaluation_inputs_)
    np.testing.assert_array_equal(regulated, fmpec.trajectory_)
    # The regulated rules, a new rule set: the original T2FMP keeps its own.
    assert fmpec.rules_ is fmpec.estimator_.rules_
    assert fmpec.rules_ is not fmpec.original_estimator_.rules_
    np.testing.assert_array_equal(
        fmpec.rules_.predict(fmpec.evaluation_inputs_), regulated
    )
    scores = env.score_samples(regulated)
    np.testing.assert_allclose(scores, fmpec.scores_)
    # min_score_ is a certified lower bound of Γ along the whole path.
    dense = fmpec.predict(dense_inputs(X))
    assert 1.0 <= fmpec.min_score_ <= env.score_samples(dense).min()
    assert fmpec.min_score_ <= scores.min()
    # Clear of the cloud where the classifier covers it; a few points at the tips
    # of the C lie outside its collision area (Γ >= 1 there), and the path may
    # pass closer to those, without touching.
    covered = cKDTree(clean[env.score_samples(clean) < 1.0])
    assert covered.query(dense)[0].min() > CLEARANCE
    assert tree.query(dense)[0].min() > 0.1 * CLEARANCE


@pytest.mark.parametrize("name", ["disk", "sphere", "torus", "letter"])
def test_ends_move_only_through_the_regulated_rules(name):
    fmpec = fitted(name, regulation="paper")
    shift = np.linalg.norm(
        fmpec.trajectory_[[0, -1]] - fmpec.original_trajectory_[[0, -1]], axis=1
    )
    assert shift.max() < 0.08 * _extent(fmpec.original_trajectory_)


def test_free_trajectory_is_left_unchanged():
    X, y, groups, *_ = scene("disk")
    far = EnvironmentClassifier(10, random_state=0).fit(
        make_point_cloud("disk", 500, random_state=0) + [0.0, 5.0]
    )
    fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=0), far).fit(X, y, groups)
    assert fmpec.converged_ and fmpec.n_iter_ == 0 and fmpec.planes_ == []
    assert fmpec.estimator_ is fmpec.original_estimator_
    np.testing.assert_array_equal(fmpec.trajectory_, fmpec.original_trajectory_)


def test_straight_line_towards_the_origin_uses_the_fallback_plane():
    # p_o (the start) lies on the line of the colliding chord: Λ0 is undefined.
    t = np.linspace(0.0, 1.0, 150)
    X = np.tile(t, 3)[:, None]
    y = np.concatenate([np.c_[4 * t - 2, np.full_like(t, e)] for e in (0.0, 0.0, 0.0)])
    env = environment("disk")
    fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=0), env, origin=[-2.0, 0.0])
    fmpec.fit(X, y, groups=np.repeat([0, 1, 2], 150))
    assert fmpec.planes_[0].degenerate
    assert abs(fmpec.planes_[0].normal[0]) < 1e-9  # perpendicular to the chord
    assert fmpec.converged_
    assert cKDTree(scene("disk")[4]).query(fmpec.trajectory_)[0].min() > CLEARANCE


@cache
def wall_scene(shift):
    """``(X, y, groups, wall, environment)``: the bent line across a thin 2-D wall.

    The wall is the segment x = ``shift``, |y| <= 1; its collision area is a slab
    about 0.008 thick, less than the step of 300 evaluation inputs (0.013).
    """
    X, y, groups = _curve_demos(2, (-2, -0.3), (2, 0.3), 0.2)
    wall = make_point_cloud("wall", 1500, random_state=0)[:, :2][:, ::-1]
    wall = wall + [shift, 0.0]
    return X, y, groups, wall, EnvironmentClassifier(20, random_state=0).fit(wall)


def test_single_colliding_point_uses_the_fallback_plane():
    # The line crosses the thin wall at one evaluation point, and nowhere between
    # evaluation points (a == b): β points away from the nearest cluster centre.
    X, y, groups, _, env = wall_scene(0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FMPECConvergenceWarning)
        fmpec = FMPEC(
            Type2FuzzyRegressor(8, random_state=0),
            env,
            origin=[0.0, 1.6],
            evaluation_inputs=300,
            max_iter=1,
        ).fit(X, y, groups=groups)
    plane = fmpec.planes_[0]
    assert np.sum(fmpec.environment_.score_samples(fmpec.original_trajectory_) < 1) == 1
    assert plane.first == plane.last and plane.degenerate
    point = fmpec.original_trajectory_[plane.first]
    centres = fmpec.environment_.cluster_centers_
    nearest = centres[np.argmin(np.linalg.norm(centres - point, axis=1))]
    np.testing.assert_allclose(
        plane.normal, (point - nearest) / np.linalg.norm(point - nearest)
    )


def test_evaluation_inputs_as_a_number_of_points():
    X, y, groups, *_ = scene("sphere")
    fmpec = fitted("sphere", evaluation_inputs=300)
    np.testing.assert_allclose(
        fmpec.evaluation_inputs_[:, 0], np.linspace(X.min(), X.max(), 300)
    )
    assert fmpec.trajectory_.shape == (300, 3) and fmpec.converged_
    assert fmpec.environment_.score_samples(fmpec.trajectory_).min() >= 1.0


def test_evaluation_inputs_default_without_groups_are_the_distinct_inputs():
    X, y, _, _, _, origin = scene("disk")
    fmpec = FMPEC(
        Type2FuzzyRegressor(8, random_state=0), environment("disk"), origin=origin
    ).fit(X, y)
    np.testing.assert_array_equal(fmpec.evaluation_inputs_, X[:150])


@pytest.mark.parametrize("with_groups", [True, False])
def test_shuffled_rows_of_a_solved_scene_give_the_same_result(with_groups):
    X, y, groups, _, _, origin = scene("disk")
    solved = fitted("disk") if with_groups else None
    if solved is None:
        solved = FMPEC(
            Type2FuzzyRegressor(8, random_state=0), environment("disk"), origin=origin
        ).fit(X, y)
    order = np.random.default_rng(0).permutation(X.shape[0])
    shuffled = FMPEC(
        Type2FuzzyRegressor(8, random_state=0), environment("disk"), origin=origin
    ).fit(X[order], y[order], groups=groups[order] if with_groups else None)
    np.testing.assert_array_equal(shuffled.evaluation_inputs_, np.unique(X)[:, None])
    np.testing.assert_array_equal(
        shuffled.evaluation_inputs_, solved.evaluation_inputs_
    )
    assert shuffled.converged_ == solved.converged_
    np.testing.assert_allclose(
        shuffled.trajectory_, solved.trajectory_, atol=1e-9 * np.ptp(y)
    )


# ---------------------------------------------------------------------------
# Step D: a scaled copy of the original
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["letter", "letter 3-D"])
def test_step_d_gives_a_scaled_copy_about_the_start(name):
    X = scene(name)[0]
    fmpec = fitted(name, True)
    anchor = fmpec.original_trajectory_[0]
    np.testing.assert_array_equal(fmpec.anchor_, anchor)
    assert 0.0 < fmpec.scale_ < 1.0
    queries = np.linspace(X.min() - 0.1, X.max() + 0.1, 777)[:, None]
    scaled = fmpec.predict(queries)
    original = fmpec.original_estimator_.predict(queries)
    np.testing.assert_allclose(
        scaled - anchor, fmpec.scale_ * (original - anchor), rtol=0, atol=1e-9
    )


def test_step_d_about_a_given_anchor():
    X, y, groups, _, _, _ = scene("letter")
    fmpec = fitted("letter", True, anchor=(0.2, 0.3))
    np.testing.assert_allclose(
        fmpec.trajectory_ - [0.2, 0.3],
        fmpec.scale_ * (fmpec.original_trajectory_ - [0.2, 0.3]),
        rtol=0,
        atol=1e-9,
    )


def test_scaled_model_is_the_model_of_the_scaled_data():
    # Re-identifying the scaled model on scaled demonstrations gives the scaled
    # re-identification: the clusters moved consistently with the outputs.
    X, y, groups = _letter(2)
    t2fmp = Type2FuzzyRegressor(6, consequent="local", random_state=0)
    t2fmp.fit(X, y, groups=groups)
    anchor, scale = np.array([0.3, -0.2]), 0.6
    scaled = _scaled_regressor(t2fmp, scale, anchor)
    refitted = refit_consequents(scaled, X, scale * (y - anchor) + anchor)
    expected = scale * (refit_consequents(t2fmp, X, y).predict(X) - anchor) + anchor
    np.testing.assert_allclose(refitted.predict(X), expected, rtol=0, atol=1e-8)
    for before, after in zip(t2fmp.models_, scaled.models_, strict=True):
        q = np.linspace(0, 2, 50)[:, None]
        np.testing.assert_allclose(
            type2_weights(before, q)[0], type2_weights(after, q)[0], atol=1e-12
        )


# ---------------------------------------------------------------------------
# The planes and the constraints (Eqs. (30)-(37))
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["disk", "sphere", "cup", "torus"])
def test_first_plane_geometry(name):
    fmpec = fitted(name, max_iter=1)
    plane = fmpec.planes_[0]
    trajectory = fmpec.original_trajectory_
    first, last, origin = trajectory[plane.first], trajectory[plane.last], fmpec.origin_
    scores = fmpec.environment_.score_samples(trajectory)
    assert plane.first == np.flatnonzero(scores < 1)[0]
    assert plane.last == np.flatnonzero(scores < 1)[-1]
    beta = plane.normal
    assert not plane.degenerate
    assert np.linalg.norm(beta) == pytest.approx(1.0)
    # Λ1 contains ξ(a) and ξ(b) ...
    assert beta @ first + plane.support_offset == pytest.approx(0.0, abs=1e-12)
    assert beta @ last + plane.support_offset == pytest.approx(0.0, abs=1e-12)
    # ... and is perpendicular to Λ0 (through p_o, ξ(a), ξ(b)).
    if beta.size == 3:
        alpha = np.cross(first - origin, last - origin)
        assert beta @ alpha == pytest.approx(0.0, abs=1e-12 * np.linalg.norm(alpha))
    # Λc: parallel, ψ closer to p_o, which lies on the positive side of both.
    psi = plane.plane_offset
    assert psi == pytest.approx(fmpec.plane_offset_) and psi > 0
    assert plane.offset == pytest.approx(plane.support_offset - psi)
    to_line = beta @ origin + plane.support_offset
    assert to_line > 0
    assert beta @ origin + plane.offset == pytest.approx(to_line - psi)
    on_plane = first + psi * beta  # ξ(a) moved by ψ towards p_o lies on Λc
    assert beta @ on_plane + plane.offset == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", ["disk", "c", "sphere", "torus"])
def test_regulated_local_outputs_lie_on_the_origin_side_of_the_projection(name):
    # The paper's Step C: bounds on the local models (Eqs. (33)-(37)).
    X, y, groups, *_ = scene(name)
    fmpec = fitted(name, max_iter=1, regulation="paper")
    plane = fmpec.planes_[0]
    beta, gamma = plane.normal, plane.offset
    bounded = np.abs(beta) >= 0.1 * np.abs(beta).max()
    assert bounded.sum() >= 1
    direction = np.where(bounded, beta, 0.0)
    n_checked = 0
    for r in np.flatnonzero(bounded):
        sign = np.sign(beta[r])
        before = fmpec.original_estimator_.models_[r]
        after = fmpec.estimator_.models_[r]
        dominant = np.argmax(type2_weights(before, X)[0], axis=0)
        for k in range(X.shape[0]):  # naive reference loop over the data
            if dominant[k] not in plane.dominant_rules[r]:
                continue
            datum = y[k]
            projected = datum - direction * (beta @ datum + gamma) / (beta @ direction)
            assert beta @ projected + gamma == pytest.approx(0.0, abs=1e-9)
            regressor = np.r_[1.0, X[k]]
            for rule in plane.rules[r]:
                for coef in (after.lower_coef[rule], after.upper_coef[rule]):
                    assert sign * (coef @ regressor) >= sign * projected[r] - 1e-6
                    n_checked += 1
        # The rules that are not regulated keep their local models exactly.
        free = np.setdiff1d(np.arange(before.n_rules), plane.rules[r])
        np.testing.assert_allclose(after.lower_coef[free], before.lower_coef[free])
        np.testing.assert_allclose(after.upper_coef[free], before.upper_coef[free])
    assert n_checked > 0


def test_regulated_rules_include_the_dominant_rules_of_the_segment():
    X = scene("sphere")[0]
    fmpec = fitted("sphere", max_iter=1)
    plane = fmpec.planes_[0]
    inputs = fmpec.evaluation_inputs_[plane.first : plane.last + 1]
    for r, model in enumerate(fmpec.original_estimator_.models_):
        memberships = type2_weights(model, inputs)[0]
        np.testing.assert_array_equal(
            plane.dominant_rules[r], np.unique(np.argmax(memberships, axis=0))
        )
        significant = np.flatnonzero(memberships.max(axis=1) >= 0.1)
        ends = type2_weights(model, fmpec.evaluation_inputs_[[0, -1]])[0]
        significant = np.setdiff1d(significant, np.argmax(ends, axis=0))
        np.testing.assert_array_equal(
            plane.rules[r], np.union1d(plane.dominant_rules[r], significant)
        )
    # The threshold adds rules to the dominant ones (here at least).
    assert any(
        rules.size > dominant.size
        for rules, dominant in zip(plane.rules, plane.dominant_rules, strict=True)
    )
    paper = fitted("sphere", max_iter=1, membership_threshold=1.0).planes_[0]
    for dominant, rules in zip(paper.dominant_rules, paper.rules, strict=True):
        np.testing.assert_array_equal(dominant, rules)
    assert X.shape[1] == 1


def test_plane_normal_generic_and_degenerate_cases():
    rng = np.random.default_rng(0)
    first, last, origin, obstacle = rng.standard_normal((4, 3))
    beta, degenerate = _plane_normal(first, last, origin, obstacle)
    chord = last - first
    assert not degenerate and np.linalg.norm(beta) == pytest.approx(1.0)
    assert beta @ chord == pytest.approx(0.0, abs=1e-12)
    assert beta @ np.cross(chord, origin - first) == pytest.approx(0.0, abs=1e-12)
    assert beta @ (origin - first) > 0
    # 2-D: the normal of the line through ξ(a), ξ(b), on the origin's side.
    beta, degenerate = _plane_normal(first[:2], last[:2], origin[:2], obstacle[:2])
    assert not degenerate and beta @ (last[:2] - first[:2]) == pytest.approx(0.0)
    assert beta @ (origin[:2] - first[:2]) > 0
    # p_o on the chord's line: away from the obstacle, perpendicular to the chord.
    collinear = first + 3.0 * chord
    beta, degenerate = _plane_normal(first, last, collinear, obstacle)
    middle = 0.5 * (first + last)
    assert degenerate and beta @ chord == pytest.approx(0.0, abs=1e-12)
    assert beta @ (middle - obstacle) > 0
    # a == b: straight away from the obstacle's nearest centre.
    beta, degenerate = _plane_normal(first, first, origin, obstacle)
    assert degenerate
    np.testing.assert_allclose(
        beta, (first - obstacle) / np.linalg.norm(first - obstacle)
    )
    # Everything coincident but the origin: towards the origin.
    beta, _ = _plane_normal(first, first, origin, first)
    np.testing.assert_allclose(beta, (origin - first) / np.linalg.norm(origin - first))


@pytest.mark.parametrize("n_inputs", [1, 2])
def test_supporting_rows_imply_every_row(n_inputs):
    rng = np.random.default_rng(n_inputs)
    inputs = rng.uniform(-1, 1, (200, n_inputs))
    bounds = np.sin(3 * inputs).sum(axis=1) + 0.1 * rng.standard_normal(200)
    kept_inputs, kept_bounds = _supporting_rows(inputs, bounds)
    assert 2 <= kept_bounds.size < 60
    # Affine functions above the kept rows are above all rows, and conversely.
    for _ in range(300):
        slope = rng.normal(0, 3, n_inputs)
        intercept = np.max(kept_bounds - kept_inputs @ slope)  # tight on the kept
        values = intercept + inputs @ slope
        assert np.all(values >= bounds - 1e-9)
        assert np.all(intercept + 0.01 + kept_inputs @ slope >= kept_bounds)
    # Collinear inputs (a degenerate hull) keep every row.
    flat = np.c_[np.linspace(0, 1, 10), np.linspace(0, 1, 10)]
    assert _supporting_rows(flat, np.zeros(10))[1].size == 10


# ---------------------------------------------------------------------------
# Convergence failure and bad input
# ---------------------------------------------------------------------------


def test_non_convergence_warns_and_flags():
    X, y, groups, _, _, origin = scene("disk")
    big = EnvironmentClassifier(20, random_state=0).fit(
        1.2 * make_point_cloud("disk", 1500, random_state=0)
    )
    fmpec = FMPEC(
        Type2FuzzyRegressor(8, random_state=0), big, origin=origin, max_iter=1
    )
    with pytest.warns(FMPECConvergenceWarning, match="NOT collision-free"):
        fmpec.fit(X, y, groups=groups)
    assert not fmpec.converged_ and fmpec.n_iter_ == 1
    assert fmpec.min_score_ < 1.0
    np.testing.assert_allclose(
        big.score_samples(fmpec.predict(fmpec.evaluation_inputs_)), fmpec.scores_
    )


def test_conflicting_estimator_constraints_stop_with_the_warning():
    from t2fmp_sklearn.fuzzy import OutputBounds

    X, y, groups, _, _, origin = scene("disk")
    # The estimator forbids y > 0.5, the obstacle is passed above: impossible.
    boxed = Type2FuzzyRegressor(
        8, random_state=0, constraints=[OutputBounds(upper=0.5, output=1)]
    )
    fmpec = FMPEC(boxed, environment("disk"), origin=origin)
    with pytest.warns(FMPECConvergenceWarning, match="failed constrained fit"):
        fmpec.fit(X, y, groups=groups)
    assert not fmpec.converged_


def test_parameters_are_not_modified():
    X, y, groups, cloud, _, origin = scene("disk")
    t2fmp = Type2FuzzyRegressor(8, random_state=0)
    env = environment("disk")
    centres = env.cluster_centers_.copy()
    fmpec = FMPEC(t2fmp, env, origin=origin).fit(X, y, groups=groups)
    assert not hasattr(t2fmp, "models_") and t2fmp.consequent == "global"
    assert fmpec.environment_ is env
    np.testing.assert_array_equal(env.cluster_centers_, centres)
    # The minimal regulation keeps the estimator as the user set it ...
    assert fmpec.original_estimator_.get_params() == t2fmp.get_params()
    # ... the paper's Step C identifies it as printed, with local consequents.
    paper = FMPEC(t2fmp, env, origin=origin, regulation="paper", max_iter=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FMPECConvergenceWarning)
        paper.fit(X, y, groups=groups)
    params = paper.original_estimator_.get_params()
    assert (params["consequent"], params["interval"], params["softening"]) == (
        "local",
        "clip",
        0.0,
    )
    chosen = FMPEC(t2fmp, env, origin=origin, consequent="local", max_iter=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FMPECConvergenceWarning)
        chosen.fit(X, y, groups=groups)
    assert chosen.original_estimator_.consequent == "local"
    assert chosen.original_estimator_.interval == t2fmp.interval


def test_environment_from_a_cloud_and_through_clone():
    X, y, groups, cloud, _, origin = scene("disk")
    from_cloud = FMPEC(
        Type2FuzzyRegressor(8, random_state=0),
        EnvironmentClassifier(20, random_state=0),
        cloud=cloud,
        origin=origin,
    ).fit(X, y, groups=groups)
    np.testing.assert_allclose(
        from_cloud.environment_.cluster_centers_, environment("disk").cluster_centers_
    )
    np.testing.assert_allclose(from_cloud.trajectory_, fitted("disk").trajectory_)
    frozen = FMPEC(
        Type2FuzzyRegressor(8, random_state=0),
        FrozenEstimator(environment("disk")),
        origin=origin,
    )
    clone(frozen).fit(X, y, groups=groups)
    unfitted = clone(FMPEC(environment=environment("disk"), origin=origin))
    with pytest.raises(NotFittedError, match="FrozenEstimator"):
        unfitted.fit(X, y, groups=groups)


@pytest.mark.parametrize(
    ("cloud", "match"),
    [
        (np.empty((0, 2)), "0 sample"),
        (np.array([[0.0, 0.0], [np.nan, 1.0]] * 20), "NaN"),
        (np.zeros((5, 2)), "n_clusters=20"),
    ],
    ids=["empty", "nan", "too few points"],
)
def test_bad_clouds(cloud, match):
    X, y, groups, *_ = scene("disk")
    with pytest.raises(ValueError, match=match):
        FMPEC(cloud=cloud).fit(X, y, groups=groups)


def test_bad_inputs_and_outputs():
    X, y, groups, _, _, origin = scene("disk")
    env = environment("disk")
    fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=0), env, origin=origin)
    with pytest.raises(ValueError, match="2 or 3 columns"):
        fmpec.fit(X, y[:, 0], groups=groups)
    with pytest.raises(ValueError, match="2 or 3 columns"):
        fmpec.fit(X, y[:, :1], groups=groups)
    with pytest.raises(ValueError, match="2 or 3 columns"):
        fmpec.fit(X, np.c_[y, y], groups=groups)
    with pytest.raises(ValueError, match="NaN"):
        fmpec.fit(np.where(X > 0.5, np.nan, X), y, groups=groups)
    with pytest.raises(ValueError, match="3 dimensions"):
        FMPEC(environment=environment("sphere")).fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="needs an environment"):
        FMPEC().fit(X, y, groups=groups)
    with pytest.raises(TypeError, match="Type2FuzzyRegressor"):
        FMPEC(EnvironmentClassifier(), env).fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="origin must be"):
        FMPEC(environment=env, origin=[0.0, 1.0, 2.0]).fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="groups must have shape"):
        fmpec.fit(X, y, groups=groups[:-1])
    with pytest.raises(ValueError, match="single input"):
        FMPEC(environment=env, evaluation_inputs=10).fit(np.c_[X, X], y, groups=groups)


def test_origin_inside_the_obstacle_is_rejected():
    X, y, groups, *_ = scene("disk")
    fmpec = FMPEC(environment=environment("disk"), origin=[0.0, 0.0])
    with pytest.raises(ValueError, match="origin .* collision area"):
        fmpec.fit(X, y, groups=groups)


def test_trajectory_starting_in_collision_is_rejected():
    X, y, groups, *_ = scene("disk")
    env = EnvironmentClassifier(10, random_state=0).fit(
        0.3 * make_point_cloud("disk", 500, random_state=0) + [-2.0, -0.3]
    )
    with pytest.raises(ValueError, match="start of the reproduced trajectory"):
        FMPEC(environment=env, origin=[0.0, 1.6]).fit(X, y, groups=groups)


def test_example_prints_free_regulated_trajectories(monkeypatch, capsys):
    import runpy
    from pathlib import Path

    example = Path(__file__).parents[2] / "docs/examples/fmpec_collision_avoidance.py"
    monkeypatch.delenv("T2FMP_EXAMPLES_PLOT", raising=False)
    runpy.run_path(str(example), run_name="__main__")
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[1:]]
    modes = [(row[0], row[1]) for row in rows]
    assert modes == [
        ("letter", "original"),
        ("letter", "FMPEC"),
        ("letter", "FMPEC+D"),
        ("letter", "paper"),
        ("torus", "original"),
        ("torus", "FMPEC"),
    ]
    for row in rows:
        if row[1] == "original":
            assert float(row[2]) < 1.0  # min Γ: the original collides
            assert float(row[3]) < 0.0  # its clearance: minus a penetration depth
            continue
        free, min_gamma, clearance, moved = row[3], *map(float, row[4:7])
        assert free == "True" and min_gamma >= 1.0 and clearance > CLEARANCE
        if row[1] == "FMPEC":  # the default keeps the clearly free part
            assert moved <= 2.0


def test_demo_sections_regulate_the_letter(tmp_path):
    from t2fmp_sklearn.demo import DemoContext, fmpec_2d_section, fmpec_3d_section

    fmpec_sections = [fmpec_2d_section, fmpec_3d_section]

    plots = tmp_path / "figures"
    context = DemoContext(letter="G", seed=0, output_dir=plots)
    rows = ["FMPEC", "FMPEC + Step D", "FMPEC, paper's Step C"]
    for section, figure in zip(fmpec_sections, ("fmpec_2d", "fmpec_3d"), strict=True):
        title, table, notes = section(context)
        assert "FMPEC" in title and "Letter G" in notes
        assert list(table.index) == ["original T2FMP", *rows]
        assert table.loc["original T2FMP", "certified min Γ"] < 1.0
        assert table.loc["original T2FMP", "clearance"] < 0.0  # it collides
        for row in rows:
            assert table.loc[row, "converged"]
            assert table.loc[row, "certified min Γ"] >= 1.0
            assert table.loc[row, "clearance"] > CLEARANCE
        # The minimal regulation: C² (with Step D too), the free part kept.
        for row in rows[:2]:
            assert table.loc[row, "velocity ratio"] > 3.5
            assert table.loc[row, "acceleration ratio"] > 3.5
        assert table.loc["FMPEC", "free part moved / W"] <= 0.02
        assert table.loc["FMPEC + Step D", "scale ω"] < 1.0
        # The paper's Step C, on the printed clipped memberships: velocity jumps.
        assert table.loc["FMPEC, paper's Step C", "velocity ratio"] < 2.0
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            continue
        assert (plots / f"{figure}.png").stat().st_size > 0
