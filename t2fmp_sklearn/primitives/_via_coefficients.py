"""Eq. (22) of Algorithm 2: the coefficients of the modulated models.

Eq. (22) is under-determined (EQUATIONS.md, 11.2). The solutions (``via_coef``,
:data:`~t2fmp_sklearn.primitives.VIA_COEF`):

- ``"smooth"`` (default): the antecedents stay as learned and every rule's
  coefficients change, by the least squares of :mod:`._reference` — the squared
  divergence from the learned trajectory on the reference inputs plus
  ``smoothing`` times the squared change of its second derivative (times ``w²``)
  — under the equality constraints that the output meets every via-point. The
  adaptation spreads over the rules' ranges of influence, as KMP's over its
  kernel, and the model stays as smooth as the learned one. The matrix of the
  least squares depends on the learned model alone, so it is inverted once; a
  modulation evaluates the memberships at the via inputs and solves a system of
  the size of the number of via-points (the Schur complement of the equalities).
  When the via-points are closer together than the learned rules resolve (the
  rules would swing more than 1.5 times the largest via-point offset, or the
  equalities are singular), the via-points of that output get crisp rules of
  their own, Eqs. (20)-(21), solved as ``"global"``.
- ``"global"``, ``"min_divergence"``, ``"tangent"``, ``"nearest"``,
  ``"min_norm"``: a crisp rule per via-point, :mod:`._via_rules`.
"""

import numpy as np

from ..fuzzy import RuleSet, via_conditioning
from ._reference import (
    anchor_diagonal,
    centred_to_data,
    design_rows,
    modulation_reference,
    solve,
    standardised,
    weights_and_outputs,
)
from ._rule_base import nearest_rules
from ._via_rules import with_via_rules

#: Default ``smoothing`` of ``via_coef="smooth"`` (measured in
#: ``benchmarks/results/modulation.md``).
DEFAULT_SMOOTHING = 0.1

# "smooth" keeps the learned rules unless they would swing more than this many
# times the largest via-point offset (via-points closer together than the rules
# resolve); the via-points then get crisp rules of their own.
_MAX_SWING = 1.5
# Residual of the via-point equalities, relative to the largest offset, above
# which the solution on the learned rules is not taken (a singular system).
_EXACT_RTOL = 1e-9


def _learned_inverse(reference, smoothing, cache):
    """``G⁻¹`` of the learned rules' least squares for ``smoothing``: (R, K, K).

    ``G = BᵀB / n + λ CᵀC / n + diag(ε)`` (a unit diagonal on the padding); kept in
    ``cache`` (a dict) for the last ``smoothing`` used.
    """
    key = float(smoothing)
    if cache is not None and key in cache:
        return cache[key]
    gram = reference.grams[:, 0] + smoothing * reference.grams[:, 1]
    n_models, K, _ = gram.shape
    anchor = anchor_diagonal(reference, np.arange(n_models), K)
    gram[:, np.arange(K), np.arange(K)] += np.where(reference.real, anchor, 1.0)
    inverse = np.linalg.inv(gram)
    if cache is not None:
        cache.clear()
        cache[key] = inverse
    return inverse


def _changes_of_learned_rules(
    models, via_sets, reference, learned, smoothing, cache=None
):
    """``"smooth"``: coefficient changes of the learned rules through the via-points.

    ``min ½ Δᵀ G Δ`` s.t. ``A Δ = ξ̂ - ξ(ŝ)`` (``A`` the design rows at the via
    inputs) is ``Δ = G⁻¹ Aᵀ S⁻¹ (ξ̂ - ξ(ŝ))`` with ``S = A G⁻¹ Aᵀ``, batched over
    the outputs (padded to the largest via set).

    Returns
    -------
    changes : dict
        ``{output: ndarray (n_rules, n_inputs + 1)}`` in data units, for the
        outputs whose via-points the learned rules meet without swinging beyond
        them; the others are left out.
    memberships : dict
        ``{output: ndarray (n_rules, n_via)}``: the type-1 memberships of Eq.
        (15) at each output's via inputs (the band's conditioning).
    """
    fixed = [r for r, via in enumerate(via_sets) if via is not None]
    all_via = np.concatenate([via_sets[r][0] for r in fixed])
    mu, weights, outputs = weights_and_outputs(learned, all_via)
    counts = np.array([len(via_sets[r][1]) for r in fixed])
    V = counts.max()
    # Row of each output's k-th via-point among all via inputs (padded).
    index = (np.cumsum(counts) - counts)[:, None] + np.arange(V)
    mask = np.arange(V) < counts[:, None]
    padded = not mask.all()
    if padded:
        index = np.where(mask, index, 0)
    rows = design_rows(
        weights[fixed],
        standardised(reference, all_via),
        reference.centres[fixed],
        reference.real[fixed],
    )
    A = rows[np.arange(len(fixed))[:, None], index]  # (F, V, K)
    values = np.concatenate([via_sets[r][1] for r in fixed])
    target = values[index] - outputs[np.array(fixed)[:, None], index]
    if padded:
        A *= mask[..., None]
        target = np.where(mask, target, 0.0)
    inverse = _learned_inverse(reference, smoothing, cache)
    solved = inverse[fixed] @ A.transpose(0, 2, 1)  # G⁻¹ Aᵀ: (F, K, V)
    schur = A @ solved
    if padded:  # padded rows: a unit block, a zero multiplier
        schur += np.eye(V) * ~mask[:, None, :]
    delta = solved @ solve(schur, target[..., None])  # (F, K, 1)
    # Taken where the via-points are met and the rules do not swing beyond them.
    offset = np.max(np.abs(target), axis=1)
    scale = np.where(offset > 0.0, offset, 1.0)
    missed = np.max(np.abs((A @ delta)[..., 0] - target), axis=1)
    swing = np.max(np.abs(reference.design[fixed] @ delta), axis=(1, 2))
    good = (missed <= _EXACT_RTOL * scale) & (swing <= _MAX_SWING * scale)
    n_inputs = reference.mean.size
    changes, memberships = {}, {}
    for k, r in enumerate(fixed):
        if good[k]:
            n_rules = models[r].n_rules
            change = delta[k, :, 0].reshape(-1, n_inputs + 1)[:n_rules]
            changes[r] = centred_to_data(
                change, models[r].centers[:, :n_inputs], reference.scale
            )
            memberships[r] = mu[r, :n_rules][:, index[k, : counts[k]]]
    return changes, memberships


def _band_conditioning(model, memberships):
    """``M`` of the band of ``model`` conditioned on its via-points, from the
    memberships there (n_rules, n_via); None where the model has no calibrated
    band (Eq. (19) as printed)."""
    if model.band_coef is None:
        return None
    return via_conditioning(memberships)


def modulate_models(
    learned,
    via_sets,
    *,
    thresholds,
    reference,
    via_coef="smooth",
    via_width=1.0,
    smoothing=DEFAULT_SMOOTHING,
    constraint_rows=None,
    solver_options=None,
    cache=None,
):
    """Algorithm 2 of [1] for every output model of a primitive at once.

    Parameters
    ----------
    learned : RuleSet
        The learned model of each output.
    via_sets : list of (ndarray, ndarray) or None
        Per output, the distinct via-point inputs (n_via, n_inputs) and values
        (n_via,) that fix it; None for a free output.
    thresholds : ndarray of shape (n_models,)
        ``ζ`` of Eq. (21) per output.
    reference : ModulationReference
        Of the learned models (:func:`modulation_reference`).
    via_coef : str, default="smooth"
        One of :data:`VIA_COEF`.
    via_width : float, default=1.0
        Range of influence of a via rule relative to its nearest learned rule.
    smoothing : float, default=0.1
        Weight of the change of the second derivative (``"smooth"``).
    constraint_rows : dict or None, default=None
        ``{output: [(via positions, C, d), ...]}``: rows ``C a >= d`` on the data-unit
        coefficients of the via rules at those positions of ``via_sets[output]``
        (crisp via rules, also with ``"smooth"``).
    solver_options : dict, default=None
        Keyword arguments of ``cvxpy.Problem.solve``.
    cache : dict, default=None
        Keeps the inverse of the learned rules' least-squares matrix between
        calls for the same learned models (``"smooth"``).

    Returns
    -------
    modulated : RuleSet
        The model of each output (the learned object itself where free).
    structure : list of (ndarray, ndarray) or None
        Per output whose via-points have rules of their own (appended last, in the
        order of ``via_sets``), the nearest rule of each via-point (Eq. (20)) and
        whether it was replaced (Eq. (21)); None for the other outputs.
    """
    models = learned.models
    if all(via is None for via in via_sets):
        return learned, [None] * len(models)
    options = {
        "thresholds": thresholds,
        "via_coef": via_coef,
        "via_width": via_width,
        "constraint_rows": constraint_rows,
        "solver_options": solver_options,
    }
    if via_coef != "smooth" or constraint_rows:
        if via_coef == "smooth":
            options["via_coef"] = "global"
        return with_via_rules(models, via_sets, options, reference, learned)
    changes, memberships = _changes_of_learned_rules(
        models, via_sets, reference, learned, smoothing, cache
    )
    modulated = list(models)
    for r, change in changes.items():
        model = models[r]
        modulated[r] = model._replace(
            lower_coef=model.lower_coef + change,
            upper_coef=model.upper_coef + change,
            band_conditioning=_band_conditioning(model, memberships[r]),
        )
    rest = [None if r in changes else via for r, via in enumerate(via_sets)]
    if all(via is None for via in rest):
        return learned.with_coefficients(modulated), [None] * len(models)
    # Via-points closer together than the learned rules resolve: Eqs. (20)-(21)
    # give them crisp rules of their own, as "global".
    options["via_coef"] = "global"
    return with_via_rules(modulated, rest, options, reference, learned)


def modulate_model(
    model,
    via_inputs,
    via_values,
    *,
    threshold,
    via_coef="smooth",
    via_width=1.0,
    smoothing=DEFAULT_SMOOTHING,
    reference=None,
    constraint_rows=None,
    solver_options=None,
):
    """Modulate one learned output model through via-points, Algorithm 2 of [1].

    ``via_coef="smooth"`` changes the coefficients of the learned rules by
    constrained least squares (see the module notes); the others follow
    Eqs. (20)-(21) and Step 2 (a crisp rule per via-point) and Eq. (22). The
    model output meets every via-point to rounding.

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
    via_coef : {"smooth", "global", "min_divergence", "tangent", "nearest", \
            "min_norm"}, default="smooth"
        The solution of Eq. (22).
    via_width : float, default=1.0
        Range of influence of a via rule relative to its nearest learned rule
        (1: Step 2 of Algorithm 2).
    smoothing : float, default=0.1
        Weight of the change of the second derivative (``"smooth"``).
    reference : ModulationReference, default=None
        Of this model alone (:func:`modulation_reference` of ``[model]``); None
        builds one on the centres' and the via-points' inputs.
    constraint_rows : list of (ndarray of int, ndarray, ndarray), default=None
        Linear constraints ``C a >= d`` on the coefficients ``a`` (data units) of
        the rules of the via-points at the given positions (Eq. (22) with
        Eq. (13)); solved with cvxpy and Clarabel.
    solver_options : dict, default=None
        Keyword arguments of ``cvxpy.Problem.solve``.

    Returns
    -------
    modulated : Type2FuzzyModel
        Without rules of their own, the learned rules with new coefficients;
        otherwise the kept rules first, then one rule per via-point.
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
    >>> t = np.linspace(0, 1, 50)[:, None]
    >>> t2fmp = Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0)
    >>> t2fmp = t2fmp.fit(t, np.sin(3 * t[:, 0]))
    >>> from t2fmp_sklearn.fuzzy import predict_model
    >>> from t2fmp_sklearn.primitives import modulate_model
    >>> model, nearest, replace = modulate_model(
    ...     t2fmp.models_[0], np.array([[0.5]]), np.array([2.0]), threshold=0.05)
    >>> predict_model(model, np.array([[0.5]])).round(12)
    array([2.])
    """
    learned = RuleSet([model])
    n_inputs = via_inputs.shape[1]
    if reference is None:
        reference = modulation_reference(
            learned, np.concatenate([model.centers[:, :n_inputs], via_inputs])
        )
    modulated, structure = modulate_models(
        learned,
        [(via_inputs, via_values)],
        thresholds=np.array([threshold]),
        reference=reference,
        via_coef=via_coef,
        via_width=via_width,
        smoothing=smoothing,
        constraint_rows=None if not constraint_rows else {0: constraint_rows},
        solver_options=solver_options,
    )
    if structure[0] is None:  # the learned rules: none replaced
        nearest = nearest_rules(via_inputs, model.centers[:, :n_inputs])[0]
        return modulated[0], nearest, np.zeros(len(nearest), dtype=bool)
    return modulated[0], *structure[0]
