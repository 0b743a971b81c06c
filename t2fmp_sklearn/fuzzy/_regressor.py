"""Type2FuzzyRegressor: the T2FMP, one interval type-2 fuzzy model per output.

The estimator validates, orders and standardises the data, then identifies the
model of every output by Algorithm 1 (the steps are in
:mod:`~t2fmp_sklearn.fuzzy._identification`) and reproduces them by Eqs. (15)-(19)
(:class:`~t2fmp_sklearn.fuzzy.RuleSet`). :func:`refit_consequents` identifies the
consequents again on fixed antecedents.
"""

import warnings
from numbers import Integral, Real

import numpy as np
from sklearn.base import clone
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from .._fuzzy_math import fuzzy_memberships, squared_norm_distances
from ..alignment import align_demonstrations
from ..cluster import GKClustering
from ..utils import (
    Interval,
    StrOptions,
    _check_sample_weight,
    _fit_context,
    check_clustering_samples,
    check_groups,
    check_order,  # noqa: F401  (imported from here by the baselines)
    constraint_output,
    single_blas_thread,
)
from ._calibration import (
    ConsequentProblem,
    demonstration_starts,
    identify_consequents,
    warn_discarded,
)
from ._identification import (
    IdentificationOptions,
    aligned_positions,
    canonical_order,
    constraint_rows,
    fit_antecedents,
    fit_consequents,
)
from ._intervals import INTERVALS
from ._rules import RuleBasedRegressor, RuleSet
from ._units import (
    coefficients_to_data_units,
    data_units,
    to_data_units,
    to_standard_units,
)

#: The identification printed in the paper: ``Type2FuzzyRegressor(**PAPER_PARAMETERS)``.
PAPER_PARAMETERS = {
    "antecedent": "paper",
    "interval": "clip",
    "softening": 0.0,
    "consequent": "local",
    "band": "paper",
    "robust_threshold": None,
}


def _default_clusterer():
    """The antecedent clustering of ``clusterer=None``: ``GKClustering(tol=1e-2)``.

    Looser than :class:`~t2fmp_sklearn.GKClustering`'s own default (1e-4), as in
    Babuška's fuzzy identification toolbox: on the letters A and G (real and
    embedded, 8 rules) Et changes by less than 0.1 % between 1e-2 and 1e-4 while
    the G-K iterations fall by a factor of 2 to 4.
    """
    return GKClustering(tol=1e-2)


def _numeric_targets(y):
    """``y`` as a float array, or a ValueError saying that outputs are numbers.

    scikit-learn's ``y_numeric`` converts object arrays only; an array of strings
    would otherwise fail deep inside the clustering.
    """
    if y is None:
        return y  # scikit-learn's "requires y" message
    try:
        array = np.asarray(y) if not hasattr(y, "dtype") else y
    except ValueError as exc:  # ragged nested lists
        raise ValueError(
            "y must be an array of numbers of shape (n_samples,) or (n_samples, "
            f"n_outputs) ({exc})."
        ) from exc
    kind = getattr(array.dtype, "kind", "O")
    if kind in "biuf" or kind == "c":  # complex: scikit-learn's own message
        return y
    try:
        return np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            "y must hold numbers (the outputs ξ: positions, velocities, ...), got "
            f"an array of dtype {array.dtype} ({exc})."
        ) from exc


def _training_data(estimator, X, y, reset):
    """``X`` and ``y`` of an identification, validated (``y`` of numbers)."""
    return validate_data(
        estimator,
        X,
        _numeric_targets(y),
        multi_output=True,
        y_numeric=True,
        dtype=np.float64,
        reset=reset,
    )


#: The fitted attributes of a regressor that describe its identification, kept by
#: :meth:`Type2FuzzyRegressor.with_rules` (besides the rules themselves).
_FIT_METADATA = (
    "n_features_in_",
    "feature_names_in_",
    "n_outputs_",
    "membership_spread_",
    "n_iter_",
    "demonstration_weights_",
    "demonstration_labels_",
    "band_scale_",
    "output_ndim_",
    "transformer_",
    "alignment_reference_",
    "alignment_warps_",
)


def _standard_outputs(estimator, X, Y):
    """Per output of a fitted estimator, its model on the standardised data.

    Yields ``(r, model, units, standard, Z, target, memberships)``: the model in
    the data's units and its antecedents on the standardised inputs ``Z`` and
    output ``target``, with the memberships of Eq. (5) of the samples.
    """
    for r, (model, units) in enumerate(
        zip(estimator.rules_, data_units(X, Y), strict=True)
    ):
        standard = to_standard_units(model, units)
        Z = (X - units.x_mean) / units.x_scale
        target = (Y[:, r] - units.y_mean) / units.y_scale
        distances = squared_norm_distances(
            np.c_[Z, target], standard.centers, standard.norm_matrices
        )
        memberships = fuzzy_memberships(distances, model.fuzzifier)
        yield r, model, units, standard, Z, target, memberships


def _refit_data(estimator, X, y):
    """``X`` and ``Y`` (n_samples, n_outputs) for a fitted estimator's refit."""
    check_is_fitted(estimator)
    X, y = _training_data(estimator, X, y, reset=False)
    Y = y.reshape(X.shape[0], -1)
    if Y.shape[1] != estimator.n_outputs_:
        raise ValueError(
            f"y has {Y.shape[1]} output(s); the estimator was fitted on "
            f"{estimator.n_outputs_}."
        )
    return X, Y


def _constraints_by_output(constraints, n_outputs):
    """The constraint objects grouped by the output they name: {output: [...]}."""
    grouped = {}
    for constraint in constraints or []:
        output = constraint_output(constraint, n_outputs)
        grouped.setdefault(output, []).append(constraint)
    return grouped


def _identification_options(estimator):
    """The parameters of Eqs. (8)-(14) of ``estimator``, as the identification
    takes them."""
    return IdentificationOptions(
        **{name: getattr(estimator, name) for name in IdentificationOptions._fields}
    )


def refit_consequents(
    estimator, X, y, *, constraints=None, sample_weight=None, groups=None
):
    """A copy of a fitted T2FMP with its consequents re-identified, same antecedents.

    Keeps every output model's clusters, input norms and ``Δμ`` (so rule indices keep
    their meaning) and solves Eqs. (10)-(14) again on ``(X, y)`` with new
    constraints: Step C of the collision avoidance (Algorithm 3), or any other
    re-identification under constraints without re-clustering. Solved, like
    :meth:`Type2FuzzyRegressor.fit`, on the data standardised per column.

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
    groups : array-like of shape (n_samples,), default=None
        Demonstration of each sample: the estimator's ``demonstration_weights_``
        multiply the sample weights of the demonstrations it was fitted on
        (``demonstration_labels_``; other labels weigh one). None weighs every
        sample alike.

    Returns
    -------
    refitted : Type2FuzzyRegressor
        A new fitted estimator (its ``constraints`` parameter is the one used).
    """
    X, Y = _refit_data(estimator, X, y)
    if sample_weight is not None:
        sample_weight = _check_sample_weight(sample_weight, X, ensure_non_negative=True)
    demo_weights = _sample_demonstration_weights(estimator, groups, X.shape[0])
    if demo_weights is not None:
        sample_weight = (
            demo_weights if sample_weight is None else sample_weight * demo_weights
        )
    grouped = _constraints_by_output(constraints, estimator.n_outputs_)
    options = _identification_options(estimator)
    input_range = np.stack([X.min(axis=0), X.max(axis=0)])
    models = []
    with single_blas_thread():
        for r, model, units, standard, Z, target, memberships in _standard_outputs(
            estimator, X, Y
        ):
            lower, upper = fit_consequents(
                standard,
                Z,
                target,
                memberships,
                sample_weight,
                constraint_rows(grouped.get(r, []), model.n_rules, input_range, units),
                options,
                output=r,
            )
            models.append(
                model._replace(
                    lower_coef=coefficients_to_data_units(lower, units),
                    upper_coef=coefficients_to_data_units(upper, units),
                )
            )
    rules = estimator.rules_.with_coefficients(models)  # the antecedents kept
    return estimator.with_rules(rules, constraints=constraints)


def _sample_demonstration_weights(estimator, groups, n_samples):
    """Each sample's demonstration weight of a fitted regressor, or None."""
    weights = getattr(estimator, "demonstration_weights_", None)
    if groups is None or weights is None:
        return None
    groups = check_groups(groups, n_samples)
    labels = estimator.demonstration_labels_
    position = np.searchsorted(labels, groups)
    position = np.minimum(position, labels.size - 1)
    known = labels[position] == groups
    return np.where(known, weights[position], 1.0)


def leave_one_out_residuals(estimator, X, y, groups=None):
    """Residuals of a fitted T2FMP identified without each sample's demonstration.

    For each demonstration ``h`` of ``groups``, the consequents are identified
    again on the other demonstrations with the estimator's antecedents fixed
    (clusters, input norms, ``Δμ``, spreads; the closed form of the fit's robust
    weights and band, no refit), and ``y - ξ̂`` is taken on ``h``. Without
    groups, each sample is left out on its own. Every demonstration weighs alike
    (the estimator's ``demonstration_weights_`` are not applied), and constraints
    are ignored.

    Parameters
    ----------
    estimator : Type2FuzzyRegressor
        A fitted regressor; it is not modified.
    X : array-like of shape (n_samples, n_features)
        The demonstrations' inputs (those of the fit, in any row order).
    y : array-like of shape (n_samples,) or (n_samples, n_outputs)
    groups : array-like of shape (n_samples,), default=None
        Demonstration of each sample.

    Returns
    -------
    residuals : ndarray of shape (n_samples, n_outputs)
        In the rows' order of ``X``.
    """
    X, Y = _refit_data(estimator, X, y)
    groups = check_groups(groups, X.shape[0])
    order = canonical_order(X, Y, groups)
    X, Y = X[order], Y[order]
    groups = None if groups is None else groups[order]
    starts = demonstration_starts(groups)
    options = _identification_options(estimator)
    residuals = np.empty_like(Y)
    for r, _, units, standard, Z, target, memberships in _standard_outputs(
        estimator, X, Y
    ):
        problem = ConsequentProblem(
            standard,
            Z,
            target,
            memberships,
            None,
            starts,
            options.consequent,
            options.output_spread,
        )
        residuals[:, r] = problem.fit()[2] * units.y_scale
    unsorted = np.empty_like(residuals)
    unsorted[order] = residuals
    return unsorted


class Type2FuzzyRegressor(RuleBasedRegressor):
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
    clusterer : GKClustering or None, default=None
        The G-K clustering of the antecedents (Eqs. (4)-(7)), run once per output
        on ``[s; ξ_r]``; its ``fuzzifier`` is also the ``m`` of the memberships of
        Eq. (15). Its ``n_clusters`` and ``random_state`` are replaced by this
        estimator's. None: ``GKClustering(tol=1e-2)`` (see Notes); a clusterer
        given here is cloned, never changed, and its parameters are searched as
        ``clusterer__tol``, ``clusterer__fuzzifier``, ... Its ``init`` must be
        ``"k-means++"`` or ``"random"`` (each output model is clustered on its own
        standardised data).
    membership_spread : "auto" or float, default="auto"
        ``Δμ`` of Eqs. (9) and (16). ``"auto"``: Eq. (8), from the demonstrations
        given as ``groups`` to :meth:`fit`, their samples corresponding by
        normalised phase (sample ``k`` of ``N_h`` at phase ``k / (N_h - 1)``, on
        the ``N = min_h N_h`` points of Eq. (8); for equal lengths, sample ``n``
        of every demonstration); without ``groups``, samples with identical inputs
        are taken as aligned (the points of several demonstrations at the same time
        stamp), and when no input repeats ``Δμ = 0``. A float in [0, 1] sets
        ``Δμ`` of every rule; ``0.0`` with ``output_spread=False`` is the type-1
        model.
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
    band : {"calibrated", "paper"}, default="calibrated"
        The band of ``predict(X, return_std=True)``. ``"calibrated"``: Eq. (19)'s
        membership-weighted variance with a variance per rule estimated from the
        leave-one-demonstration-out residuals of the fit, ``σ²(s) = Σ_l μ_l(s) (v_l
        + Σ_i u_li (∂ξ/∂s_i)²)`` (the second term the demonstrations' spread in
        timing, turned into output spread by the slope), scaled so that held-out
        demonstrations fall within ``±1.28σ`` and ``±1.96σ`` at the Gaussian rates
        of 80 % and 95 % (:mod:`~t2fmp_sklearn.fuzzy._band`). Without ``groups``
        each sample is left out on its own. ``"paper"``: Eq. (19) as printed,
        ``sqrt(Σ_l μ_l(s) f_l)``.
    robust_threshold : float or None, default=2.5
        ``c >= 1`` of the robust identification: a demonstration whose
        leave-one-out residuals, standardised by the band, exceed the median
        demonstration's ``s_h > c`` times in mean square gets the weight ``c ·
        median / s_h`` (the inverse of its excess variance) in the consequents and
        the band (``demonstration_weights_``); a weight under 0.1 is warned of.
        Needs ``groups`` with at least five demonstrations (with fewer, every
        demonstration weighs one). The weights are shared by the models of all
        outputs: a demonstration is recorded, and botched, as a whole. None
        weighs every demonstration alike (the paper).
    constraints : list of constraint objects or None, default=None
        Linear constraints on the local models (:class:`OutputBounds`,
        :class:`SlopeBounds`, :class:`LinearConstraint`), each naming its output.
        Solved as the quadratic programs of Eqs. (13)-(14) with cvxpy and Clarabel;
        equal lower and upper bounds are equalities. A rule whose lower and
        upper constraints no single local model satisfies raises a ValueError
        (its interval would be inverted).
    solver_options : dict or None, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` for the constrained fits
        (Clarabel settings such as ``max_iter``; never a warm start, so that a
        fit does not depend on earlier ones).
    time_alignment : {None, "dtw"}, default=None
        ``"dtw"``: :meth:`fit` first aligns the demonstrations given as
        ``groups`` in time (:func:`~t2fmp_sklearn.alignment.align_demonstrations`,
        the medoid's time axis, demonstrations at their mean timing; needs the
        ``alignment`` extra), so that demonstrations of different lengths and
        speeds are averaged point by point of the movement; the model then runs
        on the reference's time axis (``alignment_reference_``), and so do the
        modulation, superposition and collision avoidance built on it. None: the
        inputs as given.
    random_state : int, RandomState instance or None, default=None
        Seeds the clusterings: one seed per output model is drawn from it, so
        that the models of a fit differ in their seeding but a fit is reproducible.

    Attributes
    ----------
    rules_ : RuleSet
        The fitted model of each output (:class:`Type2FuzzyModel`): centres,
        covariances and norm matrices of the clusters, the input norms ``Â_l``,
        ``Δμ_l``, and the lower and upper coefficient vectors ``[a_0, a_1, ...,
        a_I]`` of every rule (in the units of the data). Wrappers derive new rule
        sets from it without refitting, and new regressors with
        :meth:`with_rules`.
    models_ : list of Type2FuzzyModel
        ``list(rules_.models)``, read-only.
    membership_spread_ : ndarray of shape (n_outputs, n_clusters)
        ``Δμ`` of every rule of every output model.
    n_iter_ : ndarray of shape (n_outputs,)
        G-K iterations of each output model.
    demonstration_weights_ : ndarray of shape (n_demos,) or None
        The weight of each demonstration given as ``groups`` (in the sorted order
        of the labels) in the consequents and the band: 1 for the consistent
        ones, less for a demonstration that strays from them
        (``robust_threshold``). None without groups.
    demonstration_labels_ : ndarray of shape (n_demos,) or None
        The labels of ``groups``, sorted: the order of ``demonstration_weights_``.
    band_scale_ : ndarray of shape (n_outputs,)
        The calibration factor of each output's band: the standard deviation of
        the fitted variance model times it holds the held-out demonstrations at
        the Gaussian rates (NaN for ``band="paper"``).
    n_outputs_ : int
        Number of output columns.
    output_ndim_ : {1, 2}
        Dimensions of ``y`` at fit (``predict`` returns 1-D outputs for 1).
    transformer_ : None
        No transformer (the rules reproduce ``y`` itself); see
        :class:`~t2fmp_sklearn.fuzzy.RuleBasedRegressor`.
    n_features_in_ : int
        Number of inputs ``I``.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the inputs, when ``X`` has string column names.
    alignment_reference_ : object
        With ``time_alignment="dtw"``: the label of the demonstration whose time
        axis the model uses. None otherwise.
    alignment_warps_ : ndarray of shape (n_demos, n_reference) or None
        With ``time_alignment="dtw"``: row ``h``, the time of demonstration ``h``
        (labels in sorted order) matched with each sample of the reference's
        time axis; strictly increasing and smooth. None otherwise.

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

    The fit depends on the data, not on its units or the order of its rows: the
    rows are put in a canonical order (by demonstration, then input, then
    output) and every step runs on the data standardised per column, the model
    being then stated in the data's units by an exact map. Changing the time
    origin (1e5 s, a 1.7e9 s time stamp) or the units of the inputs or outputs
    (x1e-3, x1e3) moves the reproduction by less than 1e-3 of its extent
    (measured: at most 1e-6). Spreads whose square is not a normal float64
    (about 1e-154 to 1e154) raise a ValueError.

    The default clusterer is looser than
    :class:`~t2fmp_sklearn.GKClustering`'s own default (``tol=1e-4``), as in
    Babuška's fuzzy identification toolbox (:func:`_default_clusterer`).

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
        "n_clusters": [Interval(Integral, 1, None, closed="left")],
        "clusterer": [GKClustering, None],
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
        "time_alignment": [StrOptions({"dtw"}), None],
        "band": [StrOptions({"calibrated", "paper"})],
        "robust_threshold": [Interval(Real, 1.0, None, closed="left"), None],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_clusters=8,
        *,
        clusterer=None,
        membership_spread="auto",
        output_spread=True,
        antecedent="marginal",
        interval="proportional",
        softening=3.0,
        consequent="global",
        constraints=None,
        solver_options=None,
        time_alignment=None,
        band="calibrated",
        robust_threshold=2.5,
        random_state=None,
    ):
        self.n_clusters = n_clusters
        self.clusterer = clusterer
        self.membership_spread = membership_spread
        self.output_spread = output_spread
        self.antecedent = antecedent
        self.interval = interval
        self.softening = softening
        self.consequent = consequent
        self.constraints = constraints
        self.solver_options = solver_options
        self.time_alignment = time_alignment
        self.band = band
        self.robust_threshold = robust_threshold
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, groups=None, sample_weight=None):
        """Identify one type-2 fuzzy model per output column (Algorithm 1).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs ``s`` (e.g. the time column), demonstrations stacked row by row.
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Outputs ``ξ`` (positions, velocities, ...).
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample, used by ``membership_spread="auto"``
            (Eq. (8)). The rows may come in any order: within a demonstration
            the samples are aligned in the order of their inputs. The
            demonstrations may have different lengths (they correspond by
            normalised phase in Eq. (8)). Required by ``time_alignment="dtw"``.
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative weights of the samples in the clustering and the least
            squares; at least ``n_clusters`` of them positive.

        Returns
        -------
        self : Type2FuzzyRegressor
            The fitted estimator.
        """
        X, y = _training_data(self, X, y, reset=True)
        n_samples = X.shape[0]
        sample_weight = check_clustering_samples(X, sample_weight, self.n_clusters)
        Y = y.reshape(n_samples, -1)
        self.n_outputs_ = Y.shape[1]
        groups = check_groups(groups, n_samples)
        X, Y, groups = self._aligned(X, Y, groups, sample_weight)
        # The fit depends on the data, not on the order of its rows (the seeding of
        # the clustering draws rows, and Eq. (8) aligns the rows of each group).
        order = canonical_order(X, Y, groups, sample_weight)
        X, Y = X[order], Y[order]
        groups = None if groups is None else groups[order]
        sample_weight = None if sample_weight is None else sample_weight[order]
        alignment = None
        if self.membership_spread == "auto":
            alignment, notes = aligned_positions(X, groups)
            for note in notes:  # pointing at the caller of fit
                warnings.warn(note, UserWarning, stacklevel=3)
        fitted = self._fit_models(X, Y, groups, alignment, sample_weight)
        models, n_iter, units, weights, ratios, scales = fitted
        if weights is not None:
            warn_discarded(weights, ratios, np.unique(groups).tolist())
        self._set_model(RuleSet(models, input_units=(units.x_mean, units.x_scale)), y)
        self.membership_spread_ = np.array([m.membership_spread for m in models])
        self.n_iter_ = np.array(n_iter)
        self.demonstration_weights_ = weights
        self.demonstration_labels_ = None if weights is None else np.unique(groups)
        self.band_scale_ = scales
        return self

    def _aligned(self, X, Y, groups, sample_weight):
        """The demonstrations on one time axis (``time_alignment="dtw"``), and
        the ``alignment_reference_`` and ``alignment_warps_`` of the fit."""
        self.alignment_reference_ = self.alignment_warps_ = None
        if self.time_alignment is None:
            return X, Y, groups
        if groups is None:
            raise ValueError(
                "time_alignment='dtw' aligns the demonstrations given as groups: "
                "pass groups=... to fit (or set time_alignment=None)."
            )
        if sample_weight is not None:
            raise ValueError(
                "sample_weight cannot be combined with time_alignment='dtw': the "
                "aligned samples are new points, read between the given ones."
            )
        aligned = align_demonstrations(X, Y, groups)
        self.alignment_reference_ = aligned.reference
        self.alignment_warps_ = aligned.warps
        return aligned.X, aligned.y, aligned.groups

    def with_rules(self, rules, **params):
        """A new fitted regressor: these rules, this one's parameters and fit data.

        The one constructor of the regressors that wrappers derive from a fitted
        one without fitting (re-identified consequents, :func:`refit_consequents`;
        FMPEC's regulated and scaled T2FMPs). This regressor is not changed.

        Parameters
        ----------
        rules : RuleSet
            One model per output of this regressor, on its inputs.
        **params : dict
            Parameters of the new regressor that differ from this one's (the
            ``constraints`` its rules were identified under, say).

        Returns
        -------
        regressor : Type2FuzzyRegressor
            A clone of this regressor (with ``params`` set) fitted with ``rules_``
            = ``rules``; ``n_features_in_``, ``feature_names_in_``,
            ``n_outputs_``, ``membership_spread_``, ``n_iter_`` and the input
            standardisation are this one's, those of the identification.
        """
        check_is_fitted(self)
        if not isinstance(rules, RuleSet):
            raise TypeError(f"rules must be a RuleSet, got {type(rules).__name__}.")
        if rules.n_outputs != self.n_outputs_ or rules.n_inputs != self.n_features_in_:
            raise ValueError(
                f"rules has {rules.n_outputs} output model(s) on {rules.n_inputs} "
                f"input(s); this regressor has {self.n_outputs_} on "
                f"{self.n_features_in_}."
            )
        regressor = clone(self).set_params(**params)
        for name in _FIT_METADATA:
            if hasattr(self, name):
                value = getattr(self, name)
                if isinstance(value, np.ndarray):
                    value = value.copy()
                setattr(regressor, name, value)
        regressor.rules_ = rules
        return regressor

    def _fit_models(self, X, Y, groups, alignment, sample_weight):
        """The model of every output, identified on standardised data and stated
        in the data's units; the G-K iterations; the units of the last output; the
        demonstration weights and their deviation ratios; the band scales."""
        clusterer = self._clusterer()
        constraints = self._constraints_by_output()
        seeds = check_random_state(self.random_state).randint(
            np.iinfo(np.int32).max, size=self.n_outputs_
        )
        options = _identification_options(self)
        input_range = np.stack([X.min(axis=0), X.max(axis=0)])
        all_units = data_units(X, Y)
        # The inputs are standardised alike for every output (data_units).
        Z = (X - all_units[0].x_mean) / all_units[0].x_scale
        antecedents, targets, n_iter = [], [], []
        with single_blas_thread():
            for r, units in enumerate(all_units):
                target = (Y[:, r] - units.y_mean) / units.y_scale
                model, gk = fit_antecedents(
                    Z,
                    target,
                    clusterer,
                    seeds[r],
                    alignment=alignment,
                    sample_weight=sample_weight,
                    options=options,
                    output=r,
                )
                per_rule = constraint_rows(
                    constraints.get(r, []), self.n_clusters, input_range, units
                )
                antecedents.append((model, gk.memberships, per_rule))
                targets.append(target)
                n_iter.append(gk.n_iter)
            models, weights, ratios, scales = identify_consequents(
                antecedents,
                Z,
                targets,
                sample_weight,
                demonstration_starts(groups),
                options,
            )
        models = [
            to_data_units(model, units, self.antecedent)
            for model, units in zip(models, all_units, strict=True)
        ]
        return models, n_iter, all_units[-1], weights, ratios, scales

    def _clusterer(self):
        """The configured clustering of the antecedents (validated, not fitted)."""
        base = _default_clusterer() if self.clusterer is None else self.clusterer
        clusterer = base.configured(self.n_clusters)
        if not isinstance(clusterer.init, str):
            raise ValueError(
                "clusterer.init must be 'k-means++' or 'random' for "
                "Type2FuzzyRegressor: each output model is clustered on its own "
                "standardised data, where given centres have no meaning."
            )
        return clusterer

    def _constraints_by_output(self):
        """The constraints grouped by the output they name."""
        return _constraints_by_output(self.constraints, self.n_outputs_)

