"""Identification of one output model of the T2FMP, Algorithm 1.

The steps, for the model of output ``r``:

1. G-K clustering of ``d_r(k) = [s(k); ξ_r(k)]`` (Eqs. (4)-(7));
2. membership spreads ``Δμ_l`` from the aligned demonstrations (Eq. (8));
3. output spreads ``Δξ(k)`` (Eq. (10)) and the lower/upper data of Eq. (11);
4. consequents by weighted least squares (Eq. (12)), or under linear constraints
   (Eqs. (13)-(14), cvxpy + Clarabel).

Every step runs on standardised data (:mod:`~t2fmp_sklearn.fuzzy._units`), the
model being then stated in the units of the data by an exact map.
"""

import warnings
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ._consequents import (
    cholesky_objective,
    global_consequents,
    global_design,
    local_consequents,
)
from ._constraints import _opposite_pairs, reduce_rows, solve_constrained_lsq
from ._model import (
    Type2FuzzyModel,
    antecedent_norms,
    membership_softening,
    membership_spread,
    output_spread,
    type2_weights,
)
from ._units import input_transform


def demonstration_alignment(X, groups):
    """Alignment labels for Eq. (8): the position of each sample in its demonstration.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
        Inputs. Within a demonstration the samples are ordered by their inputs
        (by the first input, the time, then by the next ones), so that the rows
        may come in any order.
    groups : array-like of shape (n_samples,) or None
        Demonstration of each sample. Demonstrations of different lengths
        correspond by normalised phase (:func:`phase_correspondence`). Without
        groups, samples with identical inputs are taken as aligned (the points of
        different demonstrations at the same time stamp).

    Returns
    -------
    alignment : ndarray of shape (n_samples,) of int

    Warns
    -----
    UserWarning
        Without groups, when no input repeats (``Δμ`` is then 0); with groups,
        when a demonstration repeats a value of its first input, so that its
        order along the trajectory is ambiguous.
    """
    alignment, notes = aligned_positions(X, groups)
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)
    return alignment


def aligned_positions(X, groups):
    """:func:`demonstration_alignment`, returning its warnings as messages.

    Returns
    -------
    alignment : ndarray of shape (n_samples,) of int
    notes : list of str
        The warnings to give (the caller chooses where they point).
    """
    if groups is None:
        alignment = np.unique(X, axis=0, return_inverse=True)[1].ravel()
        notes = []
        if np.bincount(alignment).max() < 2:
            notes.append(
                "membership_spread='auto' without groups aligns samples with "
                "identical inputs, and no input repeats: the membership spread is 0 "
                "(type-1 memberships). Pass groups=... to fit."
            )
        return alignment, notes
    _, inverse, counts = np.unique(groups, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    # Rank of each sample within its group, in the order of its inputs.
    order = np.lexsort((*X.T[::-1], inverse))
    repeats = (np.diff(X[order, 0]) == 0) & (np.diff(inverse[order]) == 0)
    notes = []
    if np.any(repeats):
        notes.append(
            "A demonstration repeats a value of its first input (the time): Eq. (8) "
            "aligns its samples in the order of the other inputs, which may not be "
            "their order along the trajectory."
        )
    rank = np.empty(len(inverse), dtype=int)
    rank[order] = np.arange(len(inverse)) - np.repeat(
        np.cumsum(counts) - counts, counts
    )
    return phase_correspondence(rank, counts[inverse]), notes


def phase_correspondence(rank, length):
    """Eq. (8) labels of demonstrations of any lengths, by normalised phase.

    Sample ``k`` of a demonstration of ``N_h`` samples has the phase
    ``k / (N_h - 1)``. The ``N = min_h N_h`` points of Eq. (8) are the phases
    ``n / (N - 1)``, and point ``n`` of demonstration ``h`` is its sample nearest
    in phase, ``round(n (N_h - 1) / (N - 1))``: distinct samples, since
    ``N_h >= N``. The other samples take a label of their own (Eq. (8) skips
    them). For demonstrations of equal length the labels are the ranks.

    Parameters
    ----------
    rank : ndarray of shape (n_samples,) of int
        Position ``k`` of each sample in its demonstration, 0 to ``N_h - 1``.
    length : ndarray of shape (n_samples,) of int
        Length ``N_h`` of each sample's demonstration.

    Returns
    -------
    alignment : ndarray of shape (n_samples,) of int
        In 0..N-1 for the corresponding samples, at least N for the others.
    """
    n_points = int(length.min())
    span = np.maximum(length - 1, 1)
    # The point of Eq. (8) nearest in phase, and whether this sample is the one
    # its demonstration gives to that point.
    point = np.rint(rank * (n_points - 1) / span).astype(int)
    chosen = np.rint(point * span / max(n_points - 1, 1)).astype(int) == rank
    unmatched = n_points + np.arange(rank.size)
    return np.where(chosen, point, unmatched)


def canonical_order(X, Y, groups=None, sample_weight=None):
    """A row order that depends on the data only, not on how the rows came.

    Rows sorted by demonstration (in the sorted order of the labels of
    ``groups``), then by their inputs (the first input, then the next ones), their
    outputs and weights. Demonstrations stacked one after the other in time order,
    as the loaders and generators give them, are already in this order.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
    Y : ndarray of shape (n_samples, n_outputs)
    groups : ndarray of shape (n_samples,), default=None
    sample_weight : ndarray of shape (n_samples,), default=None

    Returns
    -------
    order : ndarray of shape (n_samples,) of int
    """
    keys = [] if sample_weight is None else [sample_weight]
    keys += [*Y.T[::-1], *X.T[::-1]]
    if groups is not None:
        keys.append(np.unique(groups, return_inverse=True)[1].ravel())
    return np.lexsort(keys)


def constraint_rows(constraints, n_rules, input_range, units):
    """Per-rule rows ``((C_lower, d_lower), (C_upper, d_upper))`` on standardised
    coefficients.

    A constraint states rows ``C a >= d`` on the coefficients ``a`` in the data's
    units; with ``a = σ_r T b + m_r e_0`` (``b`` the coefficients on ``z`` and
    ``w``) they read ``σ_r C T b >= d - m_r C e_0``.

    Parameters
    ----------
    constraints : list of constraint objects
    n_rules : int
    input_range : ndarray of shape (2, n_inputs)
        The training input box, in the data's units.
    units : DataUnits

    Returns
    -------
    per_rule : dict
        Rule index -> rows of its lower and upper coefficient vectors.
    """
    n_inputs = units.x_mean.size
    p = n_inputs + 1
    transform = units.y_scale * input_transform(units.x_mean, units.x_scale)
    empty = (np.empty((0, p)), np.empty(0))
    per_rule = {}
    for constraint in constraints:
        rules, C, d, bound = constraint.rows(n_inputs, n_rules, input_range)
        if C.shape[0] == 0:  # no bound on either side: the rules stay unconstrained
            continue
        C, d = C @ transform, d - units.y_mean * C[:, 0]
        for rule in rules.tolist():
            lower, upper = per_rule.get(rule, (empty, empty))
            if bound in ("lower", "both"):
                lower = (np.vstack([lower[0], C]), np.concatenate([lower[1], d]))
            if bound in ("upper", "both"):
                upper = (np.vstack([upper[0], C]), np.concatenate([upper[1], d]))
            per_rule[rule] = (lower, upper)
    return per_rule


class IdentificationOptions(NamedTuple):
    """The choices of the identification of one output model, Eqs. (8)-(14).

    The parameters of :class:`~t2fmp_sklearn.Type2FuzzyRegressor` of the same
    names (documented there).

    Attributes
    ----------
    membership_spread : "auto" or float
        ``Δμ``: Eq. (8), or one value for every rule.
    output_spread : bool
        Whether the data of Eq. (11) are spread by ``Δξ`` of Eq. (10).
    antecedent : {"marginal", "paper"}
        The input norm ``Â_l`` of Eq. (15).
    interval : {"proportional", "smooth-clip", "clip"}
        The interval memberships of Eqs. (9) and (16).
    softening : float
        ``κ`` of the softened distances of Eq. (15).
    consequent : {"global", "local"}
        The estimation of the coefficients.
    solver_options : dict or None
        Keyword arguments of ``cvxpy.Problem.solve`` (Eqs. (13)-(14)).
    band : {"calibrated", "paper"}
        The band of ``predict(X, return_std=True)``.
    robust_threshold : float or None
        ``c`` of the demonstration weights; None weighs every demonstration alike.
    """

    membership_spread: str | float
    output_spread: bool
    antecedent: str
    interval: str
    softening: float
    consequent: str
    solver_options: dict | None
    band: str = "calibrated"
    robust_threshold: float | None = None


def fit_antecedents(
    Z,
    target,
    clusterer,
    seed,
    *,
    alignment,
    sample_weight,
    options,
    output,
):
    """The antecedents of the type-2 fuzzy model of one output, on standardised data.

    Steps 1-2 of Algorithm 1: the G-K clustering of ``[s; ξ_r]`` (Eqs. (4)-(7)),
    the spreads ``Δμ_l`` (Eq. (8)), the input norms and softenings of Eq. (15).

    Parameters
    ----------
    Z : ndarray of shape (n_samples, n_inputs)
        Standardised inputs.
    target : ndarray of shape (n_samples,)
        Standardised output.
    clusterer : GKClustering
        The configured antecedent clustering (Eqs. (4)-(7)); its ``fuzzifier`` is
        the ``m`` of Eq. (15).
    seed : int
        Seeds the clustering.
    alignment : ndarray of shape (n_samples,) or None
        Labels of Eq. (8) (None for a fixed ``membership_spread``).
    sample_weight : ndarray of shape (n_samples,) or None
    options : IdentificationOptions
    output : int
        The index of the output, named in messages.

    Returns
    -------
    antecedents : Type2FuzzyModel
        In standardised units, with zero coefficients.
    gk : GKResult
        The antecedent clustering (memberships of the training data, iterations,
        convergence).
    """
    n_inputs = Z.shape[1]
    p = n_inputs + 1
    gk = clusterer.partition(
        np.c_[Z, target],
        sample_weight,
        seed,
        subject=f"output {output} of Type2FuzzyRegressor",
        standardised=True,
    )
    n_rules = gk.centers.shape[0]
    memberships = gk.memberships  # (n_samples, n_rules), Eq. (5) on d_r(k)
    if options.membership_spread == "auto":
        spread = membership_spread(memberships, alignment)  # Eq. (8)
    else:
        spread = np.full(n_rules, float(options.membership_spread))
    antecedents = Type2FuzzyModel(
        centers=gk.centers,
        covariances=gk.covariances,
        norm_matrices=gk.norm_matrices,
        input_norms=antecedent_norms(
            gk.covariances, gk.norm_matrices, n_inputs, options.antecedent
        ),
        membership_spread=spread,
        lower_coef=np.zeros((n_rules, p)),
        upper_coef=np.zeros((n_rules, p)),
        pinned=np.zeros(n_rules, dtype=bool),
        fuzzifier=clusterer.fuzzifier,
        interval=options.interval,
        softening=None,
    )
    antecedents = antecedents._replace(
        softening=membership_softening(antecedents, options.softening)
    )
    return antecedents, gk


def fit_consequents(
    model, Z, target, memberships, sample_weight, per_rule, options, *, output
):
    """The consequents of one output model on given antecedents, Eqs. (10)-(14).

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents (clusters, input norms, ``Δμ``) in standardised units.
    Z : ndarray of shape (n_samples, n_inputs)
        Standardised inputs.
    target : ndarray of shape (n_samples,)
        Standardised output.
    memberships : ndarray of shape (n_samples, n_rules)
        Type-1 memberships of the training data ``[s; ξ_r]`` (Eq. (5)).
    sample_weight : ndarray of shape (n_samples,) or None
    per_rule : dict
        Constraint rows of the constrained rules (:func:`constraint_rows`).
    options : IdentificationOptions
        ``output_spread``, ``consequent`` and ``solver_options`` are used.
    output : int
        The index of the output, named in messages.

    Returns
    -------
    lower_coef, upper_coef : ndarray of shape (n_rules, n_inputs + 1)
        On standardised inputs and output.
    """
    n_samples, n_inputs = Z.shape
    xi_spread = (
        output_spread(memberships, model.covariances)  # Eq. (10)
        if options.output_spread
        else np.zeros(n_samples)
    )
    regressors = np.c_[np.ones(n_samples), Z]
    weights = (
        memberships if sample_weight is None else memberships * sample_weight[:, None]
    )
    solver = _Solver(options.solver_options, output)
    if options.consequent == "local":
        return _local_coefficients(
            regressors, weights, target, xi_spread, per_rule, solver
        )
    return _global_coefficients(
        model,
        Z,
        regressors,
        weights,
        target,
        xi_spread,
        sample_weight,
        per_rule,
        solver,
    )


class _Solver(NamedTuple):
    """How the constrained problems of one output are solved and named."""

    options: dict | None  # keyword arguments of cvxpy.Problem.solve
    output: int


def _solve_jointly(problems, rules, p, solver):
    """Solve block-separable rule problems as one; None if infeasible.

    ``problems`` maps rule -> (P, q, C, d). Returns rule -> solution.
    """
    n = len(rules) * p
    P = scipy.linalg.block_diag(*(problems[r][0] for r in rules))
    q = np.concatenate([problems[r][1] for r in rules])
    C_parts, d_parts = [], []
    for position, rule in enumerate(rules):
        C, d = problems[rule][2], problems[rule][3]
        full = np.zeros((C.shape[0], n))
        full[:, position * p : (position + 1) * p] = C
        C_parts.append(full)
        d_parts.append(d)
    x = solve_constrained_lsq(
        P,
        q,
        np.vstack(C_parts),
        np.concatenate(d_parts),
        solver_options=solver.options,
        describe=f"output {solver.output}, rules {list(rules)}",
    )
    if x is None:
        return None
    return {rule: x[i * p : (i + 1) * p] for i, rule in enumerate(rules)}


def _infeasible_rules(problems, rules, solver):
    """The rules whose own constrained problem has no solution."""
    bad = []
    for rule in rules:
        P, q, C, d = problems[rule]
        describe = f"output {solver.output}, rule {rule}"
        if reduce_rows(C, d)[2] or (
            solve_constrained_lsq(
                P, q, C, d, solver_options=solver.options, describe=describe
            )
            is None
        ):
            bad.append(rule)
    return bad


def _solve_rules(problems, rules, p, solver):
    """:func:`_solve_jointly`, raising a ValueError that names the infeasible rules."""
    solution = _solve_jointly(problems, rules, p, solver)
    if solution is None:
        bad = _infeasible_rules(problems, rules, solver)
        raise ValueError(
            f"The constraints of output {solver.output} are infeasible for rule(s) "
            f"{bad} (no local model satisfies them all)."
        )
    return solution


def _feasibility_problems(per_rule, rules, p):
    """``min ‖a‖²`` under every row of both bounds, per rule: whether some single
    local model satisfies all of a rule's constraints."""
    return {r: (np.eye(p), np.zeros(p), *_rule_rows(per_rule, r, p)) for r in rules}


def _check_consistent(per_rule, rules, p, solver):
    """Raise if some rule's lower and upper rows admit no common local model.

    A lower bound above an upper one (``a̲ · [1; s] >= 5`` and ``ā · [1; s] <= 0``)
    would invert the interval of the rule's output: the rows on ``a̲`` and on
    ``ā`` must be satisfiable together, as the centre of ``consequent="global"``
    satisfies them. Only rules whose lower and upper rows differ are solved.
    """
    mixed = [
        r
        for r in rules
        if not all(
            np.array_equal(a, b)
            for a, b in zip(per_rule[r][0], per_rule[r][1], strict=True)
        )
    ]
    if not mixed:
        return
    problems = _feasibility_problems(per_rule, mixed, p)
    if _solve_jointly(problems, mixed, p, solver) is None:
        bad = _infeasible_rules(problems, mixed, solver)
        raise ValueError(
            f"The lower and upper constraints of output {solver.output} contradict "
            f"each other for rule(s) {bad}: no local model satisfies both, so the "
            "interval of the rule's output would be inverted."
        )


def _local_problem(regressors, weights, target):
    """``(P, q)`` of ``½‖W^(1/2)(S a - ξ)‖²`` for one rule."""
    gram = (regressors * weights[:, None]).T @ regressors
    rhs = regressors.T @ (weights * target)
    return cholesky_objective(gram, rhs)


def _local_coefficients(regressors, weights, target, xi_spread, per_rule, solver):
    """Eqs. (11)-(12), or (13)-(14) for the constrained rules (paper's estimation)."""
    p = regressors.shape[1]
    lower = local_consequents(regressors, weights, target - xi_spread)
    upper = local_consequents(regressors, weights, target + xi_spread)
    rules = sorted(per_rule)
    if not rules:
        return lower, upper
    _check_consistent(per_rule, rules, p, solver)
    problems = {}
    for rule in rules:
        (C_lo, d_lo), (C_up, d_up) = per_rule[rule]
        P_lo, q_lo = _local_problem(regressors, weights[:, rule], target - xi_spread)
        P_up, q_up = _local_problem(regressors, weights[:, rule], target + xi_spread)
        # One block per coefficient vector: [a̲_l, ā_l], Eq. (13) and Eq. (14).
        C = np.zeros((C_lo.shape[0] + C_up.shape[0], 2 * p))
        C[: C_lo.shape[0], :p] = C_lo
        C[C_lo.shape[0] :, p:] = C_up
        problems[rule] = (
            scipy.linalg.block_diag(P_lo, P_up),
            np.concatenate([q_lo, q_up]),
            C,
            np.concatenate([d_lo, d_up]),
        )
    solution = _solve_rules(problems, rules, 2 * p, solver)
    for rule, x in solution.items():
        lower[rule], upper[rule] = x[:p], x[p:]
    return lower, upper


def _global_coefficients(
    model, Z, regressors, weights, target, xi_spread, sample_weight, per_rule, solver
):
    """Centres by least squares on the type-reduced output, spreads by Eq. (12).

    Under constraints, a hierarchy of two programs: the centres ``a`` with the
    constraints on ``a`` itself, then the spreads ``δ_l`` of the constrained rules,
    closest to the local estimate of Eq. (12) such that ``a ± δ`` satisfy them
    (``δ = 0`` is feasible once the centres are).
    """
    p = regressors.shape[1]
    delta = local_consequents(regressors, weights, xi_spread)
    _, lower_w, upper_w = type2_weights(model, Z)
    lower_design_t, upper_design_t = global_design(regressors, lower_w, upper_w)
    centre, gram, rhs = global_consequents(
        lower_design_t, upper_design_t, target, delta.ravel(), sample_weight
    )
    centre = centre.reshape(-1, p)
    rules = sorted(per_rule)
    if not rules:
        return centre - delta, centre + delta
    centre = _constrained_centres(gram, rhs, per_rule, rules, centre.shape[0], solver)
    problems = {
        rule: (
            *_local_problem(regressors, weights[:, rule], xi_spread),
            *_spread_rows(per_rule[rule], centre[rule]),
        )
        for rule in rules
    }
    solution = _solve_rules(problems, rules, p, solver)
    for rule, x in solution.items():
        delta[rule] = x
    return centre - delta, centre + delta


def _constrained_centres(gram, rhs, per_rule, rules, n_rules, solver):
    """The centre coefficients of all rules under every row of both bounds."""
    p = per_rule[rules[0]][0][0].shape[1]
    P, q = cholesky_objective(gram, rhs)
    # Rows of the lower and upper coefficient vectors, both asked of the centre.
    C_lo, d_lo = _stack_all(per_rule, n_rules, p, 0)
    C_up, d_up = _stack_all(per_rule, n_rules, p, 1)
    x = solve_constrained_lsq(
        P,
        q,
        np.vstack([C_lo, C_up]),
        np.concatenate([d_lo, d_up]),
        solver_options=solver.options,
        describe=f"output {solver.output} (centres of all rules)",
    )
    if x is None:
        problems = _feasibility_problems(per_rule, rules, p)
        bad = _infeasible_rules(problems, rules, solver)
        raise ValueError(
            f"The constraints of output {solver.output} are infeasible for "
            f"rule(s) {bad} (no local model satisfies them all, or the lower and "
            "upper constraints of a rule contradict each other)."
        )
    return x.reshape(-1, p)


def _spread_rows(rows, centre):
    """Rows on ``δ`` such that ``a - δ`` and ``a + δ`` satisfy a rule's rows.

    ``C_lo (a - δ) >= d_lo`` and ``C_up (a + δ) >= d_up``. The centre ``a`` meets
    its rows only to the solver's tolerance, so each right-hand side is capped at
    zero: ``δ = 0`` stays feasible, and an equality (two opposite rows with no
    room between them) stays an equality ``c δ = 0``.
    """
    (C_lo, d_lo), (C_up, d_up) = rows
    C = np.vstack([-C_lo, C_up])
    d = np.concatenate([d_lo - C_lo @ centre, d_up - C_up @ centre])
    np.minimum(d, 0.0, out=d)
    # The two rows of an equality c x = f have slacks of opposite sign: both zero.
    C_red, d_red, _ = reduce_rows(C, d)
    return C_red, _zero_tight_pairs(C_red, d_red)


def _zero_tight_pairs(C, d):
    """Set both right-hand sides of opposite rows whose slab is nearly empty to 0."""
    if C.shape[0] == 0:
        return d
    row, partner = _opposite_pairs(C)
    width = -(d[row] + d[partner])  # c x in [d_row, -d_partner]
    tight = width <= 1e-6 * (1.0 + np.abs(d[row]) + np.abs(d[partner]))
    d = d.copy()
    d[row[tight]] = d[partner[tight]] = 0.0
    return d


def _rule_rows(per_rule, rule, p):
    """All rows of one rule (lower and upper) on its centre coefficients."""
    (C_lo, d_lo), (C_up, d_up) = per_rule[rule]
    return np.vstack([C_lo, C_up]).reshape(-1, p), np.concatenate([d_lo, d_up])


def _stack_all(per_rule, n_rules, p, which):
    """Rows of every constrained rule on the flattened coefficients of all rules."""
    blocks_C, blocks_d = [], []
    for rule, rows in per_rule.items():
        C, d = rows[which]
        if C.shape[0] == 0:
            continue
        full = np.zeros((C.shape[0], n_rules * p))
        full[:, rule * p : (rule + 1) * p] = C
        blocks_C.append(full)
        blocks_d.append(d)
    if not blocks_C:
        return np.empty((0, n_rules * p)), np.empty(0)
    return np.vstack(blocks_C), np.concatenate(blocks_d)
