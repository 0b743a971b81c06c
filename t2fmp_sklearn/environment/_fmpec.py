"""FMPEC: collision avoidance of a T2FMP trajectory, Algorithm 3 of [1].

Notation (Section III-C of [1]; ``docs/user_guide/fmpec.md``): a T2FMP reproduces
positions ``ξ(k) ∈ R^O`` (``O`` = 2 or 3) at the evaluation inputs ``s(k)``; an
environment classifier gives ``Γ`` (Eq. (29), ``< 1`` in the collision area);
``p_o`` is a known free point (the origin), ``p_s`` the anchor of the shape-keeping
scale (both the start of the trajectory by default); ``ψ`` the plane offset.
One iteration:

- Step A: ``a``, ``b``, the first and last evaluation points with ``Γ < 1``; for
  every output model ``r`` the set ``L_r,ab`` of the rules of greatest membership
  (Eq. (15)) at some input of ``[a, b]``, and the regulated rules: ``L_r,ab`` and
  the rules whose membership reaches a threshold on ``[a, b]``.
- Step B (Eqs. (30)-(32)): the plane ``Λ1`` (``βᵀx + ε = 0``) through ``ξ(a)`` and
  ``ξ(b)``, perpendicular to the plane ``Λ0`` through ``p_o``, ``ξ(a)``, ``ξ(b)``,
  and ``Λc`` (``βᵀx + γ = 0``): ``Λ1`` moved by ``ψ`` towards ``p_o``. ``β`` is a
  unit vector pointing to ``p_o``'s side, so ``γ = ε - ψ`` and ``βᵀx + γ > 0`` on
  that side: the intent of Eqs. (31)-(32), whose printed signs did not survive.
- Step C (Eqs. (33)-(37)): the consequents are identified again on the same
  antecedents, every local model of a regulated rule bounded along each coordinate
  ``r`` by the projection ``ξ̀(k)`` of the demonstrations on ``Λc`` (Eq. (36)):
  ``g_r ξ_l,r(s(k)) >= g_r ξ̀_r(k)`` with ``g_r = sign(β_r)`` (Eq. (35): the local
  output on ``p_o``'s side of the projection), at the data whose dominant rule is
  in ``L_r,ab``; the rows of the other data are left out (what the large ``ϖ`` of
  Eq. (37) does).
- Step D (optional, Eqs. (38)-(39)): the trajectory is scaled about ``p_s`` by the
  ``ω`` that takes its point nearest the middle of the colliding segment to where
  Step C moved it.
- Step E: stop when every ``Γ >= 1``; otherwise repeat from Step A.

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
"""

import copy
import warnings
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from sklearn.base import (
    BaseEstimator,
    MetaEstimatorMixin,
    RegressorMixin,
    _fit_context,
    clone,
)
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from ..fuzzy import LinearConstraint, Type2FuzzyRegressor, refit_consequents
from ..fuzzy._model import type2_weights
from ._classifier import EnvironmentClassifier

#: Default ``ψ`` as a fraction of the largest width of the original trajectory.
_DEFAULT_OFFSET_FRACTION = 0.05

#: Smallest scale ``ω`` of Eq. (38) (its constraint ``ω > 0``).
_MIN_SCALE = 1e-3

#: Relative size below which a vector of the plane construction counts as zero.
_DEGENERATE = 1e-9

#: Coordinates with ``|β_r|`` below this fraction of the largest are not bounded.
_MIN_COMPONENT = 0.1


class FMPECConvergenceWarning(ConvergenceWarning):
    """FMPEC stopped with points of the trajectory still in the collision area."""


class CollisionPlane(NamedTuple):
    """The plane ``Λc`` of one FMPEC iteration (Step B) and the rules it regulates.

    Attributes
    ----------
    normal : ndarray of shape (n_outputs,)
        ``β``, a unit vector pointing to the origin's side.
    offset : float
        ``γ`` of ``Λc``: ``βᵀx + γ = 0``; ``βᵀx + γ > 0`` on the origin's side.
    support_offset : float
        ``ε`` of ``Λ1`` (``βᵀx + ε = 0``, through ``ξ(a)`` and ``ξ(b)``), so that
        ``γ = ε - ψ``.
    plane_offset : float
        ``ψ``, the distance from ``Λ1`` to ``Λc``.
    first, last : int
        ``a`` and ``b``: the first and last evaluation points in collision.
    dominant_rules : tuple of ndarray of int
        ``L_r,ab`` for every output ``r``: the rules of greatest membership at some
        evaluation input of ``[a, b]``. The bounded data are those whose dominant
        rule is in this set (Eq. (37)).
    rules : tuple of ndarray of int
        The regulated rules of every output: ``L_r,ab`` and the rules whose
        membership reaches ``membership_threshold`` somewhere on ``[a, b]``, but
        for those that dominate at the start or the end of the trajectory.
    degenerate : bool
        Whether ``Λ0`` was undefined (``a == b``, or ``p_o``, ``ξ(a)``, ``ξ(b)``
        collinear) and ``β`` came from the fallback (see :class:`FMPEC`).
    """

    normal: np.ndarray
    offset: float
    support_offset: float
    plane_offset: float
    first: int
    last: int
    dominant_rules: tuple
    rules: tuple
    degenerate: bool


# ---------------------------------------------------------------------------
# Steps A and B: the colliding segment, its rules and the planes
# ---------------------------------------------------------------------------


def _memberships(regressor, X):
    """Type-1 memberships (Eq. (15)) of every output model, rule-major."""
    return [type2_weights(model, X)[0] for model in regressor.models_]


def _segment_rules(memberships, first, last, threshold):
    """``L_r,ab`` (Step A) and the regulated rules of one output model.

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_points)
        Memberships at the evaluation inputs.
    first, last : int
        ``a`` and ``b``.
    threshold : float
        Membership on ``[a, b]`` from which a rule is regulated.

    Returns
    -------
    dominant : ndarray of int
        The rules of greatest membership somewhere on ``[a, b]``.
    regulated : ndarray of int
        ``dominant`` and the rules whose membership reaches ``threshold`` there,
        but for the rules of greatest membership at the first or last point.
    """
    segment = memberships[:, first : last + 1]
    dominant = np.unique(np.argmax(segment, axis=0))
    significant = np.flatnonzero(segment.max(axis=1) >= threshold)
    # The rules that hold the ends are left to the demonstrations (unless dominant
    # on the segment): regulating them would move the start or the end.
    ends = np.argmax(memberships[:, [0, -1]], axis=0)
    return dominant, np.union1d(dominant, np.setdiff1d(significant, ends))


def _unit(vector):
    """``vector / ‖vector‖`` and the norm."""
    norm = float(np.linalg.norm(vector))
    return (vector / norm if norm > 0.0 else vector), norm


def _orthogonal_to(direction):
    """A unit vector perpendicular to a unit ``direction`` (any dimension)."""
    axis = np.zeros_like(direction)
    axis[np.argmin(np.abs(direction))] = 1.0
    return _unit(axis - (axis @ direction) * direction)[0]


def _plane_normal(first, last, origin, obstacle):
    """Normal ``β`` of ``Λ1`` (Eq. (30)), pointing to the origin's side.

    ``Λ1`` contains ``ξ(a)`` and ``ξ(b)`` and is perpendicular to ``Λ0`` (through
    ``p_o``, ``ξ(a)``, ``ξ(b)``, normal ``α``): ``β ⊥ α`` and ``β ⊥ ξ(b) - ξ(a)``,
    so ``β = α × (ξ(b) - ξ(a))`` is the direction in ``Λ0`` from the chord
    ``ξ(a) ξ(b)`` towards ``p_o``. In 2-D, ``Λ0`` is the plane of the positions and
    ``Λ1`` the line through ``ξ(a)`` and ``ξ(b)``.

    Fallback where ``Λ0`` is undefined (``a == b``, or ``p_o`` on the chord's
    line): the direction from the nearest cluster centre of the environment to the
    chord's midpoint, perpendicular to the chord (away from the obstacle); if that
    vanishes too, the direction to ``p_o`` perpendicular to the chord, then any
    perpendicular.

    Parameters
    ----------
    first, last, origin : ndarray of shape (n_outputs,)
        ``ξ(a)``, ``ξ(b)``, ``p_o``.
    obstacle : ndarray of shape (n_outputs,)
        The environment's cluster centre nearest to the chord's midpoint.

    Returns
    -------
    normal : ndarray of shape (n_outputs,)
        Unit ``β``.
    degenerate : bool
        Whether the fallback was used.
    """
    chord, length = _unit(last - first)
    to_origin = origin - first
    scale = max(length, float(np.linalg.norm(to_origin)))
    has_chord = length > _DEGENERATE * scale
    if has_chord:
        if chord.size == 3:
            normal = np.cross(np.cross(chord, to_origin), chord)
        else:
            normal = np.array([-chord[1], chord[0]])
            normal = normal * np.sign(normal @ to_origin)
        normal, norm = _unit(normal)
        if norm > _DEGENERATE * scale:
            return normal, False
    middle = 0.5 * (first + last)
    for candidate in (middle - obstacle, origin - middle):
        if has_chord:
            candidate = candidate - (candidate @ chord) * chord
        normal, norm = _unit(candidate)
        if norm > _DEGENERATE * scale:
            return normal, True
    if has_chord:
        return _orthogonal_to(chord), True
    return _orthogonal_to(_unit(np.ones_like(first))[0]), True


# ---------------------------------------------------------------------------
# Step C: the bounds of Eqs. (33)-(37) as linear constraints
# ---------------------------------------------------------------------------


def _bounded_coordinates(normal):
    """Coordinates bounded for a plane: ``|β_r| >= 0.1 max_j |β_j|``."""
    magnitude = np.abs(normal)
    return magnitude >= _MIN_COMPONENT * magnitude.max()


def _projected_bounds(Y, normal, offset, coordinates):
    """Projection ``ξ̀(k)`` of the demonstrations on ``Λc``, Eq. (36).

    The demonstrations move along ``β`` restricted to the bounded coordinates, so
    that the other coordinates keep their values: with every coordinate bounded this
    is the orthogonal projection of Eq. (36). A coordinate along which ``Λc`` is
    nearly parallel (``|β_r|`` small) is neither moved nor bounded: its sign
    ``g_r`` would be arbitrary and its share of the distance to ``Λc`` negligible.

    Parameters
    ----------
    Y : ndarray of shape (n_samples, n_outputs)
    normal : ndarray of shape (n_outputs,)
        Unit ``β``.
    offset : float
        ``γ``.
    coordinates : ndarray of shape (n_outputs,) of bool
        The bounded coordinates (at least one).

    Returns
    -------
    projection : ndarray of shape (n_samples, n_outputs)
        On ``Λc``: ``β · ξ̀(k) + γ = 0``.
    """
    direction = np.where(coordinates, normal, 0.0)
    return Y - np.outer((Y @ normal + offset) / (normal @ direction), direction)


class _Demonstrations(NamedTuple):
    """The training data as Step C needs them, computed once per fit."""

    X: np.ndarray  # (n_samples, n_inputs)
    Y: np.ndarray  # (n_samples, n_outputs)
    inputs: np.ndarray  # distinct rows of X, (n_distinct, n_inputs)
    inverse: np.ndarray  # row of `inputs` of every sample, (n_samples,)
    dominant: list  # dominant rule of every sample, per output
    n_rules: list  # number of rules of every output model
    constraints: list  # the estimator's own constraints


def _demonstrations(regressor, X, Y):
    """:class:`_Demonstrations` of a fitted T2FMP and its training data."""
    inputs, inverse = np.unique(X, axis=0, return_inverse=True)
    return _Demonstrations(
        X=X,
        Y=Y,
        inputs=inputs,
        inverse=inverse.ravel(),
        dominant=[np.argmax(m, axis=0) for m in _memberships(regressor, X)],
        n_rules=[model.n_rules for model in regressor.models_],
        constraints=list(regressor.constraints or []),
    )


def _accumulate_bounds(bounds, plane, Y, demos):
    """Add the bounds of one plane (Eqs. (33)-(37)) to the per-rule bound tables.

    For output ``r`` and sign ``g_r = sign(β_r)`` (Eq. (35)), a table holds for
    every rule and distinct training input the largest bound on ``g_r ξ_l,r(s)``
    so far (``-inf``: unconstrained): the regulated rules get ``g_r ξ̀_r(k)`` at
    the data whose dominant rule is in ``L_r,ab`` (Eq. (37)), the largest over the
    data sharing an input. A rule bounded the other way along ``r`` by an earlier
    plane is released from that bound (the latest plane wins), so that the bounds
    of one local model never contradict.

    Parameters
    ----------
    bounds : dict
        ``(r, sign) -> ndarray of shape (n_rules_r, n_distinct)``, updated in place.
    plane : CollisionPlane
    Y : ndarray of shape (n_samples, n_outputs)
        The demonstrations ``ξ^tr``.
    demos : _Demonstrations
    """
    coordinates = _bounded_coordinates(plane.normal)
    projection = _projected_bounds(Y, plane.normal, plane.offset, coordinates)
    n_distinct = demos.inputs.shape[0]
    for r in np.flatnonzero(coordinates):
        rules = plane.rules[r]
        sign = 1.0 if plane.normal[r] > 0.0 else -1.0  # g_r of Eq. (35)
        selected = np.flatnonzero(np.isin(demos.dominant[r], plane.dominant_rules[r]))
        best = np.full(n_distinct, -np.inf)
        np.maximum.at(best, demos.inverse[selected], sign * projection[selected, r])
        if (r, -sign) in bounds:
            bounds[(r, -sign)][rules] = -np.inf
        table = bounds.setdefault(
            (r, sign), np.full((demos.n_rules[r], n_distinct), -np.inf)
        )
        table[rules] = np.maximum(table[rules], best)


def _supporting_rows(inputs, bounds):
    """The rows of ``f(s) >= c_k`` that imply all the others, ``f`` affine.

    An affine function lies above the points ``(s_k, c_k)`` iff it lies above the
    vertices of their upper convex hull, so only those rows are kept. This is exact
    and keeps the quadratic programs of Step C small (a handful of rows per rule
    instead of one per datum).

    Parameters
    ----------
    inputs : ndarray of shape (n_rows, n_inputs)
        Distinct inputs ``s_k``.
    bounds : ndarray of shape (n_rows,)
        Their bounds ``c_k``.

    Returns
    -------
    inputs : ndarray of shape (n_kept, n_inputs)
    bounds : ndarray of shape (n_kept,)
    """
    n_inputs = inputs.shape[1]
    if inputs.shape[0] <= n_inputs + 1:
        return inputs, bounds
    points = np.c_[inputs, bounds]
    # Qhull on standardised points: the vertex set is invariant to it.
    points = (points - points.mean(axis=0)) / np.maximum(points.std(axis=0), 1e-300)
    try:
        hull = ConvexHull(points)
    except QhullError:  # flat point set (collinear inputs): keep every row
        return inputs, bounds
    upper = hull.equations[:, n_inputs] > _DEGENERATE
    keep = np.unique(hull.simplices[upper])
    return inputs[keep], bounds[keep]


def _bound_constraints(bounds, inputs):
    """``LinearConstraint`` objects of the bound tables (exact row reduction).

    Parameters
    ----------
    bounds : dict
        The tables of :func:`_accumulate_bounds`.
    inputs : ndarray of shape (n_distinct, n_inputs)
        The distinct training inputs (the columns of the tables).

    Returns
    -------
    constraints : list of LinearConstraint
        ``sign * [1, s] a >= c`` on each bounded rule, for its lower and upper
        coefficients (Eqs. (33) and (34)).
    """
    constraints = []
    for (r, sign), table in bounds.items():
        for rule in np.flatnonzero(np.isfinite(table).any(axis=1)):
            finite = np.isfinite(table[rule])
            kept, values = _supporting_rows(inputs[finite], table[rule, finite])
            rows = sign * np.c_[np.ones(kept.shape[0]), kept]
            constraints.append(
                LinearConstraint(rows, values, output=r, rules=[int(rule)])
            )
    return constraints


# ---------------------------------------------------------------------------
# Step D: the shape-keeping scale
# ---------------------------------------------------------------------------


def _shape_scale(trajectory, regulated, anchor, first, last):
    """``ω`` of Eq. (38) in closed form.

    ``ω = argmin_{ω>0} ‖ω u - v‖ = max(ω_min, uᵀv / uᵀu)`` with ``u = ξ(c) - p_s``,
    ``v = ξ_new(d) - p_s``, where ``ξ(c)`` and ``ξ_new(d)`` are the points of the two
    trajectories nearest to ``p_m = (ξ(a) + ξ(b)) / 2``. When ``ξ(c)`` is ``p_s``
    itself (a closed trajectory whose colliding segment straddles its start), the
    same least squares over the whole segment ``[a, b]`` is used instead.

    Parameters
    ----------
    trajectory, regulated : ndarray of shape (n_points, n_outputs)
        ``ξ`` (before Step C) and ``ξ_new`` (after it).
    anchor : ndarray of shape (n_outputs,)
        ``p_s``.
    first, last : int
        ``a`` and ``b``.

    Returns
    -------
    scale : float
    """
    middle = 0.5 * (trajectory[first] + trajectory[last])
    c = np.argmin(np.sum((trajectory - middle) ** 2, axis=1))
    d = np.argmin(np.sum((regulated - middle) ** 2, axis=1))
    u = trajectory[c] - anchor
    v = regulated[d] - anchor
    extent = np.ptp(trajectory, axis=0).max()
    if u @ u <= (_DEGENERATE * extent) ** 2:
        u = trajectory[first : last + 1] - anchor
        v = regulated[first : last + 1] - anchor
    denominator = float(np.sum(u * u))
    if denominator <= 0.0:
        return 1.0
    return max(_MIN_SCALE, float(np.sum(u * v)) / denominator)


def _scaled_model(model, scale, anchor):
    """The fuzzy model of ``scale (ξ - anchor) + anchor``: Eq. (39) as a model.

    The output of Eq. (18) is a convex combination of the local outputs, so scaling
    every local model (``a' = ω a``, the intercept shifted by ``(1 - ω) p_s``)
    scales the output at every input. The clusters move with the output (centre,
    covariance, norm matrix), so that the memberships of scaled data are those of
    the original data; the input memberships (Eq. (15)) do not change.

    Parameters
    ----------
    model : Type2FuzzyModel
    scale : float
        ``ω > 0``.
    anchor : float
        The coordinate of ``p_s`` along this output.

    Returns
    -------
    scaled : Type2FuzzyModel
    """
    n_dims = model.centers.shape[1]
    stretch = np.ones(n_dims)
    stretch[-1] = scale
    centers = model.centers.copy()
    centers[:, -1] = scale * centers[:, -1] + (1.0 - scale) * anchor
    shift = np.zeros(model.lower_coef.shape[1])
    shift[0] = (1.0 - scale) * anchor
    return model._replace(
        centers=centers,
        covariances=model.covariances * np.outer(stretch, stretch),
        # det(F')^(1/d) F'^-1 with F' = D F D, D = diag(1, ..., 1, ω).
        norm_matrices=model.norm_matrices
        * (scale ** (2.0 / n_dims) / np.outer(stretch, stretch)),
        lower_coef=scale * model.lower_coef + shift,
        upper_coef=scale * model.upper_coef + shift,
    )


def _scaled_regressor(regressor, scale, anchor):
    """A copy of a fitted T2FMP whose trajectory is scaled about ``anchor``."""
    scaled = copy.copy(regressor)
    scaled.models_ = [
        _scaled_model(model, scale, anchor[r])
        for r, model in enumerate(regressor.models_)
    ]
    return scaled


# ---------------------------------------------------------------------------
# The estimator
# ---------------------------------------------------------------------------


class FMPEC(MetaEstimatorMixin, RegressorMixin, BaseEstimator):
    """Fuzzy movement primitive with environmental constraints (FMPEC).

    Learns a T2FMP of positions and regulates it out of the collision area of an
    environment (Algorithm 3 of [1], Eqs. (30)-(39)): while some point of the
    reproduced trajectory has ``Γ < 1`` (Eq. (29)), the rules of the colliding
    segment are identified again under linear constraints that put their local
    models on the origin's side of a plane ``Λc`` just beyond the segment's chord
    (Steps A-C), or, keeping the shape, the trajectory is scaled about its start by
    how far those constraints moved it (Step D), until every point is free
    (Step E).

    Parameters
    ----------
    estimator : Type2FuzzyRegressor or None, default=None
        The T2FMP of the positions (cloned and fitted; the given object is never
        modified). ``None``: ``Type2FuzzyRegressor()``. Its own ``constraints`` are
        kept in every regulation.
    environment : EnvironmentClassifier or None, default=None
        The collision classifier ``Γ``. With ``cloud=None`` it must be fitted and is
        used as it is (wrap it in :class:`sklearn.frozen.FrozenEstimator` to keep
        it fitted through :func:`~sklearn.base.clone`, as in a search); with a
        ``cloud``, a clone of it (of ``EnvironmentClassifier()`` when ``None``) is
        fitted to the cloud.
    cloud : array-like of shape (n_points, n_outputs) or None, default=None
        The point cloud of the environment, for a clone of ``environment``.
    origin : array-like of shape (n_outputs,) or None, default=None
        The known free point ``p_o`` (robot base, depth sensor) towards which
        colliding segments are pushed. ``None``: the start of the original
        trajectory. It must be free (``Γ(p_o) >= 1``).
    keep_shape : bool, default=False
        Apply Step D (Eqs. (38)-(39)): the regulated trajectory is the original one
        scaled about ``anchor`` by ``scale_``. It needs the pushes of Step C to
        point roughly at the anchor (the defaults: origin and anchor both the
        start); pushes across the line from the anchor hardly change the scale.
    anchor : array-like of shape (n_outputs,) or None, default=None
        ``p_s``, the fixed point of the Step D scale. ``None``: the start of the
        original trajectory.
    plane_offset : float or None, default=None
        ``ψ`` of Eq. (31), in position units: how far beyond the chord of the
        colliding segment ``Λc`` lies. ``None``: 5 % of the largest width of the
        original trajectory's bounding box. When an iteration leaves the trajectory
        where it was (every new bound already met), ``ψ`` doubles for the next
        plane, up to that width.
    membership_threshold : float in (0, 1], default=0.1
        Besides the dominant rules ``L_r,ab`` of the colliding segment (Step A),
        the rules whose membership reaches this value somewhere on the segment are
        regulated (their weight there would otherwise pull the output back), but
        for the rules that dominate at the start or the end of the trajectory.
        ``1.0`` regulates ``L_r,ab`` alone, as in [1].
    max_iter : int, default=20
        Largest number of iterations (Steps A-E).
    consequent : {"local", "global"} or None, default="local"
        Consequent estimation set on the clone of ``estimator``. ``"local"``:
        per-rule least squares (Eq. (12) of [1]), so that Step C changes the
        regulated rules only. ``"global"`` (the T2FMP's default): all rules are
        fitted together, and the free ones counteract the constraints (2 of the
        12 scenes of ``benchmarks/bench_environment.py`` converged, against 12
        with ``"local"``). ``None`` keeps the estimator's.
    evaluation_inputs : array-like of shape (n_points, n_features), int or None, \
            default=None
        The inputs at which the trajectory is reproduced and checked, in trajectory
        order. ``None``: the inputs of the first demonstration (the rows of ``X``
        of ``groups[0]``; without ``groups``, the distinct rows of ``X`` in order of
        first appearance). An int ``n``: ``n`` inputs evenly spaced over the
        training range of a single input (300 in the experiments of [1]).

    Attributes
    ----------
    estimator_ : Type2FuzzyRegressor
        The regulated T2FMP, with the antecedents of ``original_estimator_``; its
        ``constraints`` are those of the last regulation. ``predict`` uses it.
    original_estimator_ : Type2FuzzyRegressor
        The T2FMP fitted to the demonstrations, before regulation.
    environment_ : EnvironmentClassifier
        The classifier used (``environment`` itself, or the clone fitted to
        ``cloud``).
    evaluation_inputs_ : ndarray of shape (n_points, n_features)
        The inputs of the checked trajectory.
    original_trajectory_ : ndarray of shape (n_points, n_outputs)
        The original reproduction at ``evaluation_inputs_``.
    trajectory_ : ndarray of shape (n_points, n_outputs)
        The regulated reproduction at ``evaluation_inputs_``.
    scores_ : ndarray of shape (n_points,)
        ``Γ`` along ``trajectory_``.
    min_score_ : float
        The smallest ``Γ`` along ``trajectory_``: at least 1 when ``converged_``.
    converged_ : bool
        Whether every point of ``trajectory_`` is free (``Γ >= 1``). ``False`` comes
        with a :class:`FMPECConvergenceWarning`: the regulated trajectory still
        collides and is not a safe path.
    n_iter_ : int
        Iterations run (0 when the original trajectory is free).
    planes_ : list of CollisionPlane
        The plane ``Λc`` (``β``, ``γ``, ``ε``, ``ψ``), the colliding indices ``a``
        and ``b``, and the rules of every iteration.
    scale_ : float
        The product of the ``ω`` of all iterations with ``keep_shape``, so that
        ``trajectory_ - anchor_ = scale_ * (original_trajectory_ - anchor_)``; 1.0
        without Step D.
    origin_ : ndarray of shape (n_outputs,)
        ``p_o``.
    anchor_ : ndarray of shape (n_outputs,)
        ``p_s``.
    plane_offset_ : float
        ``ψ`` of the first plane.
    n_outputs_ : int
        Number of position coordinates (2 or 3).
    n_features_in_ : int
        Number of inputs.
    feature_names_in_ : ndarray of shape (n_features_in_,)
        Names of the inputs, when ``X`` has string column names.

    See Also
    --------
    t2fmp_sklearn.Type2FuzzyRegressor : The T2FMP being regulated.
    t2fmp_sklearn.environment.EnvironmentClassifier : The collision classifier.
    t2fmp_sklearn.fuzzy.refit_consequents : The re-identification of Step C.

    Notes
    -----
    Where the printed algorithm is ambiguous (``docs/user_guide/fmpec.md``):

    - the bounds of all the planes so far are kept (per rule, coordinate and
      datum, the largest), so that a rule pushed out at one iteration is not
      released at the next; while the colliding segments of two iterations overlap,
      ``β`` keeps the side it had, so that a segment pushed past the line of sight
      of ``p_o`` goes on instead of swinging back;
    - coordinates with ``|β_r| < 0.1 max |β|`` are not bounded and the projection
      of Eq. (36) moves the data along the bounded ones only;
    - each set of bounds on a local model is reduced exactly to the vertices of the
      upper convex hull of its ``(input, bound)`` points before the quadratic
      programs are solved;
    - with Step D, Step C regulates the current (scaled) T2FMP on the
      demonstrations scaled alike, and the result is the original T2FMP with its
      local models scaled, so that :meth:`predict` gives the scaled copy at any
      input. The estimator's own constraints are not imposed on the scaled copy.

    Only the evaluation inputs are checked: make them dense enough for the
    obstacles' size. Without Step D the start and end of the trajectory move only
    through the regulated rules' memberships there (the T2FMP's ends can be pinned
    again by via-point modulation); with Step D the anchor stays fixed.

    References
    ----------
    .. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives
       for Imitation Learning", IEEE Transactions on Robotics.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier
    >>> t = np.linspace(0.0, 1.0, 100)
    >>> X = np.tile(t, 3)[:, None]
    >>> y = np.concatenate([np.c_[4 * t - 2, 0.3 * np.sin(np.pi * t) + e]
    ...                     for e in (-0.02, 0.0, 0.02)])
    >>> disk = 0.5 * make_point_cloud("disk", 1000, random_state=0)
    >>> fmpec = FMPEC(Type2FuzzyRegressor(6, random_state=0),
    ...               EnvironmentClassifier(10, random_state=0), cloud=disk,
    ...               origin=[0.0, 1.5])
    >>> fmpec.fit(X, y, groups=np.repeat([0, 1, 2], 100)).converged_
    True
    >>> bool(fmpec.environment_.score_samples(fmpec.predict(t[:, None])).min() >= 1)
    True
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict"]), None],
        "environment": [HasMethods(["score_samples"]), None],
        "cloud": ["array-like", None],
        "origin": ["array-like", None],
        "keep_shape": ["boolean"],
        "anchor": ["array-like", None],
        "plane_offset": [Interval(Real, 0.0, None, closed="neither"), None],
        "membership_threshold": [Interval(Real, 0.0, 1.0, closed="right")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "consequent": [StrOptions({"local", "global"}), None],
        "evaluation_inputs": [
            "array-like",
            Interval(Integral, 2, None, closed="left"),
            None,
        ],
    }

    def __init__(
        self,
        estimator=None,
        environment=None,
        *,
        cloud=None,
        origin=None,
        keep_shape=False,
        anchor=None,
        plane_offset=None,
        membership_threshold=0.1,
        max_iter=20,
        consequent="local",
        evaluation_inputs=None,
    ):
        self.estimator = estimator
        self.environment = environment
        self.cloud = cloud
        self.origin = origin
        self.keep_shape = keep_shape
        self.anchor = anchor
        self.plane_offset = plane_offset
        self.membership_threshold = membership_threshold
        self.max_iter = max_iter
        self.consequent = consequent
        self.evaluation_inputs = evaluation_inputs

    # -- validation ---------------------------------------------------------------

    def _fitted_environment(self, n_outputs):
        """The classifier ``Γ``: the fitted ``environment``, or a clone fitted to
        ``cloud``."""
        if self.cloud is not None:
            environment = self.environment
            environment = clone(
                EnvironmentClassifier() if environment is None else environment
            )
            try:
                environment.fit(self.cloud)
            except ValueError as error:
                message = f"The point cloud cannot be classified: {error}"
                raise ValueError(message) from error
        elif self.environment is None:
            raise ValueError(
                "FMPEC needs an environment: pass a fitted EnvironmentClassifier as "
                "environment, or a point cloud as cloud."
            )
        else:
            environment = self.environment
            check_is_fitted(
                environment,
                msg=(
                    "The environment is not fitted: fit it, pass cloud=... to fit a "
                    "clone here, or wrap a fitted one in "
                    "sklearn.frozen.FrozenEstimator to keep it through clone()."
                ),
            )
        if environment.n_features_in_ != n_outputs:
            raise ValueError(
                f"The environment has {environment.n_features_in_} dimensions but y "
                f"has {n_outputs} position coordinates."
            )
        return environment

    def _evaluation_inputs(self, X, groups):
        """The inputs of the checked trajectory, in trajectory order."""
        inputs = self.evaluation_inputs
        if inputs is None:
            if groups is not None:
                return X[groups == groups[0]]
            _, first = np.unique(X, axis=0, return_index=True)
            return X[np.sort(first)]
        if isinstance(inputs, Integral):
            if X.shape[1] != 1:
                raise ValueError(
                    "An int evaluation_inputs spaces inputs evenly over a single "
                    f"input; X has {X.shape[1]} features: pass the inputs instead."
                )
            return np.linspace(X.min(), X.max(), int(inputs))[:, None]
        inputs = validate_data(self, inputs, dtype=np.float64, reset=False)
        if inputs.shape[0] < 2:
            raise ValueError("evaluation_inputs needs at least 2 inputs.")
        return inputs

    def _point(self, value, default, name, n_outputs):
        """``origin`` or ``anchor`` as a finite point of the position space."""
        if value is None:
            return default.copy()
        point = np.asarray(value, dtype=np.float64).ravel()
        if point.shape != (n_outputs,) or not np.all(np.isfinite(point)):
            raise ValueError(
                f"{name} must be a finite point of {n_outputs} coordinates, got "
                f"{np.asarray(value).tolist()}."
            )
        return point

    # -- fit ------------------------------------------------------------------------

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, groups=None):
        """Learn the T2FMP of the positions and regulate it (Algorithm 3 of [1]).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs ``s`` (e.g. time), demonstrations stacked row by row.
        y : array-like of shape (n_samples, n_outputs)
            Positions ``ξ`` (2 or 3 coordinates), in the frame of the environment.
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample (the samples of a demonstration in order):
            passed to the T2FMP (Eq. (8)), and its first demonstration gives the
            default evaluation inputs.

        Returns
        -------
        self : FMPEC
            The fitted estimator.
        """
        X, y, groups = self._validate_fit_data(X, y, groups)
        self.n_outputs_ = y.shape[1]
        self.environment_ = self._fitted_environment(self.n_outputs_)
        self.original_estimator_ = self._fitted_estimator(X, y, groups)
        self.evaluation_inputs_ = self._evaluation_inputs(X, groups)
        self.original_trajectory_ = self.original_estimator_.predict(
            self.evaluation_inputs_
        )
        self._check_free_ends(self.original_trajectory_)
        start = self.original_trajectory_[0]
        self.origin_ = self._point(self.origin, start, "origin", self.n_outputs_)
        self.anchor_ = self._point(self.anchor, start, "anchor", self.n_outputs_)
        if self.environment_.score_samples(self.origin_[None])[0] < 1.0:
            raise ValueError(
                f"The origin {self.origin_.tolist()} is in the collision area "
                "(Γ < 1): FMPEC pushes trajectories towards a free point."
            )
        extent = float(np.ptp(self.original_trajectory_, axis=0).max())
        self.plane_offset_ = (
            _DEFAULT_OFFSET_FRACTION * extent
            if self.plane_offset is None
            else float(self.plane_offset)
        )
        self._regulate(X, y)
        return self

    def _validate_fit_data(self, X, y, groups):
        """``X``, ``y`` (2 or 3 position columns) and ``groups``, validated."""
        X, y = validate_data(
            self, X, y, multi_output=True, y_numeric=True, dtype=np.float64
        )
        if y.ndim != 2 or y.shape[1] not in (2, 3):
            raise ValueError(
                "FMPEC regulates positions: y must have 2 or 3 columns, got shape "
                f"{y.shape}."
            )
        if groups is not None:
            groups = np.asarray(groups)
            if groups.shape != (X.shape[0],):
                raise ValueError(
                    f"groups must have shape ({X.shape[0]},), got {groups.shape}."
                )
        return X, y, groups

    def _fitted_estimator(self, X, y, groups):
        """A clone of the T2FMP, with ``consequent`` set, fitted to the data."""
        estimator = Type2FuzzyRegressor() if self.estimator is None else self.estimator
        if not isinstance(estimator, Type2FuzzyRegressor):
            raise TypeError(
                "FMPEC regulates the rules of a T2FMP: estimator must be a "
                f"Type2FuzzyRegressor, got {type(estimator).__name__}."
            )
        estimator = clone(estimator)
        if self.consequent is not None:
            # The regulation of Step C re-identifies the rules with the memberships
            # of Eqs. (9) and (15) as printed.
            estimator.set_params(
                consequent=self.consequent, interval="clip", softening=0.0
            )
        return estimator.fit(X, y, groups=groups)

    def _check_free_ends(self, trajectory):
        """The start and end of the trajectory must be free: FMPEC keeps them."""
        scores = self.environment_.score_samples(trajectory[[0, -1]])
        for name, score in zip(("start", "end"), scores, strict=True):
            if score < 1.0:
                raise ValueError(
                    f"The {name} of the reproduced trajectory is in the collision "
                    f"area (Γ = {score:.3g} < 1); FMPEC regulates the segment between "
                    "free ends: move the demonstrations' ends or the obstacle."
                )

    def _regulate(self, X, Y):
        """Steps A-E of Algorithm 3, iterated at most ``max_iter`` times."""
        original = self.original_estimator_
        inputs = self.evaluation_inputs_
        memberships = _memberships(original, inputs)
        demos = _demonstrations(original, X, Y)
        extent = float(np.ptp(self.original_trajectory_, axis=0).max())
        regressor, trajectory = original, self.original_trajectory_
        scores = self.environment_.score_samples(trajectory)
        bounds, planes, scale, stop = {}, [], 1.0, None
        offset = self.plane_offset_
        while scores.min() < 1.0:
            if len(planes) == self.max_iter:
                stop = f"max_iter={self.max_iter} iterations"
                break
            plane = self._plane(
                trajectory,
                np.flatnonzero(scores < 1.0),
                memberships,
                planes[-1] if planes else None,
                offset,
            )
            try:
                if self.keep_shape:
                    scale *= self._shape_step(original, scale, trajectory, plane, demos)
                    regressor = _scaled_regressor(original, scale, self.anchor_)
                else:
                    _accumulate_bounds(bounds, plane, Y, demos)
                    constraints = _bound_constraints(bounds, demos.inputs)
                    regressor = refit_consequents(
                        original, X, Y, constraints=demos.constraints + constraints
                    )
            except ValueError as error:  # the estimator's own constraints conflict
                stop = f"a failed constrained fit ({error})"
                break
            planes.append(plane)
            previous, trajectory = trajectory, regressor.predict(inputs)
            scores = self.environment_.score_samples(trajectory)
            if np.abs(trajectory - previous).max() <= _DEGENERATE * extent:
                # Every new bound was met already: push farther next time.
                if offset >= extent:
                    stop = f"{len(planes)} iterations (the trajectory stopped moving)"
                    break
                offset *= 2.0
        self.estimator_ = regressor
        self.trajectory_ = trajectory
        self.scores_ = scores
        self.min_score_ = float(scores.min())
        self.converged_ = bool(self.min_score_ >= 1.0)
        self.n_iter_ = len(planes)
        self.planes_ = planes
        self.scale_ = float(scale)
        if not self.converged_:
            warnings.warn(
                f"FMPEC stopped after {stop} with {int(np.sum(scores < 1.0))} of "
                f"{scores.size} trajectory points still in the collision area "
                f"(min Γ = {self.min_score_:.3g}): the regulated trajectory is NOT "
                "collision-free (converged_=False). Increase max_iter or "
                "plane_offset, or choose another origin.",
                FMPECConvergenceWarning,
                stacklevel=4,
            )

    def _shape_step(self, original, scale, trajectory, plane, demos):
        """Step C on the current scaled model, then ``ω`` of Step D (Eq. (38)).

        The current trajectory is ``original`` scaled by ``scale`` about ``p_s``;
        Step C regulates that model on the demonstrations scaled alike.
        """
        base = _scaled_regressor(original, scale, self.anchor_)
        base_y = scale * (demos.Y - self.anchor_) + self.anchor_
        bounds = {}
        _accumulate_bounds(bounds, plane, base_y, demos)
        pushed = refit_consequents(
            base,
            demos.X,
            base_y,
            constraints=demos.constraints + _bound_constraints(bounds, demos.inputs),
        )
        return _shape_scale(
            trajectory,
            pushed.predict(self.evaluation_inputs_),
            self.anchor_,
            plane.first,
            plane.last,
        )

    def _plane(self, trajectory, colliding, memberships, previous, offset):
        """Steps A and B: the colliding segment, ``L_r,ab`` and the plane ``Λc``.

        ``previous`` is the plane of the last iteration (or None): while the
        colliding segments overlap, ``β`` keeps its side, so that a segment pushed
        past the line of sight of ``p_o`` goes on instead of swinging back.
        """
        a, b = int(colliding[0]), int(colliding[-1])
        first, last = trajectory[a], trajectory[b]
        middle = 0.5 * (first + last)
        # The fallback direction of a degenerate Λ0 points away from the obstacle.
        centres = getattr(self.environment_, "cluster_centers_", middle[None])
        nearest = centres[np.argmin(np.sum((centres - middle) ** 2, axis=1))]
        normal, degenerate = _plane_normal(first, last, self.origin_, nearest)
        if (
            previous is not None
            and a <= previous.last
            and previous.first <= b
            and normal @ previous.normal < 0.0
        ):
            normal = -normal
        support = -float(normal @ first)  # Λ1 through ξ(a), and ξ(b) as β ⊥ chord
        dominant, rules = zip(
            *(_segment_rules(m, a, b, self.membership_threshold) for m in memberships),
            strict=True,
        )
        return CollisionPlane(
            normal=normal,
            offset=support - offset,
            support_offset=support,
            plane_offset=offset,
            first=a,
            last=b,
            dominant_rules=dominant,
            rules=rules,
            degenerate=degenerate,
        )

    # -- predict ----------------------------------------------------------------------

    def predict(self, X):
        """The regulated trajectory at inputs ``X``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.

        Returns
        -------
        y : ndarray of shape (n_samples, n_outputs)
            Positions of the regulated T2FMP (with Step D: the scaled copy).
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return self.estimator_.predict(X)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = False
        return tags
