"""The least squares of Eq. (22): coordinates, reference inputs, design rows.

Notation (EQUATIONS.md, section 6): ``ω̄_l(s)`` is the mean of the normalised lower
and upper weights of rule ``l`` in Eq. (18); shifting the lower and upper
coefficients of rule ``l`` together by ``Δa_l`` changes the output by
``ω̄_l(s) Δa_l · [1; s]``: with the antecedents fixed, the output is linear in the
coefficients.

Coordinates. Every least-squares problem is posed on standardised inputs
``z = (s - mean) / scale`` (mean and scale of the training inputs) with per-rule
centred local models: the change of rule ``l`` is ``α_l + β_l · (z - z_l)``, ``z_l``
its centre input, ``α_l`` its change there. The variables of an output model are
``x = [α_1, β_1, ..., α_L, β_L]`` (rule-major, ``K = L (I + 1)`` of them, padded to
the largest model of a primitive). No matrix then depends on where the time origin
is or in which units the inputs and outputs are given.

Objective. ``½ xᵀ G x - bᵀ x`` with ``G = (BᵀB + λ CᵀC) / n + diag(ε)``: ``B`` the
output change per variable on ``n`` reference inputs, ``C`` that of the second
derivative (times the squared rule width ``w²``, so that ``λ`` is dimensionless),
and the anchor ``ε (Δα² + w² ‖Δβ‖²)`` per rule, which keeps a rule with almost no
weight on the reference inputs near its starting local model.
"""

from typing import NamedTuple

import numpy as np

from .._fuzzy_math import standardization
from ..fuzzy import RuleSet
from ..fuzzy._consequents import curvature_design
from ..utils import reference_inputs
from ._rule_base import centre_spacing
from ._via_points import same_input_tolerance

# Points of the reference grid over the training range of a single input: at
# least _N_GRID, and _GRID_PER_RULE per rule of the largest model.
_N_GRID = 100
_GRID_PER_RULE = 8
# Weight ε of the anchoring penalty relative to the mean squared divergence.
ANCHOR = 1e-3


class ModulationReference(NamedTuple):
    """What modulating the learned models needs, computed once per fit.

    Attributes
    ----------
    inputs : ndarray of shape (n_reference, n_inputs)
        Reference inputs where the divergence from the learned trajectory is
        measured: for a single input, an evenly spaced grid over the training
        range (100 points, or 8 per rule of the largest model); else up to 100
        distinct training inputs.
    outputs : ndarray of shape (n_reference, n_models)
        The learned outputs there.
    gradients : ndarray of shape (n_reference, n_models, n_inputs)
        Their gradients in the inputs.
    hessians : ndarray of shape (n_reference, n_models, n_inputs, n_inputs) or None
        Their Hessians (several inputs only; one input uses differences on the
        grid).
    mean, scale : ndarray of shape (n_inputs,)
        The standardisation ``z = (s - mean) / scale`` of the training inputs.
    widths : ndarray of shape (n_models,)
        Typical rule width ``w`` of each model in ``z``: the median distance
        between neighbouring centre inputs (1 for a single rule).
    tolerance : float
        Distance under which two inputs are the same.
    uniform : bool
        Whether ``inputs`` is an evenly spaced grid of a single input.
    centres : ndarray of shape (n_models, n_rules_max, n_inputs)
        The learned rules' centre inputs in ``z`` (padded with zeros).
    real : ndarray of shape (n_models, K) of bool
        The variables of real (not padded) rules.
    design : ndarray of shape (n_models, n_reference, K)
        ``B`` of the learned rules.
    grams : ndarray of shape (n_models, 2, K, K)
        ``BᵀB / n`` and ``CᵀC / n`` of the learned rules.
    """

    inputs: np.ndarray
    outputs: np.ndarray
    gradients: np.ndarray
    hessians: np.ndarray | None
    mean: np.ndarray
    scale: np.ndarray
    widths: np.ndarray
    tolerance: float
    uniform: bool
    centres: np.ndarray
    real: np.ndarray
    design: np.ndarray
    grams: np.ndarray


def modulation_reference(rules, X, n_grid=None):
    """Precompute the :class:`ModulationReference` of learned output models.

    Parameters
    ----------
    rules : RuleSet or sequence of Type2FuzzyModel
        The learned models (one per output).
    X : ndarray of shape (n_samples, n_inputs)
        Training inputs (they set the range, the standardisation and, for several
        inputs, the reference inputs).
    n_grid : int, default=None
        Grid points for a single input; None: 100, or 8 per rule of the largest
        model if more.

    Returns
    -------
    reference : ModulationReference
    """
    rules = rules if isinstance(rules, RuleSet) else RuleSet(rules)
    models, stack = rules.models, rules.stack
    mean, scale = standardization(X)
    n_inputs = X.shape[1]
    uniform = bool(n_inputs == 1 and np.ptp(X) > 0.0)
    if n_grid is None:
        n_grid = max(_N_GRID, _GRID_PER_RULE * stack.shape[1]) if uniform else _N_GRID
    inputs = reference_inputs(X, n_grid)
    derivatives = rules.predict_derivatives(inputs, order=1 if uniform else 2)
    widths = np.array(
        [centre_spacing((m.centers[:, :n_inputs] - mean) / scale) for m in models]
    )
    centres = np.zeros(stack.shape + (n_inputs,))
    for r, model in enumerate(models):
        centres[r, : model.n_rules] = (model.centers[:, :n_inputs] - mean) / scale
    n_rules = np.array([model.n_rules for model in models])
    real = rule_mask(n_rules, stack.shape[1], n_inputs + 1)
    reference = ModulationReference(
        inputs=inputs,
        outputs=derivatives[0],
        gradients=derivatives[1],
        hessians=None if uniform else derivatives[2],
        mean=mean,
        scale=scale,
        widths=np.where(widths > 0.0, widths, 1.0),
        tolerance=same_input_tolerance(X),
        uniform=uniform,
        centres=centres,
        real=real,
        design=None,
        grams=None,
    )
    return _with_learned_least_squares(reference, models, rules)


def _with_learned_least_squares(reference, models, rules):
    """The reference with ``B`` and ``BᵀB / n``, ``CᵀC / n`` of the learned rules."""
    inputs = reference.inputs
    _, weights, _ = weights_and_outputs(rules, inputs)
    design = design_rows(
        weights, standardised(reference, inputs), reference.centres, reference.real
    )
    curvature, _ = curvature_rows(
        design,
        np.zeros(design.shape[:2]),
        list(range(len(models))),
        models,
        inputs,
        reference,
        reference.hessians,
        reference.real,
    )
    grams = np.stack(
        [design.transpose(0, 2, 1) @ design, curvature.transpose(0, 2, 1) @ curvature],
        axis=1,
    )
    return reference._replace(design=design, grams=grams / len(inputs))


def standardised(reference, inputs):
    """``z = (s - mean) / scale``."""
    return (inputs - reference.mean) / reference.scale


def rule_mask(n_rules, n_rules_max, p):
    """Variables of the real rules of each model, padded: (n_models, L * p)."""
    real = np.arange(n_rules_max)[None, :] < np.asarray(n_rules)[:, None]
    return np.repeat(real, p, axis=1)


def anchor_diagonal(reference, models, K):
    """``ε (Δα² + w² ‖Δβ‖²)`` of every variable, rule-major: (len(models), K)."""
    p = reference.mean.size + 1
    anchor = np.full((len(models), K // p, p), ANCHOR)
    anchor[:, :, 1:] *= reference.widths[models, None, None] ** 2
    return anchor.reshape(len(models), K)


def weights_and_outputs(rules, points):
    """The memberships of Eq. (15) (n_models, n_rules_max, n_points), ``ω̄`` (the
    same shape: the mean of the lower and upper weights of Eq. (18)) and the
    outputs (n_models, n_points), in one pass of the blend kernel
    (:meth:`~t2fmp_sklearn.fuzzy.RuleSet.weights_and_outputs`)."""
    mu, weights, outputs = rules.weights_and_outputs(points)
    return mu, 0.5 * (weights[0] + weights[1]), outputs.T


def design_rows(weights, z, centres, free):
    """Output change per centred variable ``[α_l, β_l]``: (F, n_points, K).

    ``∂ξ/∂α_l = ω̄_l(s)`` and ``∂ξ/∂β_l = ω̄_l(s) (z - z_l)``; the columns of the
    variables that are not free are zero.

    Parameters
    ----------
    weights : ndarray of shape (F, n_rules_max, n_points)
        ``ω̄``.
    z : ndarray of shape (n_points, n_inputs)
        Standardised inputs.
    centres : ndarray of shape (F, n_rules_max, n_inputs)
        Rule centre inputs in ``z``.
    free : ndarray of shape (F, n_rules_max * (n_inputs + 1)) of bool
    """
    w = weights.transpose(0, 2, 1)  # (F, n, L)
    design = np.empty(w.shape + (z.shape[1] + 1,))
    design[..., 0] = w
    design[..., 1:] = w[..., None] * (z[None, :, None, :] - centres[:, None])
    return design.reshape(w.shape[0], w.shape[1], -1) * free[:, None, :]


def curvature_rows(
    design, residual, outputs, models, grid, reference, learned_hessians, free
):
    """``C`` (change of the second derivative times ``w²``) and its target.

    On the evenly spaced grid of one input, by second differences of the value
    rows ``design``; with several inputs, analytically
    (:func:`~t2fmp_sklearn.fuzzy._consequents.curvature_design`, one output at a
    time),
    against the learned Hessians ``learned_hessians`` (n_grid, n_models, I, I).

    Returns
    -------
    curvature : ndarray of shape (F, n_rows, K)
    target : ndarray of shape (F, n_rows)
        The learned minus the starting second derivatives, times ``w²``.
    """
    widths = reference.widths[outputs]
    if reference.uniform:
        spacing = (grid[1, 0] - grid[0, 0]) / reference.scale[0]
        factor = (widths / spacing) ** 2
        curvature = np.diff(design, 2, axis=1) * factor[:, None, None]
        return curvature, np.diff(residual, 2, axis=1) * factor[:, None]
    parts = [
        _analytic_curvature(models[r], grid, learned_hessians[:, r], reference)
        for r in outputs
    ]
    curvature = np.zeros((len(outputs), len(parts[0][1]), design.shape[2]))
    target = np.zeros((len(outputs), len(parts[0][1])))
    for k, (rows, change) in enumerate(parts):
        curvature[k, :, : rows.shape[1]] = rows * widths[k] ** 2
        target[k] = change * widths[k] ** 2
    return curvature * free[:, None, :], target


def _analytic_curvature(model, grid, learned_hessians, reference):
    """Hessian rows in ``z`` of one output per centred variable, and the change."""
    mean, scale = reference.mean, reference.scale
    lower, upper = curvature_design(model, grid, mean, scale)
    n_inputs = grid.shape[1]
    rows = (lower + upper).reshape(-1, model.n_rules, n_inputs + 1)
    # From [a_0, a_z] (global standardisation) to [α, β] centred at each rule.
    centres_z = (model.centers[:, :n_inputs] - mean) / scale
    rows[:, :, 1:] -= rows[:, :, :1] * centres_z[None]
    base = RuleSet([model]).predict_derivatives(grid, order=2)[2][:, 0]
    change = (learned_hessians - base) * (scale[:, None] * scale[None, :])
    return rows.reshape(len(rows), -1), change.reshape(-1)


def centred_to_data(delta, centres, scale):
    """Changes ``[α, β]`` of centred local models in data units ``[Δa_0, Δa_s]``.

    ``α + β · (z - z_l)`` equals ``(α - (β / scale) · c_l) + (β / scale) · s``.

    Parameters
    ----------
    delta : ndarray of shape (..., n_rules, n_inputs + 1)
    centres : ndarray of shape (..., n_rules, n_inputs)
        Centre inputs ``c_l`` in data units.
    scale : ndarray of shape (n_inputs,)
    """
    slopes = delta[..., 1:] / scale
    data = np.empty_like(delta)
    data[..., 0] = delta[..., 0] - np.einsum("...li,...li->...l", slopes, centres)
    data[..., 1:] = slopes
    return data


def solve(matrix, rhs):
    """``matrix⁻¹ rhs`` (batched), least squares where a matrix is singular."""
    try:
        return np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:
        return np.stack(
            [
                np.linalg.lstsq(m, b, rcond=None)[0]
                for m, b in zip(matrix, rhs, strict=True)
            ]
        )
