"""Step C of FMPEC as printed in the paper: re-identification under Eqs. (33)-(37).

The consequents of the T2FMP are identified again on the same antecedents
(:func:`~t2fmp_sklearn.fuzzy.refit_consequents`), every local model of a regulated
rule bounded along each coordinate ``r`` by the projection ``ξ̀(k)`` of the
demonstrations on ``Λc`` (Eq. (36)): ``g_r ξ_l,r(s(k)) >= g_r ξ̀_r(k)`` with
``g_r = sign(β_r)`` (Eq. (35): the local output on ``p_o``'s side of the
projection), at the data whose dominant rule is in ``L_r,ab``; the rows of the other
data are left out (what the large ``ϖ`` of Eq. (37) does). This is FMPEC's
``regulation="paper"``.
"""

from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..fuzzy import LinearConstraint
from ._planes import _DEGENERATE, _memberships

#: Coordinates with ``|β_r|`` below this fraction of the largest are not bounded.
_MIN_COMPONENT = 0.1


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
        n_rules=[model.n_rules for model in regressor.rules_],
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
