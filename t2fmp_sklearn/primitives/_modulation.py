"""Trajectory modulation of the T2FMP: via-points and end-points, Algorithm 2 of [1].

Notation (EQUATIONS.md, section 6): a via-point ``(ŝ, ξ̂)`` has an input ``ŝ ∈ R^I``
and outputs ``ξ̂ ∈ R^O``; the model of output ``r`` has ``L`` rules with centres
``c_l = [s_c,l; ξ_c,l]``, input norms ``Â_l``, spreads ``Δμ_l`` and coefficient
vectors ``a = [a_0, a_1, ..., a_I]``. ``S(ŝ) = [1, ŝᵀ]``; ``ζ`` is the threshold of
Eq. (21).

For each output model and each via-point that fixes that output:

1. Eq. (20): the learned rule whose centre input is nearest to ``ŝ`` (Euclidean).
2. Eq. (21): if it lies within ``ζ``, the via-point replaces it (its rule is
   removed); otherwise the via-point is inserted. A learned rule is replaced by one
   via-point at most (the closest); via-point rules are never replaced.
3. Step 2: the new rule, centred at ``[ŝ; ξ̂_r]``, takes the norm matrices ``A`` and
   ``Â`` of that nearest learned rule (its range of influence).
4. Eq. (22): coefficients with ``S(ŝ) a = ξ̂_r`` and equal lower and upper vectors.
   The equation fixes the intercept given the slopes, ``a_0 = ξ̂_r - ŝ · a_1..I``;
   the slopes are free, and :data:`VIA_COEF` lists the ways of choosing them.

Exact pass-through (section 11.1 of EQUATIONS.md). Eq. (16) would give every other
rule an upper membership ``Δμ_j > 0`` at ``ŝ``, so the output would miss ``ξ̂``. The
new rules are *pinned* (``Type2FuzzyModel.pinned``): the spreads of all rules are
multiplied by ``1 - Σ_pinned μ(s)`` (:func:`~t2fmp_sklearn.fuzzy.type2_weights`).
At ``ŝ`` the pinned rule has membership exactly 1, every spread vanishes and the
output is the pinned rule's local output ``ξ̂_r``; around it the memberships, and
so the damping and the output, vary continuously. A pinned rule has ``Δμ = 0``
(its local model is exact, so it has no interval of its own: with ``Δμ > 0`` its
upper membership would keep a floor ``Δμ`` along the whole trajectory and its
straight-line local model would leak everywhere) and its output variance in the
band of Eq. (19) is zero, so the band pinches at every via-point.

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
"""

from numbers import Real
from typing import NamedTuple

import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial.distance import cdist
from sklearn.base import (
    BaseEstimator,
    MetaEstimatorMixin,
    RegressorMixin,
    _fit_context,
    clone,
)
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from ..fuzzy._constraints import reduce_rows, solve_constrained_lsq
from ..fuzzy._model import (
    ModelStack,
    Type2FuzzyModel,
    cholesky_objective,
    global_design,
    predict_model,
    type2_weights,
)
from ..fuzzy._regressor import Type2FuzzyRegressor
from ..metrics import modulation_error

#: The solutions of the under-determined Eq. (22) (``via_coef``), best first by
#: ``benchmarks/results/modulation.md``.
VIA_COEF = ("global", "min_divergence", "tangent", "nearest", "min_norm")

#: ``threshold="auto"``: ζ is this fraction of the median spacing of the centres.
AUTO_THRESHOLD_FRACTION = 0.25

# Reference inputs on which the divergence from the learned trajectory is measured.
_N_REFERENCE = 100
# Weight, per reference input, of the anchoring of "global" and "min_divergence"
# (see _anchor_penalty): a via rule changing its slope by g costs like a divergence
# of sqrt(_ANCHOR) g w at every reference input (w: the typical rule width), so it
# matters only for rules that have almost no weight on the reference inputs.
_ANCHOR = 1e-3
# Inputs closer than this fraction of the input range are the same input.
_SAME_INPUT_RTOL = 1e-9
# Relative ridge on the diagonal of the least-squares systems (numerical safety).
_RIDGE = 1e-12


# ---------------------------------------------------------------------------
# Eqs. (20)-(21) and Step 2: the structure of the modulated model
# ---------------------------------------------------------------------------


def centre_spacing(centre_inputs):
    """Median distance from each centre's input to the nearest other centre's input.

    Parameters
    ----------
    centre_inputs : ndarray of shape (n_rules, n_inputs)
        Input parts ``s_c,l`` of the cluster centres.

    Returns
    -------
    spacing : float
        0 for a single rule.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import centre_spacing
    >>> centre_spacing(np.array([[0.0], [1.0], [3.0]]))
    1.0
    """
    if centre_inputs.shape[0] < 2:
        return 0.0
    distances = cdist(centre_inputs, centre_inputs)
    np.fill_diagonal(distances, np.inf)
    return float(np.median(distances.min(axis=1)))


def same_input_tolerance(inputs):
    """Distance under which two inputs count as the same: 1e-9 of their range.

    Closer inputs cannot be told apart by the squared distances of Eq. (15) (they
    underflow, or a crisp membership of one would be shared with the other).

    Parameters
    ----------
    inputs : ndarray of shape (n_samples, n_inputs)
        Inputs that set the scale (the training inputs).

    Returns
    -------
    tolerance : float
    """
    scale = float(np.max(np.ptp(inputs, axis=0))) if inputs.size else 0.0
    if scale == 0.0:
        scale = float(np.max(np.abs(inputs))) if inputs.size else 1.0
    return _SAME_INPUT_RTOL * (scale if scale > 0.0 else 1.0)


def nearest_rules(via_inputs, centre_inputs, tolerance=0.0):
    """The centre nearest to each via-point's input, Eq. (20) (Euclidean distance).

    Parameters
    ----------
    via_inputs : ndarray of shape (n_via, n_inputs)
        ``ŝ(i)``.
    centre_inputs : ndarray of shape (n_rules, n_inputs)
        ``s_c,l`` of the candidate rules.
    tolerance : float, default=0.0
        Distance under which a centre coincides with a via-point's input.

    Returns
    -------
    nearest : ndarray of shape (n_via,) of int
        Index of the nearest centre.
    distance : ndarray of shape (n_via,)
        Its distance.
    coincident : ndarray of shape (n_rules,) of bool
        Centres within ``tolerance`` of the input of a via-point.
    """
    distances = cdist(via_inputs, centre_inputs)
    nearest = distances.argmin(axis=1)
    coincident = np.any(distances <= tolerance, axis=0)
    return nearest, distances[np.arange(len(nearest)), nearest], coincident


def replacements(nearest, distance, threshold):
    """Which via-points replace their nearest rule, Eq. (21).

    A via-point within ``threshold`` of its nearest centre replaces that rule. When
    several claim the same rule, the closest replaces it (the first one on ties) and
    the others are inserted, so that every via-point keeps a rule of its own.

    Parameters
    ----------
    nearest : ndarray of shape (n_via,) of int
    distance : ndarray of shape (n_via,)
    threshold : float
        ``ζ``.

    Returns
    -------
    replace : ndarray of shape (n_via,) of bool

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import replacements
    >>> replacements(np.array([0, 0, 1]), np.array([0.2, 0.1, 0.5]), 0.3)
    array([False,  True, False])
    """
    order = np.argsort(distance, kind="stable")
    candidates = order[distance[order] <= threshold]
    # The first (closest) candidate of each rule, by a stable sort on the rule.
    claimed = nearest[candidates]
    by_rule = np.argsort(claimed, kind="stable")
    first = np.ones(len(candidates), dtype=bool)
    first[1:] = claimed[by_rule[1:]] != claimed[by_rule[:-1]]
    replace = np.zeros(len(nearest), dtype=bool)
    replace[candidates[by_rule[first]]] = True
    return replace


def insert_via_rules(model, via_inputs, via_values, nearest, replace, remove=None):
    """The modulated rule base: Eq. (21) and Step 2 of Algorithm 2 of [1].

    The replaced rules are removed; one pinned rule per via-point is appended, centred
    at ``[ŝ; ξ̂_r]``, with the norm matrices of its nearest rule, ``Δμ = 0`` and the
    covariance of its nearest rule with the output row and column set to zero (no
    output variance in Eq. (19) where the output is prescribed). Its coefficients are
    placeholders (the nearest rule's centre coefficients) until Eq. (22) is solved.

    Parameters
    ----------
    model : Type2FuzzyModel
        The learned model of one output.
    via_inputs : ndarray of shape (n_via, n_inputs)
    via_values : ndarray of shape (n_via,)
        ``ξ̂_r(i)``, finite.
    nearest : ndarray of shape (n_via,) of int
        Nearest rule of each via-point (Eq. (20)).
    replace : ndarray of shape (n_via,) of bool
        Eq. (21).
    remove : ndarray of shape (n_rules,) of bool, default=None
        Further rules to remove (learned rules centred exactly at a via-point's
        input besides the replaced one: they would share its crisp membership).

    Returns
    -------
    modulated : Type2FuzzyModel
        The kept rules first (in their order), then the via-point rules in the order
        of ``via_inputs``.
    keep : ndarray of shape (n_rules,) of bool
        The learned rules kept.
    """
    keep = np.ones(model.n_rules, dtype=bool) if remove is None else ~remove
    keep[nearest[replace]] = False
    covariances = model.covariances[nearest].copy()
    covariances[:, -1, :] = 0.0
    covariances[:, :, -1] = 0.0
    placeholder = 0.5 * (model.lower_coef[nearest] + model.upper_coef[nearest])
    n_via = len(via_values)
    modulated = Type2FuzzyModel(
        centers=np.concatenate(
            [model.centers[keep], np.column_stack([via_inputs, via_values])]
        ),
        covariances=np.concatenate([model.covariances[keep], covariances]),
        norm_matrices=np.concatenate(
            [model.norm_matrices[keep], model.norm_matrices[nearest]]
        ),
        input_norms=np.concatenate(
            [model.input_norms[keep], model.input_norms[nearest]]
        ),
        membership_spread=np.concatenate(
            [model.membership_spread[keep], np.zeros(n_via)]
        ),
        lower_coef=np.concatenate([model.lower_coef[keep], placeholder]),
        upper_coef=np.concatenate([model.upper_coef[keep], placeholder]),
        pinned=np.concatenate([model.pinned[keep], np.ones(n_via, dtype=bool)]),
        fuzzifier=model.fuzzifier,
        interval=model.interval,
        # A via rule is crisp at its input (no softening), so that it is met there.
        softening=None
        if model.softening is None
        else np.concatenate([model.softening[keep], np.zeros(n_via)]),
    )
    return modulated, keep


class ModulationReference(NamedTuple):
    """What modulating one learned output model needs, computed once per fit.

    Attributes
    ----------
    inputs : ndarray of shape (n_reference, n_inputs)
        Reference inputs, sorted (where the divergence from the learned trajectory
        is measured).
    outputs : ndarray of shape (n_reference,)
        The learned output there.
    gradients : ndarray of shape (n_reference, n_inputs)
        Its gradient there (central differences).
    width : float
        Typical distance between neighbouring centres (:func:`centre_spacing`).
    tolerance : float
        Distance under which two inputs are the same
        (:func:`same_input_tolerance`).
    """

    inputs: np.ndarray
    outputs: np.ndarray
    gradients: np.ndarray
    width: float
    tolerance: float


def modulation_reference(model, inputs):
    """Precompute the :class:`ModulationReference` of a learned output model.

    Parameters
    ----------
    model : Type2FuzzyModel
        The learned model.
    inputs : ndarray of shape (n_reference, n_inputs)
        Reference inputs (e.g. :func:`reference_inputs` of the training inputs).

    Returns
    -------
    reference : ModulationReference
    """
    inputs = np.unique(inputs, axis=0)
    n_inputs = inputs.shape[1]
    extent = np.ptp(inputs, axis=0)
    step = 1e-5 * np.where(extent > 0, extent, 1.0)
    width = centre_spacing(model.centers[~model.pinned, :n_inputs])
    return ModulationReference(
        inputs=inputs,
        outputs=predict_model(model, inputs),
        gradients=output_gradient(model, inputs, step),
        width=width if width > 0 else max(float(np.max(extent)), 1.0),
        tolerance=same_input_tolerance(inputs),
    )


def _reference_gradient(reference, via_inputs):
    """The learned output's gradient at the via inputs, from the reference inputs.

    Interpolated linearly along a single input (held constant beyond the ends);
    for several inputs, that of the nearest reference input.
    """
    if via_inputs.shape[1] == 1:
        return np.interp(
            via_inputs[:, 0], reference.inputs[:, 0], reference.gradients[:, 0]
        )[:, None]
    nearest = cdist(via_inputs, reference.inputs).argmin(axis=1)
    return reference.gradients[nearest]


# ---------------------------------------------------------------------------
# Eq. (22): the coefficients of the new rules
# ---------------------------------------------------------------------------
#
# Every solution of S(ŝ_i) a_i = ξ̂_i is a_i = e_0 ξ̂_i + N_i z_i with the slopes z_i
# free and N_i = [-ŝ_iᵀ; I] (S(ŝ_i) N_i = 0). Each choice of VIA_COEF is a
# quadratic objective ½ xᵀ G x - xᵀ b in the free variables x (the slopes, and for
# "global" the centre coefficients of the kept rules too), so constraints and the
# unconstrained case share one code path.


def _particular_solution(via_inputs, via_values):
    """``e_0 ξ̂`` (intercept only): shape (n_via, n_inputs + 1)."""
    coef = np.zeros((len(via_values), via_inputs.shape[1] + 1))
    coef[:, 0] = via_values
    return coef


def _null_space_design(design, via_inputs):
    """Columns of ``design`` (blocks of ``[1, s]`` per via rule) mapped to the slopes.

    ``design @ a`` with ``a_i = N_i z_i`` equals ``result @ z``.

    Parameters
    ----------
    design : ndarray of shape (n_reference, n_via * (n_inputs + 1))
    via_inputs : ndarray of shape (n_via, n_inputs)

    Returns
    -------
    result : ndarray of shape (n_reference, n_via * n_inputs)
    """
    n_via, n_inputs = via_inputs.shape
    blocks = design.reshape(design.shape[0], n_via, n_inputs + 1)
    # N_i z_i = [-ŝ_i · z_i; z_i]: the intercept column times -ŝ_i joins each slope.
    mapped = blocks[:, :, 1:] - blocks[:, :, :1] * via_inputs[None, :, :]
    return mapped.reshape(design.shape[0], n_via * n_inputs)


def _centre_slopes(model, nearest):
    """Slopes of the nearest rules' centre coefficients ``(a̲ + ā) / 2``."""
    return 0.5 * (model.lower_coef[nearest, 1:] + model.upper_coef[nearest, 1:])


def output_gradient(model, inputs, step):
    """Gradient of the model output by central differences.

    Parameters
    ----------
    model : Type2FuzzyModel
    inputs : ndarray of shape (n_points, n_inputs)
    step : ndarray of shape (n_inputs,)
        Difference step per input.

    Returns
    -------
    gradient : ndarray of shape (n_points, n_inputs)
    """
    n_points, n_inputs = inputs.shape
    shifts = np.eye(n_inputs) * step  # (n_inputs, n_inputs)
    points = np.concatenate(
        [(inputs[None] + shifts[:, None]), (inputs[None] - shifts[:, None])]
    ).reshape(-1, n_inputs)
    values = predict_model(model, points).reshape(2, n_inputs, n_points)
    return ((values[0] - values[1]) / (2.0 * step[:, None])).T


def _block_diagonal(blocks):
    """A block-diagonal matrix from equal square blocks.

    Parameters
    ----------
    blocks : ndarray of shape (n_blocks, p, p)

    Returns
    -------
    matrix : ndarray of shape (n_blocks * p, n_blocks * p)
    """
    n_blocks, p, _ = blocks.shape
    matrix = np.zeros((n_blocks * p, n_blocks * p))
    offsets = np.arange(n_blocks)[:, None, None] * p
    rows = offsets + np.arange(p)[None, :, None]
    cols = offsets + np.arange(p)[None, None, :]
    matrix[rows, cols] = blocks
    return matrix


def _anchor_penalty(centre_inputs, width, strength):
    """Quadratic penalty on rule coefficients: output change at the centre, slopes.

    ``strength (Δa · S(s_c))² + strength width² ‖Δa_1..I‖²`` per rule: the squared
    change of the local model at its centre and at about one rule width from it, in
    output units like the divergence it is added to.

    Parameters
    ----------
    centre_inputs : ndarray of shape (n_rules, n_inputs)
    width : float
        Typical distance between neighbouring centres.
    strength : float

    Returns
    -------
    penalty : ndarray of shape (n_rules * (n_inputs + 1), n_rules * (n_inputs + 1))
        Block-diagonal, positive definite.
    """
    n_rules, n_inputs = centre_inputs.shape
    regressors = np.empty((n_rules, n_inputs + 1))
    regressors[:, 0] = 1.0
    regressors[:, 1:] = centre_inputs
    blocks = regressors[:, :, None] * regressors[:, None, :]
    slopes = np.arange(1, n_inputs + 1)
    blocks[:, slopes, slopes] += width**2
    return _block_diagonal(strength * blocks)


def _divergence_objective(design, target, penalty, anchor):
    """``½‖design x - target‖² + ½ (x - anchor)ᵀ penalty (x - anchor)`` as ``(G, b)``.

    A tiny ridge relative to the diagonal keeps the system solvable in any case.
    """
    gram = design.T @ design + penalty
    gram[np.diag_indices_from(gram)] *= 1.0 + _RIDGE
    return gram, design.T @ target + penalty @ anchor


def _via_objective(
    original, modulated, via_inputs, via_values, nearest, how, reference
):
    """The quadratic objective ``(G, b)`` of Eq. (22) in the free variables.

    Parameters
    ----------
    original : Type2FuzzyModel
        The learned model.
    modulated : Type2FuzzyModel
        From :func:`insert_via_rules` (kept rules first, via rules last).
    via_inputs, via_values, nearest : see :func:`insert_via_rules`
    how : str
        One of :data:`VIA_COEF`.
    reference : ModulationReference
        The learned trajectory at the reference inputs, its gradient, the rule
        width.

    Returns
    -------
    gram : ndarray of shape (n_free, n_free) or None
        None for the identity (the closed forms ``"nearest"`` and ``"tangent"``).
    rhs : ndarray of shape (n_free,)
        For ``"global"``, the free variables are the kept rules' centre coefficients
        (flattened rule-major) followed by the via rules' slopes; otherwise the via
        rules' slopes alone.
    """
    n_via, n_inputs = via_inputs.shape
    if how == "nearest":
        return None, _centre_slopes(original, nearest).ravel()
    if how == "min_norm":
        # ‖e_0 ξ̂ + N z‖² = (ξ̂ - ŝ·z)² + ‖z‖²: G_i = I + ŝ ŝᵀ, b_i = ŝ ξ̂.
        gram = np.eye(n_inputs) + via_inputs[:, :, None] * via_inputs[:, None, :]
        rhs = (via_inputs * via_values[:, None]).ravel()
        return _block_diagonal(gram), rhs
    if how == "tangent":
        extent = np.ptp(reference.inputs, axis=0)
        step = 1e-5 * np.where(extent > 0, extent, 1.0)
        return None, output_gradient(original, via_inputs, step).ravel()
    tangent = _reference_gradient(reference, via_inputs).ravel()
    # Least squares on the learned trajectory at the reference inputs, Eq. (18)
    # being linear in the coefficients once the antecedents are fixed.
    _, lower_w, upper_w = type2_weights(modulated, reference.inputs)
    regressors = np.empty((len(reference.inputs), n_inputs + 1))
    regressors[:, 0] = 1.0
    regressors[:, 1:] = reference.inputs
    lower_design, upper_design = (
        design.T for design in global_design(regressors, lower_w, upper_w)
    )
    p = n_inputs + 1
    n_kept = modulated.n_rules - n_via
    kept = slice(0, n_kept * p)
    via = (lower_design + upper_design)[:, n_kept * p :]
    target = (
        reference.outputs - via @ _particular_solution(via_inputs, via_values).ravel()
    )
    via = _null_space_design(via, via_inputs)
    # The slopes of a via rule are anchored to the tangent: a via-point outside the
    # reference inputs (or crowded by others) has little weight there, and the
    # divergence alone would give it any slope.
    strength = _ANCHOR * len(reference.inputs)
    width = reference.width
    via_penalty = np.eye(n_via * n_inputs) * (strength * width**2)
    kept_lower = modulated.lower_coef[:n_kept].ravel()
    kept_upper = modulated.upper_coef[:n_kept].ravel()
    if how == "min_divergence":
        target = target - lower_design[:, kept] @ kept_lower
        target = target - upper_design[:, kept] @ kept_upper
        return _divergence_objective(via, target, via_penalty, tangent)
    # "global": the kept rules' centres are free too, anchored to the learned ones;
    # their lower-upper half-widths are kept.
    half_width = 0.5 * (kept_upper - kept_lower)
    target = target - (upper_design[:, kept] - lower_design[:, kept]) @ half_width
    kept_penalty = _anchor_penalty(
        modulated.centers[:n_kept, :n_inputs], width, strength
    )
    penalty = np.zeros((n_kept * p + n_via * n_inputs,) * 2)
    penalty[: n_kept * p, : n_kept * p] = kept_penalty
    penalty[n_kept * p :, n_kept * p :] = via_penalty
    design = np.hstack([(lower_design + upper_design)[:, kept], via])
    centres = 0.5 * (kept_lower + kept_upper)
    return _divergence_objective(
        design, target, penalty, np.concatenate([centres, tangent])
    )


def _constraint_system(rows, via_inputs, via_values, n_free, offset):
    """Constraint rows on the via rules' coefficients, mapped to the free variables.

    ``C a_i >= d`` with ``a_i = e_0 ξ̂_i + N_i z_i`` becomes
    ``(C N_i) z_i >= d - C[:, 0] ξ̂_i``.

    Parameters
    ----------
    rows : list of (ndarray of int, ndarray (n_rows, p), ndarray (n_rows,))
        Via-point positions (in ``via_inputs``) and rows on their coefficients.
    via_inputs, via_values : the via-points
    n_free : int
        Number of free variables.
    offset : int
        Index of the first slope among the free variables.

    Returns
    -------
    C : ndarray of shape (n_rows, n_free)
    d : ndarray of shape (n_rows,)
    """
    n_inputs = via_inputs.shape[1]
    C_parts, d_parts = [], []
    for positions, C, d in rows:
        for i in positions.tolist():
            full = np.zeros((C.shape[0], n_free))
            start = offset + i * n_inputs
            full[:, start : start + n_inputs] = C[:, 1:] - C[:, :1] * via_inputs[i]
            C_parts.append(full)
            d_parts.append(d - C[:, 0] * via_values[i])
    if not C_parts:
        return np.empty((0, n_free)), np.empty(0)
    return np.vstack(C_parts), np.concatenate(d_parts)


def _solve_objective(gram, rhs, constraints, solver_options, describe):
    """Minimise ``½ xᵀ G x - xᵀ b`` (``G = I`` when None), under ``C x >= d``."""
    if constraints is None or constraints[0].shape[0] == 0:
        if gram is None:  # the identity: the closed forms
            return rhs
        try:
            return np.linalg.solve(gram, rhs)
        except np.linalg.LinAlgError:
            return np.linalg.lstsq(gram, rhs, rcond=None)[0]
    C, d, impossible = reduce_rows(*constraints)
    if gram is None:
        gram = np.eye(len(rhs))
    solution = None
    if not impossible:
        P, q = cholesky_objective(gram, rhs)
        solution = solve_constrained_lsq(
            P, q, C, d, solver_options=solver_options, describe=describe
        )
    if solution is None:
        raise ValueError(
            f"The via-point constraints of {describe} are infeasible: no local model "
            "through the via-point satisfies them."
        )
    return solution


def modulate_model(
    model,
    via_inputs,
    via_values,
    *,
    threshold,
    via_coef="global",
    reference=None,
    constraint_rows=None,
    solver_options=None,
    describe="the model",
):
    """Modulate one learned output model through via-points, Algorithm 2 of [1].

    Eqs. (20)-(21) and Step 2 (:func:`insert_via_rules`), then Eq. (22): the via
    rules' local models pass through their via-points (``a̲ = ā``), their slopes
    chosen by ``via_coef``:

    - ``"global"``: the slopes of the via rules *and* the centre coefficients of all
      kept rules (their lower-upper half-widths unchanged) minimise the squared
      divergence of the modulated output from the learned one at the reference
      inputs, in one least-squares problem with the via-points as equality
      constraints (an extension of Algorithm 2, which leaves the kept rules as
      they are);
    - ``"min_divergence"``: the same objective over the via rules' slopes only;
    - ``"tangent"``: the gradient of the learned output at ``ŝ``;
    - ``"nearest"``: the slopes of the nearest learned rule (the intercept moves);
    - ``"min_norm"``: the minimum-norm solution of Eq. (22),
      ``a = S(ŝ)ᵀ ξ̂ / ‖S(ŝ)‖²`` (not invariant to the units of the inputs).

    The two least-squares solutions carry a small quadratic penalty that anchors
    the via rules' slopes to the learned output's gradient and the kept rules'
    coefficients to the learned ones: a rule with almost no weight at the
    reference inputs (a via-point beyond them, or crowded by others) then keeps a
    sensible local model instead of any that the divergence alone would allow.

    Parameters
    ----------
    model : Type2FuzzyModel
        The learned model of one output. Its pinned rules (if any) are kept and never
        replaced.
    via_inputs : ndarray of shape (n_via, n_inputs)
        Distinct via-point inputs ``ŝ(i)``.
    via_values : ndarray of shape (n_via,)
        ``ξ̂_r(i)``, finite.
    threshold : float
        ``ζ`` of Eq. (21), in input units.
    via_coef : {"global", "min_divergence", "tangent", "nearest", "min_norm"}, \
            default="global"
        The solution of Eq. (22).
    reference : ModulationReference, default=None
        The learned trajectory at reference inputs, where ``"global"`` and
        ``"min_divergence"`` measure the divergence (:func:`modulation_reference`);
        None uses the centres' inputs and the via inputs.
    constraint_rows : list of (ndarray of int, ndarray, ndarray), default=None
        Linear constraints ``C a >= d`` on the coefficients ``a`` of the rules of
        the via-points at the given positions (Eq. (22) with Eq. (13)); solved with
        cvxpy and Clarabel.
    solver_options : dict, default=None
        Keyword arguments of ``cvxpy.Problem.solve``.
    describe : str, default="the model"
        Name of the model in error messages.

    Returns
    -------
    modulated : Type2FuzzyModel
        Kept rules first, then one pinned rule per via-point.
    nearest : ndarray of shape (n_via,) of int
        Index (in ``model``) of each via-point's nearest rule, Eq. (20).
    replace : ndarray of shape (n_via,) of bool
        Whether it was replaced, Eq. (21).

    Raises
    ------
    ValueError
        If the constraints are infeasible.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.fuzzy import predict_model
    >>> from t2fmp_sklearn.primitives import modulate_model
    >>> t = np.linspace(0, 1, 50)[:, None]
    >>> t2fmp = Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0)
    >>> t2fmp = t2fmp.fit(t, np.sin(3 * t[:, 0]))
    >>> model, nearest, replace = modulate_model(
    ...     t2fmp.models_[0], np.array([[0.5]]), np.array([2.0]), threshold=0.05)
    >>> predict_model(model, np.array([[0.5]]))
    array([2.])
    """
    candidates = np.flatnonzero(~model.pinned)
    n_inputs = via_inputs.shape[1]
    if reference is None:
        reference = modulation_reference(
            model, np.concatenate([model.centers[:, :n_inputs], via_inputs])
        )
    nearest, distance, coincident = nearest_rules(
        via_inputs, model.centers[candidates, :n_inputs], reference.tolerance
    )
    nearest = candidates[nearest]
    replace = replacements(nearest, distance, threshold)
    remove = np.zeros(model.n_rules, dtype=bool)
    remove[candidates[coincident]] = True
    modulated, _ = insert_via_rules(
        model, via_inputs, via_values, nearest, replace, remove
    )
    gram, rhs = _via_objective(
        model, modulated, via_inputs, via_values, nearest, via_coef, reference
    )
    n_slopes = via_inputs.size
    constraints = None
    if constraint_rows:
        constraints = _constraint_system(
            constraint_rows, via_inputs, via_values, len(rhs), len(rhs) - n_slopes
        )
    x = _solve_objective(gram, rhs, constraints, solver_options, describe)
    return _with_coefficients(modulated, x, via_inputs, via_values), nearest, replace


def _with_coefficients(modulated, x, via_inputs, via_values):
    """Put the solved free variables into the model (see :func:`_via_objective`)."""
    n_via, n_inputs = via_inputs.shape
    p = n_inputs + 1
    slopes = x[len(x) - n_via * n_inputs :].reshape(n_via, n_inputs)
    # The intercept from Eq. (22) itself, so that the via-point is met to rounding.
    via_coef = np.empty((n_via, p))
    via_coef[:, 0] = via_values - np.sum(slopes * via_inputs, axis=1)
    via_coef[:, 1:] = slopes
    lower = modulated.lower_coef.copy()
    upper = modulated.upper_coef.copy()
    n_kept = modulated.n_rules - n_via
    if len(x) > n_via * n_inputs:
        centres = x[: n_kept * p].reshape(n_kept, p)
        half_width = 0.5 * (upper[:n_kept] - lower[:n_kept])
        lower[:n_kept], upper[:n_kept] = centres - half_width, centres + half_width
    lower[n_kept:] = via_coef
    upper[n_kept:] = via_coef
    return modulated._replace(lower_coef=lower, upper_coef=upper)


# ---------------------------------------------------------------------------
# Validation helpers
# ---------------------------------------------------------------------------


def _as_float(values, name):
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric: {exc}") from exc


def check_via_points(via_inputs, via_outputs, n_inputs, n_outputs):
    """Validate via-points against the dimensions of the training data.

    Parameters
    ----------
    via_inputs : array-like of shape (n_via, n_inputs) or None
        Finite. A 1-D array is read as one input per via-point when there is one
        input.
    via_outputs : array-like of shape (n_via, n_outputs) or None
        Finite or NaN (NaN leaves that output free at that via-point). A 1-D array
        is read as one value per via-point when there is one output.
    n_inputs, n_outputs : int
        Dimensions of the training data.

    Returns
    -------
    via_inputs : ndarray of shape (n_via, n_inputs)
    via_outputs : ndarray of shape (n_via, n_outputs)

    Raises
    ------
    ValueError
        If only one of the two is given, a shape disagrees, an input is not finite
        or an output is infinite.
    """
    if via_inputs is None and via_outputs is None:
        return np.empty((0, n_inputs)), np.empty((0, n_outputs))
    if via_inputs is None or via_outputs is None:
        raise ValueError("via_inputs and via_outputs must be given together.")
    inputs = _as_float(via_inputs, "via_inputs")
    outputs = _as_float(via_outputs, "via_outputs")
    if inputs.ndim == 1 and n_inputs == 1:
        inputs = inputs[:, None]
    if outputs.ndim == 1 and n_outputs == 1:
        outputs = outputs[:, None]
    if inputs.ndim != 2 or inputs.shape[1] != n_inputs:
        raise ValueError(
            f"via_inputs must have shape (n_via, {n_inputs}) like the training "
            f"inputs, got {inputs.shape}."
        )
    if outputs.ndim != 2 or outputs.shape != (inputs.shape[0], n_outputs):
        raise ValueError(
            f"via_outputs must have shape ({inputs.shape[0]}, {n_outputs}) (one row "
            f"per via-point, one column per output), got {outputs.shape}."
        )
    if not np.all(np.isfinite(inputs)):
        raise ValueError("via_inputs must be finite (no NaN or infinity).")
    if np.any(np.isinf(outputs)):
        raise ValueError(
            "via_outputs must be finite or NaN (NaN leaves an output free); got an "
            "infinity."
        )
    return inputs, outputs


def distinct_via_points(via_inputs, values, what, tolerance=0.0):
    """Merge coinciding via-points of one output; reject conflicting ones.

    Via-points whose inputs are at most ``tolerance`` apart (Euclidean; transitively)
    are one via-point: they are merged when they ask the same value, and conflict
    otherwise.

    Parameters
    ----------
    via_inputs : ndarray of shape (n_via, n_inputs)
    values : ndarray of shape (n_via,)
        Finite values of one output.
    what : str
        Name of the output in error messages.
    tolerance : float, default=0.0
        Distance under which two inputs are the same (the squared distances of the
        memberships, Eq. (15), would not tell them apart).

    Returns
    -------
    unique_inputs : ndarray of shape (n_distinct, n_inputs)
        The first via-point of each group, in the order of first appearance.
    unique_values : ndarray of shape (n_distinct,)
    position : ndarray of shape (n_via,) of int
        Row of ``unique_inputs`` of each via-point.

    Raises
    ------
    ValueError
        If two via-points have the same input and different values: no trajectory
        passes through both.
    """
    n_via = len(values)
    near = cdist(via_inputs, via_inputs) <= tolerance
    if np.count_nonzero(near) == n_via:  # only the diagonal: all distinct
        return via_inputs, values, np.arange(n_via)
    _, labels = connected_components(near, directed=False)
    _, first, position = np.unique(labels, return_index=True, return_inverse=True)
    # Groups numbered by their first member, so that the order of the via-points
    # is kept.
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    position = rank[position.ravel()]
    first = np.sort(first)
    conflict = values[first][position] != values
    if np.any(conflict):
        i = int(np.flatnonzero(conflict)[0])
        j = int(first[position[i]])
        raise ValueError(
            f"Conflicting via-points {j} and {i}: the same input "
            f"{via_inputs[i].tolist()} (within {tolerance:.3g}) with different "
            f"values {values[j]:g} and {values[i]:g} for {what}."
        )
    return via_inputs[first], values[first], position


def reference_inputs(X, n_reference=_N_REFERENCE):
    """Up to ``n_reference`` distinct training inputs at evenly spaced ranks.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
    n_reference : int, default=100

    Returns
    -------
    reference : ndarray of shape (min(n_distinct, n_reference), n_inputs)
        Sorted lexicographically (in time order for a time input).
    """
    distinct = np.unique(X, axis=0)
    if len(distinct) <= n_reference:
        return distinct
    ranks = np.round(np.linspace(0, len(distinct) - 1, n_reference)).astype(int)
    return distinct[ranks]


def _predict_models(models, X, return_std, single_output, stack=None):
    """Eqs. (15)-(19) for every output model, stacked like the regressor's.

    One vectorised pass over the packed models (:class:`~t2fmp_sklearn.fuzzy.
    ModelStack`); ``stack`` reuses one already built for these models.
    """
    if stack is None or not stack.is_for(models):
        stack = ModelStack(models)
    result = stack.predict(X, return_std)
    if single_output:
        return (result[0][:, 0], result[1][:, 0]) if return_std else result[:, 0]
    return result


# ---------------------------------------------------------------------------
# The estimator
# ---------------------------------------------------------------------------


class TrajectoryModulator(MetaEstimatorMixin, RegressorMixin, BaseEstimator):
    """Via-point and end-point modulation of a T2FMP (Algorithm 2 of [1]).

    ``fit`` fits the primitive (a clone of ``estimator``) on the demonstrations and
    modulates its type-2 fuzzy models so that the trajectory passes through the
    via-points ``(ŝ(i), ξ̂(i))``: per output, Eqs. (20)-(21) replace the nearest
    learned rule (within ``ζ``) or insert a rule centred at the via-point, Step 2
    gives it the nearest rule's norm matrices, and Eq. (22) its local model through
    the via-point. :meth:`modulate` applies new via-points to the learned models
    without refitting (the real-time path) and returns a new fitted modulator.

    The trajectory passes exactly (to rounding) through every via-point, also at the
    ends and beyond the demonstrated inputs, and stays continuous around it: the
    via-point rules are pinned rules, whose membership damps the interval spreads of
    Eq. (16) (see Notes).

    Parameters
    ----------
    estimator : estimator or None, default=None
        The primitive: an estimator whose fitted ``models_`` attribute is a list of
        :class:`~t2fmp_sklearn.fuzzy.Type2FuzzyModel` (one per output), such as
        :class:`~t2fmp_sklearn.Type2FuzzyRegressor` (None: its defaults). Cloned and
        fitted by :meth:`fit`; a fitted primitive wrapped in
        :class:`sklearn.frozen.FrozenEstimator` is used as it is.
    via_inputs : array-like of shape (n_via, n_features) or None, default=None
        Inputs ``ŝ(i)`` of the via-points (e.g. via-times), finite; inside or outside
        the demonstrated range.
    via_outputs : array-like of shape (n_via, n_outputs) or None, default=None
        Outputs ``ξ̂(i)``. NaN leaves that output free at that via-point (e.g. fix
        a position, not a velocity): that output's model ignores the via-point.
    threshold : "auto", float or array-like of shape (n_outputs,), default="auto"
        ``ζ`` of Eq. (21), in the units of the inputs: a via-point replaces its
        nearest learned rule when their inputs are at most ``ζ`` apart (Euclidean
        distance), and is inserted otherwise; one value for all output models, or
        one per output. ``"auto"``: per output model, ``0.25`` times the median
        distance between neighbouring centre inputs, so that a via-point replaces
        a rule when it falls in the middle half of that rule's share of the input
        space.
    via_coef : {"global", "min_divergence", "tangent", "nearest", "min_norm"}, \
            default="global"
        The solution of the under-determined Eq. (22) (see
        :func:`modulate_model`). ``"global"`` re-estimates the centre coefficients
        of all rules to stay closest to the learned trajectory; ``"min_divergence"``
        does so with the new rules' slopes only (Algorithm 2 as printed);
        ``"tangent"``, ``"nearest"`` and ``"min_norm"`` are closed forms.
    via_constraints : list of constraint objects or None, default=None
        :class:`~t2fmp_sklearn.fuzzy.OutputBounds`,
        :class:`~t2fmp_sklearn.fuzzy.SlopeBounds` or
        :class:`~t2fmp_sklearn.fuzzy.LinearConstraint` on the local models of the
        via-point rules (Eq. (22) with Eq. (13)). A constraint's ``output`` names the
        output model, its ``rules`` the via-points by their row in ``via_inputs``
        (None: every via-point); ``bound`` is irrelevant (lower = upper). Bounds
        without an ``input_range`` hold over the training inputs' range.
    solver_options : dict or None, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` for ``via_constraints``.

    Attributes
    ----------
    estimator_ : estimator
        The fitted primitive (shared, not copied, by :meth:`modulate`).
    models_ : list of Type2FuzzyModel
        The modulated model of each output: the kept learned rules, then one pinned
        rule per distinct via-point that fixes this output.
    via_inputs_ : ndarray of shape (n_via, n_features)
        The via-point inputs applied.
    via_outputs_ : ndarray of shape (n_via, n_outputs)
        The via-point outputs applied (NaN where free).
    via_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index in ``models_[r]`` of the rule of via-point ``i``; -1 where the output
        is free.
    nearest_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index of the learned rule nearest to via-point ``i`` (Eq. (20)), whose norm
        matrices the new rule took; -1 where free.
    replaced_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index of the learned rule that via-point ``i`` replaced (Eq. (21)); -1 where
        it was inserted or the output is free.
    threshold_ : ndarray of shape (n_outputs,)
        ``ζ`` of each output model.
    n_outputs_ : int
        Number of outputs.
    n_features_in_ : int
        Number of inputs.
    feature_names_in_ : ndarray of shape (n_features_in_,)
        Names of the inputs, when ``X`` has string column names.

    See Also
    --------
    modulate_model : The modulation of one output model.
    TrajectorySuperposition : Blend several modulated trajectories.
    t2fmp_sklearn.baselines.KMPRegressor : KMP and its via-point update.

    Notes
    -----
    Exact pass-through (EQUATIONS.md, 11.1): a via-point rule is crisp at its input
    (type-1 membership 1, Eq. (15)), and its membership multiplies the interval
    spreads of every rule by ``1 - μ``, so that at the via-point the output is that
    rule's local output; the spreads grow back continuously around it. Choice of
    Eq. (22) (EQUATIONS.md, 11.2) and of ``ζ``: measured on six letters in
    ``benchmarks/results/modulation.md``.

    The cost of :meth:`modulate` is that of a few small least-squares problems per
    output (cvxpy only with ``via_constraints``).

    References
    ----------
    .. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives
       for Imitation Learning", IEEE Transactions on Robotics.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.primitives import TrajectoryModulator
    >>> X, y, groups = make_letter_demos("G", n_demos=6, random_state=0)
    >>> modulator = TrajectoryModulator(
    ...     Type2FuzzyRegressor(8, random_state=0),
    ...     via_inputs=[[0.5], [1.5]], via_outputs=[[0.0, 0.0], [5.0, np.nan]],
    ... ).fit(X, y, groups=groups)
    >>> modulator.predict([[0.5]]).round(12)
    array([[0., 0.]])
    >>> moved = modulator.modulate([[1.0]], [[2.0, 3.0]])  # no refit
    >>> moved.predict([[1.0]]).round(12)
    array([[2., 3.]])
    >>> modulator.via_inputs_.ravel().tolist()  # the original is unchanged
    [0.5, 1.5]
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict"]), None],
        "via_inputs": ["array-like", None],
        "via_outputs": ["array-like", None],
        "threshold": [
            StrOptions({"auto"}),
            Interval(Real, 0.0, None, closed="left"),
            "array-like",
        ],
        "via_coef": [StrOptions(set(VIA_COEF))],
        "via_constraints": [list, tuple, None],
        "solver_options": [dict, None],
    }

    def __init__(
        self,
        estimator=None,
        *,
        via_inputs=None,
        via_outputs=None,
        threshold="auto",
        via_coef="global",
        via_constraints=None,
        solver_options=None,
    ):
        self.estimator = estimator
        self.via_inputs = via_inputs
        self.via_outputs = via_outputs
        self.threshold = threshold
        self.via_coef = via_coef
        self.via_constraints = via_constraints
        self.solver_options = solver_options

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, groups=None, sample_weight=None):
        """Fit the primitive on the demonstrations and apply the via-points.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs of the demonstrations.
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Outputs of the demonstrations.
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample, passed to the primitive's ``fit``.
        sample_weight : array-like of shape (n_samples,), default=None
            Passed to the primitive's ``fit``.

        Returns
        -------
        self : TrajectoryModulator
            The fitted modulator.
        """
        X, y = validate_data(
            self, X, y, multi_output=True, y_numeric=True, dtype=np.float64
        )
        estimator = Type2FuzzyRegressor() if self.estimator is None else self.estimator
        self.estimator_ = clone(estimator)
        fit_params = {}
        if groups is not None:
            fit_params["groups"] = groups
        if sample_weight is not None:
            fit_params["sample_weight"] = sample_weight
        self.estimator_.fit(X, y, **fit_params)
        self._check_primitive(X, y)
        self._prepare(X)
        via_inputs, via_outputs = check_via_points(
            self.via_inputs, self.via_outputs, self.n_features_in_, self.n_outputs_
        )
        self._apply(via_inputs, via_outputs)
        return self

    def _check_primitive(self, X, y):
        """The primitive exposes one type-2 fuzzy model per output of ``y``."""
        models = getattr(self.estimator_, "models_", None)
        if not isinstance(models, list) or not all(
            isinstance(model, Type2FuzzyModel) for model in models
        ):
            raise TypeError(
                "The estimator must expose its fitted type-2 fuzzy models as "
                "`models_` (a list of Type2FuzzyModel), as Type2FuzzyRegressor "
                f"does; got {type(self.estimator_).__name__}."
            )
        n_outputs = 1 if y.ndim == 1 else y.shape[1]
        n_inputs = models[0].centers.shape[1] - 1
        if len(models) != n_outputs or n_inputs != X.shape[1]:
            raise ValueError(
                f"The primitive has {len(models)} output model(s) on {n_inputs} "
                f"input(s), but the data have {n_outputs} output(s) and {X.shape[1]} "
                "input(s)."
            )
        self.n_outputs_ = n_outputs
        self._single_output = y.ndim == 1

    def _prepare(self, X):
        """What :meth:`modulate` needs of the learned models, computed once."""
        inputs = reference_inputs(X)
        self._references = [
            modulation_reference(model, inputs) for model in self.estimator_.models_
        ]
        self._input_range = np.stack([X.min(axis=0), X.max(axis=0)])
        n_inputs = X.shape[1]
        self._centre_spacing = np.array(
            [
                centre_spacing(model.centers[:, :n_inputs])
                for model in self.estimator_.models_
            ]
        )

    def _thresholds(self):
        """``ζ`` of every output model (read at each modulation, like via_coef)."""
        if isinstance(self.threshold, str):  # "auto"
            return AUTO_THRESHOLD_FRACTION * self._centre_spacing
        thresholds = np.asarray(self.threshold, dtype=float).ravel()
        if thresholds.size == 1:
            thresholds = np.repeat(thresholds, self.n_outputs_)
        if (
            np.ndim(self.threshold) > 1
            or thresholds.size != self.n_outputs_
            or not np.all(thresholds >= 0)
        ):
            raise ValueError(
                "threshold must be 'auto', a non-negative float or one non-negative "
                f"float per output ({self.n_outputs_}), got {self.threshold!r}."
            )
        return thresholds

    def _constraint_rows(self, n_via):
        """Constraint rows per output: {output: [(via positions, C, d), ...]}."""
        rows = {}
        for constraint in self.via_constraints or []:
            if not hasattr(constraint, "rows"):
                raise TypeError(
                    "via_constraints must be OutputBounds, SlopeBounds or "
                    f"LinearConstraint objects, got {type(constraint).__name__}."
                )
            output = int(constraint.output)
            if not 0 <= output < self.n_outputs_:
                raise ValueError(
                    f"A via constraint names output {output}, but there are "
                    f"{self.n_outputs_} output(s)."
                )
            positions, C, d, _ = constraint.rows(
                self.n_features_in_, n_via, self._input_range
            )
            rows.setdefault(output, []).append((positions, C, d))
        return rows

    def _apply(self, via_inputs, via_outputs):
        """Modulate every output model of the primitive (Algorithm 2, steps 1-3)."""
        learned = self.estimator_.models_
        n_via = via_inputs.shape[0]
        constraint_rows = self._constraint_rows(n_via) if n_via else {}
        shape = (self.n_outputs_, n_via)
        via_rules = np.full(shape, -1)
        nearest_rules_ = np.full(shape, -1)
        replaced = np.full(shape, -1)
        thresholds = self._thresholds()
        models = []
        for r, model in enumerate(learned):
            fixed = np.flatnonzero(~np.isnan(via_outputs[:, r]))
            if fixed.size == 0:
                models.append(model)
                continue
            inputs, values, position = distinct_via_points(
                via_inputs[fixed],
                via_outputs[fixed, r],
                f"output {r}",
                self._references[r].tolerance,
            )
            rows = _rows_at(constraint_rows.get(r, []), fixed, position)
            modulated, nearest, replace = modulate_model(
                model,
                inputs,
                values,
                threshold=thresholds[r],
                via_coef=self.via_coef,
                reference=self._references[r],
                constraint_rows=rows,
                solver_options=self.solver_options,
                describe=f"output {r}",
            )
            first_via_rule = modulated.n_rules - len(values)
            via_rules[r, fixed] = first_via_rule + position
            nearest_rules_[r, fixed] = nearest[position]
            replaced[r, fixed] = np.where(replace, nearest, -1)[position]
            models.append(modulated)
        self.models_ = models
        self._stack = ModelStack(models)
        self.threshold_ = thresholds
        self.via_inputs_ = via_inputs
        self.via_outputs_ = via_outputs
        self.via_rules_ = via_rules
        self.nearest_rules_ = nearest_rules_
        self.replaced_rules_ = replaced

    def modulate(self, via_inputs, via_outputs):
        """Apply new via-points to the learned models, without refitting.

        The via-points replace those of this modulator (pass the concatenation to
        keep both). The primitive is shared, not refitted or copied; only the small
        per-output model arrays are new. This modulator is not changed. The
        current ``threshold``, ``via_coef`` and ``via_constraints`` apply.

        Parameters
        ----------
        via_inputs : array-like of shape (n_via, n_features)
            Inputs of the via-points, finite.
        via_outputs : array-like of shape (n_via, n_outputs)
            Outputs of the via-points; NaN leaves an output free.

        Returns
        -------
        modulated : TrajectoryModulator
            A new fitted modulator whose ``via_inputs`` and ``via_outputs``
            parameters are the given via-points (so that ``clone`` and ``fit``
            reproduce it).

        Raises
        ------
        NotFittedError
            If this modulator is not fitted.
        ValueError
            If a shape disagrees with the training data, an input is not finite, or
            two via-points have the same input and different values.
        """
        check_is_fitted(self)
        inputs, outputs = check_via_points(
            via_inputs, via_outputs, self.n_features_in_, self.n_outputs_
        )
        modulated = object.__new__(type(self))
        modulated.__dict__.update(self.__dict__)
        modulated.via_inputs = via_inputs
        modulated.via_outputs = via_outputs
        modulated._apply(inputs, outputs)
        return modulated

    def predict(self, X, return_std=False):
        """The modulated trajectory at inputs ``X``, Eqs. (15)-(18) of [1].

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        return_std : bool, default=False
            Also return the band of Eq. (19) of the modulated models (zero at each
            via-point for the outputs it fixes).

        Returns
        -------
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            1-D when ``y`` was 1-D at fit.
        std : ndarray of the same shape, only if ``return_std``
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return _predict_models(
            self.models_, X, return_std, self._single_output, self._stack
        )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags


def _rows_at(rows, fixed, position):
    """Constraint rows re-indexed from via-point rows to distinct fixed via-points."""
    if not rows:
        return None
    # Row i of via_inputs is fixed[k] and became distinct via-point position[k].
    lookup = dict(zip(fixed.tolist(), position.tolist(), strict=True))
    mapped = []
    for positions, C, d in rows:
        targets = sorted({lookup[i] for i in positions.tolist() if i in lookup})
        if targets:
            mapped.append((np.array(targets, dtype=int), C, d))
    return mapped or None


def _final_modulator(estimator, X):
    """The modulator at the end of ``estimator`` and ``X`` transformed up to it."""
    if hasattr(estimator, "steps"):
        X = estimator[:-1].transform(X)
        estimator = estimator[-1]
    if not isinstance(estimator, TrajectoryModulator):
        raise TypeError(
            "modulation_error_scorer needs a TrajectoryModulator (or a Pipeline "
            f"ending in one), got {type(estimator).__name__}."
        )
    return estimator, X


def modulation_error_scorer(estimator, X, y=None):
    """Minus Em between the modulated and the learned trajectory at ``X``.

    ``-(1/K) Σ_k ‖oξ(k) - mξ(k)‖`` with ``oξ`` the prediction of the fitted primitive
    (``estimator_``) and ``mξ`` the modulator's (section 10 of [1]): greater is
    better, so :class:`~sklearn.model_selection.GridSearchCV` with this scorer finds
    the settings that modulate through the via-points with the least change to the
    learned trajectory. ``y`` is not used (the via-points are met by construction).

    Parameters
    ----------
    estimator : TrajectoryModulator or Pipeline ending in one
        Fitted.
    X : array-like of shape (n_samples, n_features)
        Inputs at which both trajectories are compared.
    y : ignored

    Returns
    -------
    score : float
        ``-Em``, at most 0.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.primitives import (
    ...     TrajectoryModulator, modulation_error_scorer)
    >>> t = np.linspace(0, 1, 50)[:, None]
    >>> t2fmp = Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0)
    >>> modulator = TrajectoryModulator(t2fmp, via_inputs=[[0.5]],
    ...                                 via_outputs=[[2.0]])
    >>> score = modulation_error_scorer(modulator.fit(t, np.sin(3 * t[:, 0])), t)
    >>> bool(score < 0)
    True
    """
    modulator, X = _final_modulator(estimator, X)
    original = modulator.estimator_.predict(X)
    return -modulation_error(original, modulator.predict(X))
