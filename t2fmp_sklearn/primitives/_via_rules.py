"""Algorithm 2 with a crisp rule per via-point: Eqs. (20)-(22) of the paper.

Per output: Eqs. (20)-(21) and Step 2 (:mod:`._rule_base`) give the rule base, the
via rules pinned (crisp at their input, the spreads of every rule damped around
it), then Eq. (22): the via rule's local model passes through its via-point, its
slopes chosen by ``via_coef`` (:data:`~t2fmp_sklearn.primitives.VIA_COEF`):

- ``"global"``: its slopes and the kept rules' coefficients minimise the squared
  divergence from the learned trajectory on the reference inputs (the grid
  extended to the via inputs), as one least-squares problem;
- ``"min_divergence"``: the same with the kept rules unchanged;
- closed forms, the kept rules unchanged: ``"tangent"`` (the learned output's
  gradient at ``ŝ``), ``"nearest"`` (the nearest rule's slopes) and ``"min_norm"``
  (the minimum-norm solution of Eq. (22) in standardised inputs).

The least squares (notation and coordinates of :mod:`._reference`) of all outputs
are solved as one padded batch; the variables a solution keeps (the via rules'
intercepts, the kept rules for ``"min_divergence"``, the padding) have zero design
columns, a unit diagonal and a zero right-hand side, so that they solve to 0.
"""

from typing import NamedTuple

import numpy as np

from ..fuzzy._consequents import cholesky_objective
from ..fuzzy._constraints import reduce_rows, solve_constrained_lsq
from ._reference import (
    ANCHOR,
    anchor_diagonal,
    centred_to_data,
    design_rows,
    solve,
    standardised,
    weights_and_outputs,
)
from ._rule_base import insert_via_rules, via_structure

#: The solutions of Eq. (22) that leave the learned rules as they are.
CLOSED_FORMS = ("tangent", "nearest", "min_norm")

# The reference grid reaches via-points beyond the training range at its spacing,
# up to this many times its points (beyond, the spacing grows).
_MAX_GRID_FACTOR = 4


def _reference_points(reference, via_inputs, learned):
    """The reference inputs, the grid extended to reach the via inputs.

    Returns
    -------
    inputs : ndarray of shape (n_reference, n_inputs)
    outputs : ndarray of shape (n_reference, n_models)
        The learned outputs there.
    """
    inputs = reference.inputs
    if not reference.uniform:
        return inputs, reference.outputs
    low, high = inputs[0, 0], inputs[-1, 0]
    new_low, new_high = min(low, via_inputs.min()), max(high, via_inputs.max())
    if new_low == low and new_high == high:
        return inputs, reference.outputs
    n = len(inputs)
    n_new = int(np.ceil((n - 1) * (new_high - new_low) / (high - low))) + 1
    grid = np.linspace(new_low, new_high, min(n_new, _MAX_GRID_FACTOR * n))[:, None]
    return grid, learned.predict(grid)


def _learned_gradients(reference, via_inputs, learned, exact):
    """The learned output's gradient at the via inputs, (n_via, n_models, n_inputs).

    Analytic when ``exact`` (the ``"tangent"`` solution) or for several inputs;
    else interpolated on the grid (the starting slopes of the least squares,
    which re-estimate them, or the anchor of ``"min_divergence"``).
    """
    if exact or not reference.uniform:
        return learned.predict_derivatives(via_inputs, order=1)[1]
    grid = reference.inputs[:, 0]
    columns = reference.gradients[:, :, 0].T
    return np.stack(
        [np.interp(via_inputs[:, 0], grid, column) for column in columns], axis=1
    )[:, :, None]


class _Output(NamedTuple):
    """The rule base of one modulated output (Eqs. (20)-(21), Step 2)."""

    model: object  # Type2FuzzyModel with the starting coefficients
    inputs: np.ndarray  # distinct via inputs (n_via, I)
    values: np.ndarray  # their values (n_via,)
    rows: np.ndarray  # their rows among all via inputs
    nearest: np.ndarray
    replace: np.ndarray


def _closed_form_slopes(how, model, via, nearest, gradient, reference):
    """Slopes (data units) of the via rules: the closed forms, or the start."""
    if how == "nearest":
        return 0.5 * (model.lower_coef[nearest, 1:] + model.upper_coef[nearest, 1:])
    if how == "min_norm":
        # argmin ‖b‖ s.t. [1, ẑ] b = ξ̂: b = [1, ẑ] ξ̂ / (1 + ‖ẑ‖²), slopes in z.
        inputs, values = via
        z = standardised(reference, inputs)
        slopes_z = z * (values / (1.0 + np.einsum("vi,vi->v", z, z)))[:, None]
        return slopes_z / reference.scale
    return gradient  # "tangent", and the starting slopes of the least squares


def _structures(models, via_sets, thresholds, how, width, reference, gradients):
    """Per output: the modulated rule base with its starting coefficients."""
    structures = []
    for r, (model, via) in enumerate(zip(models, via_sets, strict=True)):
        if via is None:
            structures.append(None)
            continue
        inputs, values, rows = via
        nearest, replace, remove = via_structure(
            model, inputs, thresholds[r], reference.tolerance
        )
        slopes = _closed_form_slopes(
            how, model, (inputs, values), nearest, gradients[rows, r], reference
        )
        # Eq. (22): the local model passes through the via-point.
        coefficients = np.empty((len(values), inputs.shape[1] + 1))
        coefficients[:, 1:] = slopes
        coefficients[:, 0] = values - np.einsum("vi,vi->v", slopes, inputs)
        modulated, _ = insert_via_rules(
            model,
            inputs,
            values,
            nearest,
            replace,
            remove,
            coefficients=coefficients,
            width=width,
        )
        structures.append(_Output(modulated, inputs, values, rows, nearest, replace))
    return structures


def _free_variables(how, n_rules, n_via, n_rules_max, p):
    """Free centred variables of each solution, padded: (n_outputs, L * p).

    Parameters
    ----------
    how : str
        The solution.
    n_rules, n_via : ndarray of shape (n_outputs,) of int
        Rules of each modulated model, of which the last ``n_via`` are via rules.
    n_rules_max, p : int
        Padded number of rules, coefficients per rule.
    """
    rule = np.arange(n_rules_max)[None, :, None]
    column = np.arange(p)[None, None, :]
    real = rule < n_rules[:, None, None]
    via = real & (rule >= (n_rules - n_via)[:, None, None])
    if how == "global":  # the kept rules, and the via rules' slopes (Eq. (22))
        free = (real & ~via) | (via & (column > 0))
    else:  # "min_divergence", and the closed forms under constraints
        free = via & (column > 0)
    return free.reshape(len(n_rules), -1)


class _Batch(NamedTuple):
    """The least squares of the modulated outputs, padded."""

    gram: np.ndarray  # (F, K, K)
    rhs: np.ndarray  # (F, K)
    free: np.ndarray  # (F, K) of bool


def _objectives(structures, fixed, evaluation, reference, how):
    """``½ xᵀ G x - bᵀ x`` of Eq. (22) for every modulated output, batched.

    The divergence from the learned trajectory on the reference inputs and the
    anchor; for the closed forms under constraints, the distance to the closed
    form's slopes alone.
    """
    weights, outputs, learned, points = evaluation
    n_rules_max, p = weights.shape[1], points.shape[1] + 1
    n_rules = np.array([structures[r].model.n_rules for r in fixed])
    n_via = np.array([len(structures[r].rows) for r in fixed])
    free = _free_variables(how, n_rules, n_via, n_rules_max, p)
    K = free.shape[1]
    anchor = anchor_diagonal(reference, fixed, K)
    if how in CLOSED_FORMS:
        gram = np.zeros((len(fixed), K, K))
        gram[:, np.arange(K), np.arange(K)] = np.where(free, anchor / ANCHOR, 1.0)
        return _Batch(gram, np.zeros(free.shape), free)
    centres = np.zeros((len(fixed), n_rules_max, p - 1))
    for k, r in enumerate(fixed):
        centres[k, : n_rules[k]] = structures[r].model.centers[:, : p - 1]
    centres = standardised(reference, centres)
    design = design_rows(weights[fixed], standardised(reference, points), centres, free)
    residual = learned[:, fixed].T - outputs[fixed]
    design_t = design.transpose(0, 2, 1)
    gram = design_t @ design / len(points)
    rhs = (design_t @ residual[..., None])[..., 0] / len(points)
    gram[:, np.arange(K), np.arange(K)] += np.where(free, anchor, 1.0)
    return _Batch(gram, rhs, free)


def _constrained_solution(batch, k, structure, rows, reference, solver_options, r):
    """One output's problem under ``via_constraints``: a QP (cvxpy, Clarabel)."""
    gram, rhs, free = batch.gram[k], batch.rhs[k], batch.free[k]
    model = structure.model
    n_rules, n_via = model.n_rules, len(structure.values)
    p = model.centers.shape[1]
    C_parts, d_parts = [], []
    for positions, C, d in rows:
        for i in positions.tolist():
            rule = n_rules - n_via + i
            # C a >= d on a = a_start + Δa: rows on the rule's centred [α, β].
            full = np.zeros((C.shape[0], free.size))
            full[:, rule * p] = C[:, 0]
            full[:, rule * p + 1 : (rule + 1) * p] = (
                C[:, 1:] - C[:, :1] * model.centers[rule, : p - 1]
            ) / reference.scale
            C_parts.append(full * free)
            d_parts.append(d - C @ model.lower_coef[rule])
    C, d, impossible = reduce_rows(np.vstack(C_parts), np.concatenate(d_parts))
    solution = None
    if not impossible:
        P, q = cholesky_objective(gram, rhs)
        solution = solve_constrained_lsq(
            P, q, C, d, solver_options=solver_options, describe=f"output {r}"
        )
    if solution is None:
        raise ValueError(
            f"The via-point constraints of output {r} are infeasible: no local model "
            "through the via-point satisfies them."
        )
    return solution


def _updated_models(modulated, structures, fixed, x, reference):
    """The modulated models with their solved coefficients."""
    n_inputs = reference.mean.size
    delta = x.reshape(len(fixed), -1, n_inputs + 1)
    for k, r in enumerate(fixed):
        structure = structures[r]
        model = structure.model
        change = centred_to_data(
            delta[k, : model.n_rules], model.centers[:, :n_inputs], reference.scale
        )
        lower = model.lower_coef + change
        upper = model.upper_coef + change
        # Eq. (22) itself for the crisp via rules: met to rounding at ŝ.
        n_via = len(structure.values)
        slopes = lower[-n_via:, 1:]
        lower[-n_via:, 0] = structure.values - np.einsum(
            "vi,vi->v", slopes, structure.inputs
        )
        upper[-n_via:] = lower[-n_via:]
        modulated[r] = model._replace(lower_coef=lower, upper_coef=upper)
    return modulated


def with_via_rules(models, via_sets, options, reference, learned):
    """Algorithm 2 with a crisp rule per via-point, for every output at once.

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        The model of each output to modulate (the learned one, or the learned
        rules with changed coefficients).
    via_sets : list of (ndarray, ndarray) or None
        Per output, distinct via inputs and values; None leaves it as it is.
    options : dict
        ``thresholds``, ``via_coef``, ``via_width``, ``constraint_rows``
        (``{output: [(via positions, C, d), ...]}``), ``solver_options``.
    reference : ModulationReference
    learned : RuleSet
        The learned models (the reference trajectory).

    Returns
    -------
    modulated : RuleSet
    structure : list of (ndarray, ndarray) or None
        Per modulated output, the nearest rule of each via-point (Eq. (20)) and
        whether it was replaced (Eq. (21)).
    """
    how = options["via_coef"]
    constraint_rows = options["constraint_rows"] or {}
    fixed = [r for r, via in enumerate(via_sets) if via is not None]
    all_via = np.concatenate([via_sets[r][0] for r in fixed])
    starts = np.cumsum([0] + [len(via_sets[r][1]) for r in fixed])
    rows = {
        r: np.arange(a, b)
        for r, a, b in zip(fixed, starts[:-1], starts[1:], strict=True)
    }
    gradients = _learned_gradients(reference, all_via, learned, how == "tangent")
    structures = _structures(
        models,
        [None if v is None else (*v, rows[r]) for r, v in enumerate(via_sets)],
        options["thresholds"],
        how,
        options["via_width"],
        reference,
        gradients,
    )
    modulated = [
        m if s is None else s.model for m, s in zip(models, structures, strict=True)
    ]
    rules = learned.with_models(modulated)
    summary = [None if s is None else (s.nearest, s.replace) for s in structures]
    if how in CLOSED_FORMS and not constraint_rows:
        return rules, summary
    grid, outputs = _reference_points(reference, all_via, learned)
    evaluation = (*weights_and_outputs(rules, grid)[1:], outputs, grid)
    batch = _objectives(structures, fixed, evaluation, reference, how)
    x = np.zeros(batch.free.shape)
    plain = [k for k, r in enumerate(fixed) if r not in constraint_rows]
    if plain and how not in CLOSED_FORMS:
        x[plain] = solve(batch.gram[plain], batch.rhs[plain][..., None])[..., 0]
    for k, r in enumerate(fixed):
        if r in constraint_rows:
            x[k] = _constrained_solution(
                batch,
                k,
                structures[r],
                constraint_rows[r],
                reference,
                options["solver_options"],
                r,
            )
    modulated = _updated_models(modulated, structures, fixed, x, reference)
    return rules.with_coefficients(modulated), summary
