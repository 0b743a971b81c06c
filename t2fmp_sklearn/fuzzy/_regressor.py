"""Type2FuzzyRegressor: the T2FMP, one interval type-2 fuzzy model per output.

Identification (Algorithm 1 of [1]) of the model of output ``r``:

1. G-K clustering of ``d_r(k) = [s(k); ξ_r(k)]`` (Eqs. (4)-(7));
2. membership spreads ``Δμ_l`` from the aligned demonstrations (Eq. (8));
3. output spreads ``Δξ(k)`` (Eq. (10)) and the lower/upper data of Eq. (11);
4. consequents by weighted least squares (Eq. (12)), or under linear constraints
   (Eqs. (13)-(14), cvxpy + Clarabel).

Reproduction: Eqs. (15)-(18), and the band of Eq. (19).

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
.. [2] R. Babuška, "Fuzzy Modeling for Control", Kluwer, 1998.
"""

import copy
import warnings
from numbers import Real

import numpy as np
import scipy.linalg
from sklearn.base import BaseEstimator, RegressorMixin, _fit_context
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import (
    _check_sample_weight,
    check_is_fitted,
    validate_data,
)

from .._threads import single_blas_thread
from ..cluster._fuzzy_math import fuzzy_memberships, squared_norm_distances
from ..cluster._gk import (
    GK_PARAMETER_CONSTRAINTS,
    gustafson_kessel,
    standardization,
)
from ._constraints import reduce_rows, solve_constrained_lsq
from ._intervals import INTERVALS
from ._model import (
    ModelStack,
    Type2FuzzyModel,
    antecedent_norms,
    cholesky_objective,
    global_consequents,
    global_design,
    local_consequents,
    membership_softening,
    membership_spread,
    output_spread,
    type2_weights,
)

#: The identification printed in [1]: ``Type2FuzzyRegressor(**PAPER_PARAMETERS)``.
PAPER_PARAMETERS = {
    "antecedent": "paper",
    "interval": "clip",
    "softening": 0.0,
    "consequent": "local",
}


def check_order(order):
    """Validate a derivative order: 0, 1 or 2."""
    if isinstance(order, bool) or order not in (0, 1, 2):
        raise ValueError(f"order must be 0, 1 or 2, got {order!r}.")
    return int(order)


def demonstration_alignment(X, groups):
    """Alignment labels for Eq. (8): the position of each sample in its demonstration.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
        Inputs (used when ``groups`` is None).
    groups : array-like of shape (n_samples,) or None
        Demonstration of each sample, the samples of a demonstration in order. All
        demonstrations must have the same length. Without groups, samples with
        identical inputs are taken as aligned (the points of different
        demonstrations at the same time stamp).

    Returns
    -------
    alignment : ndarray of shape (n_samples,) of int
    """
    if groups is None:
        alignment = np.unique(X, axis=0, return_inverse=True)[1].ravel()
        if np.bincount(alignment).max() < 2:
            warnings.warn(
                "membership_spread='auto' without groups aligns samples with "
                "identical inputs, and no input repeats: the membership spread is 0 "
                "(type-1 memberships). Pass groups=... to fit.",
                UserWarning,
                stacklevel=5,
            )
        return alignment
    _, inverse, counts = np.unique(groups, return_inverse=True, return_counts=True)
    if np.unique(counts).size > 1:
        raise ValueError(
            "membership_spread='auto' needs demonstrations of equal length to align "
            f"them (Eq. (8)); found lengths {sorted(set(counts.tolist()))}. Resample "
            "the demonstrations or set membership_spread to a number."
        )
    # Rank of each sample within its group, in order of appearance.
    order = np.argsort(inverse, kind="stable")
    rank = np.empty(len(inverse), dtype=int)
    rank[order] = np.arange(len(inverse)) - np.repeat(
        np.cumsum(counts) - counts, counts
    )
    return rank


def _input_transform(mean, scale):
    """``T`` with ``a_original = T a_standardised`` for ``a = [a_0, a_1..a_I]``."""
    n_inputs = mean.size
    T = np.zeros((n_inputs + 1, n_inputs + 1))
    T[0, 0] = 1.0
    T[0, 1:] = -mean / scale
    T[1:, 1:] = np.diag(1.0 / scale)
    return T


def _constraint_rows(constraints, n_inputs, n_rules, input_range, transform):
    """Per-rule rows ``(C_lower, d_lower, C_upper, d_upper)`` in standardised units."""
    p = n_inputs + 1
    empty = (np.empty((0, p)), np.empty(0))
    per_rule = {}
    for constraint in constraints:
        rules, C, d, bound = constraint.rows(n_inputs, n_rules, input_range)
        C = C @ transform  # rows on original coefficients, applied to a = T b
        for rule in rules.tolist():
            lower, upper = per_rule.get(rule, (empty, empty))
            if bound in ("lower", "both"):
                lower = (np.vstack([lower[0], C]), np.concatenate([lower[1], d]))
            if bound in ("upper", "both"):
                upper = (np.vstack([upper[0], C]), np.concatenate([upper[1], d]))
            per_rule[rule] = (lower, upper)
    return per_rule


def _solve_rules(problems, rules, p, solver_options, output):
    """Solve block-separable rule problems jointly; name the infeasible rules.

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
    C, d, impossible = reduce_rows(np.vstack(C_parts), np.concatenate(d_parts))
    x = None
    if not impossible:
        x = solve_constrained_lsq(
            P,
            q,
            C,
            d,
            solver_options=solver_options,
            describe=f"output {output}, rules {list(rules)}",
        )
    if x is None:
        bad = [r for r in rules if _infeasible(problems[r], solver_options, output, r)]
        raise ValueError(
            f"The constraints of output {output} are infeasible for rule(s) {bad} "
            "(no local model satisfies them all)."
        )
    return {rule: x[i * p : (i + 1) * p] for i, rule in enumerate(rules)}


def _infeasible(problem, solver_options, output, rule):
    """Whether one rule's constrained problem has no solution."""
    P, q, C, d = problem
    C, d, impossible = reduce_rows(C, d)
    if impossible:
        return True
    describe = f"output {output}, rule {rule}"
    return (
        solve_constrained_lsq(
            P, q, C, d, solver_options=solver_options, describe=describe
        )
        is None
    )


def _local_problem(regressors, weights, target):
    """``(P, q)`` of ``½‖W^(1/2)(S a - ξ)‖²`` for one rule."""
    gram = (regressors * weights[:, None]).T @ regressors
    rhs = regressors.T @ (weights * target)
    return cholesky_objective(gram, rhs)


def _fit_output(X, target, alignment, sample_weight, constraints, params, seed):
    """Identify the type-2 fuzzy model of one output (Algorithm 1, steps 2.x).

    Returns
    -------
    model : Type2FuzzyModel
    gk : GKResult
        The antecedent clustering (iterations, convergence).
    """
    n_samples, n_inputs = X.shape
    p = n_inputs + 1
    gk = gustafson_kessel(
        np.c_[X, target],
        params["n_clusters"],
        fuzzifier=params["fuzzifier"],
        max_iter=params["max_iter"],
        tol=params["tol"],
        init=params["init"],
        n_init=params["n_init"],
        covariance_blend=params["covariance_blend"],
        max_condition=params["max_condition"],
        accelerate=params["accelerate"],
        sample_weight=sample_weight,
        random_state=seed,
    )
    n_rules = gk.centers.shape[0]
    memberships = gk.memberships  # (n_samples, n_rules), Eq. (5) on d_r(k)
    if params["membership_spread"] == "auto":
        spread = membership_spread(memberships, alignment)  # Eq. (8)
    else:
        spread = np.full(n_rules, float(params["membership_spread"]))
    antecedents = Type2FuzzyModel(
        centers=gk.centers,
        covariances=gk.covariances,
        norm_matrices=gk.norm_matrices,
        input_norms=antecedent_norms(
            gk.covariances, gk.norm_matrices, n_inputs, params["antecedent"]
        ),
        membership_spread=spread,
        lower_coef=np.zeros((n_rules, p)),
        upper_coef=np.zeros((n_rules, p)),
        pinned=np.zeros(n_rules, dtype=bool),
        fuzzifier=params["fuzzifier"],
        interval=params["interval"],
        softening=None,
    )
    antecedents = antecedents._replace(
        softening=membership_softening(antecedents, params["softening"])
    )
    model = _fit_consequents(
        antecedents, X, target, memberships, sample_weight, constraints, params
    )
    return model, gk


def _fit_consequents(model, X, target, memberships, sample_weight, constraints, params):
    """The consequents of one output model on given antecedents, Eqs. (10)-(14).

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents (clusters, input norms, ``Δμ``); its coefficients are replaced.
    X : ndarray of shape (n_samples, n_inputs)
    target : ndarray of shape (n_samples,)
    memberships : ndarray of shape (n_samples, n_rules)
        Type-1 memberships of the training data ``[s; ξ_r]`` (Eq. (5)).
    sample_weight : ndarray of shape (n_samples,) or None
    constraints : list of constraint objects
    params : dict
        ``output_spread``, ``consequent``, ``solver_options``, ``output``.

    Returns
    -------
    model : Type2FuzzyModel
    """
    n_samples, n_inputs = X.shape
    p = n_inputs + 1
    xi_spread = (
        output_spread(memberships, model.covariances)  # Eq. (10)
        if params["output_spread"]
        else np.zeros(n_samples)
    )
    # Consequents are estimated on standardised inputs and mapped back.
    mean, scale = standardization(X)
    transform = _input_transform(mean, scale)
    regressors = np.c_[np.ones(n_samples), (X - mean) / scale]
    weights = (
        memberships if sample_weight is None else memberships * sample_weight[:, None]
    )
    per_rule = {}
    if constraints:
        input_range = np.stack([X.min(axis=0), X.max(axis=0)])
        per_rule = _constraint_rows(
            constraints, n_inputs, model.n_rules, input_range, transform
        )
    if params["consequent"] == "local":
        lower, upper = _local_coefficients(
            regressors, weights, target, xi_spread, per_rule, params, p
        )
    else:
        lower, upper = _global_coefficients(
            model,
            X,
            regressors,
            weights,
            target,
            xi_spread,
            sample_weight,
            per_rule,
            params,
            p,
        )
    return model._replace(
        lower_coef=lower @ transform.T, upper_coef=upper @ transform.T
    )


def refit_consequents(estimator, X, y, *, constraints=None, sample_weight=None):
    """A copy of a fitted T2FMP with its consequents re-identified, same antecedents.

    Keeps every output model's clusters, input norms and ``Δμ`` (so rule indices keep
    their meaning) and solves Eqs. (10)-(14) again on ``(X, y)`` with new
    constraints: Step C of the collision avoidance (Algorithm 3), or any other
    re-identification under constraints without re-clustering.

    Parameters
    ----------
    estimator : Type2FuzzyRegressor
        A fitted regressor; it is not modified.
    X : array-like of shape (n_samples, n_features)
        The training inputs.
    y : array-like of shape (n_samples,) or (n_samples, n_outputs)
        The training outputs.
    constraints : list of constraint objects or None, default=None
        Replace the estimator's ``constraints`` for this identification.
    sample_weight : array-like of shape (n_samples,), default=None

    Returns
    -------
    refitted : Type2FuzzyRegressor
        A new fitted estimator (its ``constraints`` parameter is the one used).
    """
    check_is_fitted(estimator)
    X, y = validate_data(
        estimator,
        X,
        y,
        multi_output=True,
        y_numeric=True,
        dtype=np.float64,
        reset=False,
    )
    Y = y.reshape(X.shape[0], -1)
    if Y.shape[1] != estimator.n_outputs_:
        raise ValueError(
            f"y has {Y.shape[1]} output(s); the estimator was fitted on "
            f"{estimator.n_outputs_}."
        )
    if sample_weight is not None:
        sample_weight = _check_sample_weight(sample_weight, X, ensure_non_negative=True)
    refitted = copy.copy(estimator)
    refitted.constraints = constraints
    grouped = refitted._constraints_by_output()
    params = refitted._identification_params()
    models = []
    with single_blas_thread():
        for r, model in enumerate(estimator.models_):
            data = np.c_[X, Y[:, r]]
            distances = squared_norm_distances(data, model.centers, model.norm_matrices)
            memberships = fuzzy_memberships(distances, model.fuzzifier)
            models.append(
                _fit_consequents(
                    model,
                    X,
                    Y[:, r],
                    memberships,
                    sample_weight,
                    grouped.get(r, []),
                    {**params, "output": r},
                )
            )
    refitted.models_ = models
    refitted._stack = ModelStack(models)
    return refitted


def _local_coefficients(regressors, weights, target, xi_spread, per_rule, params, p):
    """Eqs. (11)-(12), or (13)-(14) for the constrained rules (paper's estimation)."""
    lower = local_consequents(regressors, weights, target - xi_spread)
    upper = local_consequents(regressors, weights, target + xi_spread)
    rules = sorted(per_rule)
    if not rules:
        return lower, upper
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
    solution = _solve_rules(
        problems, rules, 2 * p, params["solver_options"], params["output"]
    )
    for rule, x in solution.items():
        lower[rule], upper[rule] = x[:p], x[p:]
    return lower, upper


def _global_coefficients(
    model, X, regressors, weights, target, xi_spread, sample_weight, per_rule, params, p
):
    """Centres by least squares on the type-reduced output, spreads by Eq. (12).

    Under constraints, a hierarchy of two programs: the centres ``a`` with the
    constraints on ``a`` itself, then the spreads ``δ_l`` of the constrained rules,
    closest to the local estimate of Eq. (12) such that ``a ± δ`` satisfy them
    (``δ = 0`` is feasible once the centres are).
    """
    delta = local_consequents(regressors, weights, xi_spread)
    _, lower_w, upper_w = type2_weights(model, X)
    lower_design_t, upper_design_t = global_design(regressors, lower_w, upper_w)
    centre, gram, rhs = global_consequents(
        lower_design_t, upper_design_t, target, delta.ravel(), sample_weight
    )
    centre = centre.reshape(-1, p)
    rules = sorted(per_rule)
    if rules:
        n_rules = centre.shape[0]
        P, q = cholesky_objective(gram, rhs)
        # Rows of the lower and upper coefficient vectors, both asked of the centre.
        C_lo, d_lo = _stack_all(per_rule, n_rules, p, 0)
        C_up, d_up = _stack_all(per_rule, n_rules, p, 1)
        C, d, impossible = reduce_rows(
            np.vstack([C_lo, C_up]), np.concatenate([d_lo, d_up])
        )
        x = None
        if not impossible:
            x = solve_constrained_lsq(
                P,
                q,
                C,
                d,
                solver_options=params["solver_options"],
                describe=f"output {params['output']} (centres of all rules)",
            )
        if x is None:
            problems = {
                r: (np.eye(p), np.zeros(p), *_rule_rows(per_rule, r, p)) for r in rules
            }
            bad = [
                r
                for r in rules
                if _infeasible(
                    problems[r], params["solver_options"], params["output"], r
                )
            ]
            raise ValueError(
                f"The constraints of output {params['output']} are infeasible for "
                f"rule(s) {bad} (no local model satisfies them all)."
            )
        centre = x.reshape(-1, p)
        problems = {}
        for rule in rules:
            (C_lo, d_lo), (C_up, d_up) = per_rule[rule]
            P_s, q_s = _local_problem(regressors, weights[:, rule], xi_spread)
            # a - δ satisfies C_lo, a + δ satisfies C_up: rows on δ.
            C_rule = np.vstack([-C_lo, C_up])
            d_rule = np.concatenate(
                [d_lo - C_lo @ centre[rule], d_up - C_up @ centre[rule]]
            )
            problems[rule] = (P_s, q_s, C_rule, d_rule)
        solution = _solve_rules(
            problems, rules, p, params["solver_options"], params["output"]
        )
        for rule, x in solution.items():
            delta[rule] = x
    return centre - delta, centre + delta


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


class Type2FuzzyRegressor(RegressorMixin, BaseEstimator):
    """Type-2 fuzzy model-based movement primitive (T2FMP).

    One interval type-2 Takagi-Sugeno fuzzy model per output column of ``y``
    (Section II of [1]): rule ``l`` of the model of output ``r`` reads IF ``s`` is
    ``C̃_l`` THEN ``ξ̃_r = [a̲_l · [1; s], ā_l · [1; s]]``, its antecedent from the
    G-K clustering of ``[s; ξ_r]`` (Eqs. (4)-(9)), its consequents from the data
    (Eqs. (10)-(14)); the output is the type reduction of Eq. (18).

    Parameters
    ----------
    n_clusters : int, default=8
        Number of rules ``L`` per output model.
    fuzzifier : float, default=2.0
        ``m > 1`` of the clustering (Eq. (4)) and of the memberships (Eq. (15)).
    membership_spread : "auto" or float, default="auto"
        ``Δμ`` of Eqs. (9) and (16). ``"auto"``: Eq. (8), from the aligned
        demonstrations given as ``groups`` to :meth:`fit` (all of equal length); without
        ``groups``, samples with identical inputs are taken as aligned (the points of
        several demonstrations at the same time stamp), and when no input repeats
        ``Δμ = 0``. A float in [0, 1] sets ``Δμ`` of every rule; ``0.0`` with
        ``output_spread=False`` is the type-1 model.
    output_spread : bool, default=True
        Whether the lower and upper data of Eq. (11) are spread by ``Δξ`` of
        Eq. (10); ``False`` gives equal lower and upper coefficients.
    antecedent : {"marginal", "paper"}, default="marginal"
        The input-space norm ``Â_l`` of Eq. (15). ``"paper"``: ``A_l`` without its
        last row and column, as printed. ``"marginal"``: the G-K norm of each
        cluster's input marginal (see :func:`~t2fmp_sklearn.fuzzy.antecedent_norms`).
    interval : {"proportional", "smooth-clip", "clip"}, default="proportional"
        How the interval memberships of Eqs. (9) and (16) bracket ``μ`` with the
        spread ``Δμ`` (:func:`~t2fmp_sklearn.fuzzy.interval_memberships`).
        ``"proportional"``: ``[(1 - Δμ) μ, μ + Δμ (1 - μ)]``, no clip, as smooth as
        the memberships; ``"smooth-clip"``: Eq. (9) with a C² smooth clip;
        ``"clip"``: Eq. (9) as printed, continuous but with a kink wherever a
        membership crosses ``Δμ`` or ``1 - Δμ`` (a velocity jump of the
        trajectory).
    softening : float, default=3.0
        ``κ >= 0``: the squared input distance of Eq. (15) becomes ``D_l + δ_l``
        with ``δ_l = κ tr(Â_l F_ss,l) / I``, ``κ`` times the mean squared distance
        of the cluster's own inputs from its centre
        (:func:`~t2fmp_sklearn.fuzzy.membership_softening`). ``0.0``: Eq. (15) as
        printed, whose memberships equal one at every centre so that the
        reproduction follows each local line up to its centre and turns sharply
        between centres (RMS acceleration up to 3x GMR's on the letters, see the
        user guide).
    consequent : {"global", "local"}, default="global"
        ``"local"``: Eq. (12), each rule's weighted least squares (the paper).
        ``"global"``: the centre coefficients minimise the squared error of the
        type-reduced output over all rules at once (global learning of Takagi-Sugeno
        consequents, [2]); the lower and upper coefficients are the centres minus and
        plus the spreads of Eqs. (10)-(12).
    constraints : list of constraint objects or None, default=None
        Linear constraints on the local models (:class:`OutputBounds`,
        :class:`SlopeBounds`, :class:`LinearConstraint`), each naming its output.
        Solved as the quadratic programs of Eqs. (13)-(14) with cvxpy and Clarabel.
    solver_options : dict or None, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` for the constrained fits.
    max_iter : int, default=300
        Iteration limit of each G-K clustering.
    tol : float, default=1e-2
        Convergence threshold of the G-K memberships (largest change between two
        iterations). Looser than :class:`~t2fmp_sklearn.GKClustering`'s default, as
        in Babuška's fuzzy identification toolbox: on the letters A and G (real and
        embedded, 8 rules) Et changes by less than 0.1 % between 1e-2 and 1e-4 while
        the iterations fall by a factor of 2 to 4.
    init : {"k-means++", "random"}, default="k-means++"
        G-K initialisation.
    n_init : int, default=1
        G-K runs per output; the lowest objective is kept.
    covariance_blend : float, default=0.0
        G-K covariance regularisation ``γ`` (see :class:`~t2fmp_sklearn.GKClustering`).
    max_condition : float, default=1e15
        G-K condition-number limit ``β``.
    accelerate : bool, default=True
        SQUAREM acceleration of the G-K iteration.
    random_state : int, RandomState instance or None, default=None
        Seeds the clusterings.

    Attributes
    ----------
    models_ : list of Type2FuzzyModel
        The fitted model of each output: centres, covariances and norm matrices of
        the clusters, the input norms ``Â_l``, ``Δμ_l``, and the lower and upper
        coefficient vectors ``[a_0, a_1, ..., a_I]`` of every rule (in the units of
        the data). Wrappers copy and edit these without refitting.
    membership_spread_ : ndarray of shape (n_outputs, n_clusters)
        ``Δμ`` of every rule of every output model.
    n_iter_ : ndarray of shape (n_outputs,)
        G-K iterations of each output model.
    n_outputs_ : int
        Number of output columns.
    n_features_in_ : int
        Number of inputs ``I``.
    feature_names_in_ : ndarray of shape (n_features_in_,)
        Names of the inputs, when ``X`` has string column names.

    See Also
    --------
    t2fmp_sklearn.GKClustering : The antecedent clustering.
    t2fmp_sklearn.baselines.GMRRegressor : Gaussian mixture regression.

    Notes
    -----
    The configuration printed in [1] is :data:`PAPER_PARAMETERS`:
    ``antecedent="paper", interval="clip", softening=0.0, consequent="local"`` (with
    the default ``membership_spread="auto"`` and ``output_spread=True``). The
    defaults differ where measurement showed the paper's choices to cost accuracy
    or smoothness (``benchmarks/results``): the input-block norm of Eq. (15) makes
    clusters on steep segments narrow, per-rule least squares with heavy-tailed
    fuzzy memberships over-smooth the trajectory, the clips of Eq. (9) make its
    velocity jump, and unsoftened memberships make it polygon-like.

    The reproduction is C∞ in the input for the default ``interval`` and a
    fuzzifier ``m <= 2``: the memberships of Eq. (15) contain ``D^(1/(m-1))``,
    twice differentiable at ``D = 0`` only for ``m <= 2`` (with ``softening > 0``
    no learned rule reaches ``D = 0``, but a via-point rule does).
    :meth:`predict_derivatives` gives the velocity and acceleration analytically.

    References
    ----------
    .. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives
       for Imitation Learning", IEEE Transactions on Robotics.
    .. [2] R. Babuška, "Fuzzy Modeling for Control", Kluwer, 1998.

    Examples
    --------
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("A", n_demos=6, random_state=0)
    >>> t2fmp = Type2FuzzyRegressor(n_clusters=8, random_state=0)
    >>> t2fmp.fit(X, y, groups=groups).predict(X[:200]).shape
    (200, 2)
    >>> mean, std = t2fmp.predict(X[:3], return_std=True)
    >>> std.shape
    (3, 2)
    """

    _parameter_constraints: dict = {
        **{k: v for k, v in GK_PARAMETER_CONSTRAINTS.items() if k != "cluster_volume"},
        "init": [StrOptions({"k-means++", "random"})],
        "membership_spread": [
            StrOptions({"auto"}),
            Interval(Real, 0.0, 1.0, closed="both"),
        ],
        "output_spread": ["boolean"],
        "antecedent": [StrOptions({"marginal", "paper"})],
        "interval": [StrOptions(set(INTERVALS))],
        "consequent": [StrOptions({"global", "local"})],
        "softening": [Interval(Real, 0.0, None, closed="left")],
        "constraints": [list, tuple, None],
        "solver_options": [dict, None],
    }

    def __init__(
        self,
        n_clusters=8,
        *,
        fuzzifier=2.0,
        membership_spread="auto",
        output_spread=True,
        antecedent="marginal",
        interval="proportional",
        softening=3.0,
        consequent="global",
        constraints=None,
        solver_options=None,
        max_iter=300,
        tol=1e-2,
        init="k-means++",
        n_init=1,
        covariance_blend=0.0,
        max_condition=1e15,
        accelerate=True,
        random_state=None,
    ):
        self.n_clusters = n_clusters
        self.fuzzifier = fuzzifier
        self.membership_spread = membership_spread
        self.output_spread = output_spread
        self.antecedent = antecedent
        self.interval = interval
        self.softening = softening
        self.consequent = consequent
        self.constraints = constraints
        self.solver_options = solver_options
        self.max_iter = max_iter
        self.tol = tol
        self.init = init
        self.n_init = n_init
        self.covariance_blend = covariance_blend
        self.max_condition = max_condition
        self.accelerate = accelerate
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, groups=None, sample_weight=None):
        """Identify one type-2 fuzzy model per output column (Algorithm 1 of [1]).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs ``s`` (e.g. the time column), demonstrations stacked row by row.
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Outputs ``ξ`` (positions, velocities, ...).
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample (the samples of a demonstration in order),
            used by ``membership_spread="auto"`` (Eq. (8)).
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative weights of the samples in the clustering and the least
            squares.

        Returns
        -------
        self : Type2FuzzyRegressor
            The fitted estimator.
        """
        X, y = validate_data(
            self, X, y, multi_output=True, y_numeric=True, dtype=np.float64
        )
        n_samples = X.shape[0]
        if n_samples < self.n_clusters:
            raise ValueError(
                f"n_samples={n_samples} should be >= n_clusters={self.n_clusters}."
            )
        if sample_weight is not None:
            sample_weight = _check_sample_weight(
                sample_weight, X, ensure_non_negative=True
            )
        Y = y.reshape(n_samples, -1)
        self.n_outputs_ = Y.shape[1]
        self._single_output = y.ndim == 1
        alignment = self._alignment(X, groups)
        constraints = self._constraints_by_output()
        seeds = check_random_state(self.random_state).randint(
            np.iinfo(np.int32).max, size=self.n_outputs_
        )
        params = self._identification_params()
        models, n_iter, converged = [], [], []
        with single_blas_thread():
            for r in range(self.n_outputs_):
                model, gk = _fit_output(
                    X,
                    Y[:, r],
                    alignment,
                    sample_weight,
                    constraints.get(r, []),
                    {**params, "output": r},
                    seeds[r],
                )
                models.append(model)
                n_iter.append(gk.n_iter)
                converged.append(gk.converged)
        if not all(converged):
            warnings.warn(
                f"The G-K clustering of output(s) "
                f"{[r for r, c in enumerate(converged) if not c]} did not converge in "
                f"max_iter={self.max_iter} iterations.",
                ConvergenceWarning,
                stacklevel=2,
            )
        self.models_ = models
        self._stack = ModelStack(models)
        self.membership_spread_ = np.array([m.membership_spread for m in models])
        self.n_iter_ = np.array(n_iter)
        return self

    def _alignment(self, X, groups):
        """Alignment labels of Eq. (8), or None when not needed."""
        if groups is not None:
            groups = np.asarray(groups)
            if groups.shape != (X.shape[0],):
                raise ValueError(
                    f"groups must have shape ({X.shape[0]},) like X, got "
                    f"{groups.shape}."
                )
        if self.membership_spread != "auto":
            return None
        return demonstration_alignment(X, groups)

    def _constraints_by_output(self):
        """The constraints grouped by the output they name."""
        grouped = {}
        for constraint in self.constraints or []:
            if not hasattr(constraint, "rows"):
                raise TypeError(
                    "constraints must be OutputBounds, SlopeBounds or "
                    f"LinearConstraint objects, got {type(constraint).__name__}."
                )
            output = int(constraint.output)
            if not 0 <= output < self.n_outputs_:
                raise ValueError(
                    f"A constraint names output {output}, but y has "
                    f"{self.n_outputs_} output(s)."
                )
            grouped.setdefault(output, []).append(constraint)
        return grouped

    def _identification_params(self):
        names = (
            "n_clusters",
            "fuzzifier",
            "membership_spread",
            "output_spread",
            "antecedent",
            "interval",
            "softening",
            "consequent",
            "solver_options",
            "max_iter",
            "tol",
            "init",
            "n_init",
            "covariance_blend",
            "max_condition",
            "accelerate",
        )
        return {name: getattr(self, name) for name in names}

    def predict(self, X, return_std=False):
        """Reproduce the trajectory at inputs ``X``, Eqs. (15)-(18).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        return_std : bool, default=False
            Also return the standard deviation of each output from Eq. (19) (the
            band around the reproduction).

        Returns
        -------
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            The reproduced outputs (1-D when ``y`` was 1-D at fit).
        std : ndarray of the same shape, only if ``return_std``
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        result = self._current_stack().predict(X, return_std)
        if self._single_output:
            return (result[0][:, 0], result[1][:, 0]) if return_std else result[:, 0]
        return result

    def predict_derivatives(self, X, order=2):
        """The reproduction and its derivatives in the inputs, analytically.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        order : {0, 1, 2}, default=2
            Highest derivative order.

        Returns
        -------
        derivatives : list of ndarray
            ``[Y, dY, d2Y]`` up to ``order``: ``Y`` of shape (n_samples, n_outputs),
            ``dY[n, r, i] = ∂ξ_r/∂s_i`` of shape (n_samples, n_outputs, n_features)
            and ``d2Y[n, r, i, j] = ∂²ξ_r/∂s_i∂s_j`` of shape (n_samples, n_outputs,
            n_features, n_features) (velocity and acceleration references for a
            time input). Always 2-D in the outputs, also when ``y`` was 1-D.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return self._current_stack().predict_derivatives(X, check_order(order))

    def _current_stack(self):
        """The packed models (rebuilt if ``models_`` was replaced since fit)."""
        stack = self._stack
        if not stack.is_for(self.models_):
            stack = ModelStack(self.models_)
        return stack

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags
