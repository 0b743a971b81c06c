"""Trajectory modulation of the T2FMP: via-points and end-points, Algorithm 2.

Notation (EQUATIONS.md, section 6): a via-point ``(ŝ, ξ̂)`` has an input ``ŝ ∈ R^I``
and outputs ``ξ̂ ∈ R^O``; the model of output ``r`` has ``L`` rules with centres
``c_l = [s_c,l; ξ_c,l]``; ``ζ`` is the threshold of Eq. (21).

The steps of Algorithm 2 live in three modules: the via-points and their checks
(:mod:`._via_points`), the rule base of Eqs. (20)-(21) and Step 2
(:mod:`._rule_base`), and the coefficients of Eq. (22) (:mod:`._via_coefficients`).
This module holds the estimator.

Exact pass-through (EQUATIONS.md, section 11.1). Eq. (16) would give every other
rule an upper membership ``Δμ_j > 0`` at ``ŝ``, so a new rule's local output alone
would not make the output ``ξ̂``. Two resolutions are available:

- ``via_coef="smooth"`` (default): no rule is added; the coefficients of the
  learned rules change by least squares under the equality constraints
  ``ξ(ŝ_i) = ξ̂_i`` (Eq. (18) is linear in them). The modulated model has the
  learned antecedents, so it is exactly as smooth as the learned one (C∞ for the
  default interval construction). Via-points closer together than the rules
  resolve get crisp rules of their own instead, as below.
- the other ``via_coef``: a *pinned* crisp rule per via-point
  (``Type2FuzzyModel.pinned``): the spreads of all rules are multiplied by
  ``1 - Σ_pinned μ(s)``, so that at ``ŝ`` the output is the pinned rule's local
  output, which Eq. (22) makes pass through ``ξ̂`` (C∞ for ``m <= 2``). A via rule
  has ``Δμ = 0`` and no output variance in the band of Eq. (19).
"""

from functools import cache
from numbers import Real
from typing import NamedTuple

import numpy as np
from sklearn.base import MetaEstimatorMixin, clone
from sklearn.utils.validation import check_is_fitted, validate_data

from ..fuzzy import RuleBasedRegressor, Type2FuzzyRegressor, fitted_rules
from ..orientation import model_outputs, pose_primitive_parts
from ..utils import (
    HasMethods,
    Interval,
    StrOptions,
    _fit_context,
    check_via_points,
    constraint_output,
)
from ._reference import modulation_reference
from ._rule_base import AUTO_THRESHOLD_FRACTION, VIA_COEF, centre_spacing
from ._via_coefficients import DEFAULT_SMOOTHING, modulate_models
from ._via_points import distinct_via_points

#: Largest number of via-points with ``via_constraints``: the constrained least
#: squares are a dense quadratic programme whose size grows with them (200 take
#: some seconds).
MAX_CONSTRAINED_VIA_POINTS = 200


@cache
def _parameter_names(cls):
    """``cls._get_param_names()``, read once per class: ``get_params`` inspects the
    signature of ``__init__`` at every call, which would cost :meth:`modulate` more
    than building the modulator itself."""
    return cls._get_param_names()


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


class LearnedPrimitive(NamedTuple):
    """What modulating a fitted primitive needs, computed once at ``fit``.

    Shared, never changed, by the modulators that
    :meth:`TrajectoryModulator.modulate` returns.

    Attributes
    ----------
    rules : RuleSet
        The learned models (of the transformer's outputs, for a pose primitive).
    transformer : transformer or None
        A pose primitive's transformer.
    reference : ModulationReference
        The least squares of the learned models on the reference inputs.
    inverse_cache : dict
        The inverse of the learned least-squares matrix, kept between calls.
    input_range : ndarray of shape (2, n_inputs)
        The training inputs' box (for ``via_constraints``).
    centre_spacing : ndarray of shape (n_models,)
        Median distance between neighbouring centre inputs per model (``ζ``).
    """

    rules: object
    transformer: object
    reference: object
    inverse_cache: dict
    input_range: np.ndarray
    centre_spacing: np.ndarray

    @property
    def n_models(self):
        """Number of learned output models."""
        return self.rules.n_outputs


class TrajectoryModulator(MetaEstimatorMixin, RuleBasedRegressor):
    """Via-point and end-point modulation of a T2FMP (Algorithm 2 of the paper).

    ``fit`` fits the primitive (a clone of ``estimator``) on the demonstrations and
    modulates its type-2 fuzzy models so that the trajectory passes through the
    via-points ``(ŝ(i), ξ̂(i))``. With the default ``via_coef="smooth"`` the
    coefficients of the learned rules change by least squares (Eq. (22) read as
    the least change of the learned trajectory and of its second derivative)
    under the constraint that the output meets the via-points; with the other
    solutions, per output, Eqs. (20)-(21) replace the nearest learned rule (within
    ``ζ``) or insert a crisp rule centred at the via-point, Step 2 gives it the
    nearest rule's range of influence, and Eq. (22) its coefficients.
    :meth:`modulate` applies new via-points to the learned models without
    refitting (the real-time path) and returns a new fitted modulator.

    The trajectory passes exactly (to rounding) through every via-point, also at
    the ends and beyond the demonstrated inputs, and stays C²: with the default the
    change spreads over the learned rules' ranges of influence around each
    via-point, as KMP's over its kernel (see Notes).

    Parameters
    ----------
    estimator : estimator or None, default=None
        The primitive: an estimator whose fitted ``rules_`` attribute is a
        :class:`~t2fmp_sklearn.fuzzy.RuleSet` (one model per output), such as
        :class:`~t2fmp_sklearn.Type2FuzzyRegressor` (None: its defaults). Cloned and
        fitted by :meth:`fit`; a fitted primitive wrapped in
        :class:`sklearn.frozen.FrozenEstimator` is used as it is. A pose primitive,
        a :class:`~sklearn.compose.TransformedTargetRegressor` around such an
        estimator with a
        :class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace` transformer, is
        modulated in the tangent space: via-poses are given as poses (a
        quaternion fixed or NaN whole) and met exactly.
    via_inputs : array-like of shape (n_via, n_features) or None, default=None
        Inputs ``ŝ(i)`` of the via-points (e.g. via-times), finite; inside or outside
        the demonstrated range.
    via_outputs : array-like of shape (n_via, n_outputs) or None, default=None
        Outputs ``ξ̂(i)``. NaN leaves that output free at that via-point (e.g. fix
        a position, not a velocity): that output's model ignores the via-point.
    threshold : "auto", float or array-like of shape (n_outputs,), default="auto"
        ``ζ`` of Eq. (21), in the units of the inputs, for crisp via rules (every
        ``via_coef`` but ``"smooth"``, and its fall-back): a via-point replaces its
        nearest learned rule when their inputs are at most ``ζ`` apart (Euclidean
        distance), and is inserted otherwise; one value for all output models, or
        one per output. ``"auto"``: per output model, ``0.25`` times the median
        distance between neighbouring centre inputs, so that a via-point replaces
        a rule when it falls in the middle half of that rule's share of the input
        space.
    via_coef : {"smooth", "global", "min_divergence", "tangent", "nearest", \
            "min_norm"}, default="smooth"
        The solution of the under-determined Eq. (22) (see
        :mod:`~t2fmp_sklearn.primitives._via_coefficients`). ``"smooth"``: the
        learned rules' coefficients by least squares on the learned trajectory
        with a penalty on the change of its second derivative, the via-points as
        equality constraints (crisp rules of their own only for via-points closer
        together than the rules resolve). The others add a crisp (pinned) rule
        per via-point whose local model passes through it: ``"global"``
        re-estimates the kept rules too; ``"min_divergence"``, ``"tangent"``,
        ``"nearest"`` and ``"min_norm"`` leave them as learned (Algorithm 2 as
        printed; ``"min_norm"`` is the minimum-norm solution of Eq. (22), in
        standardised inputs).
    via_width : float, default=1.0
        Range of influence of a crisp via rule relative to its nearest learned
        rule (its norm matrices are divided by ``via_width²``); 1 is Step 2 of
        Algorithm 2. Smaller values confine the adaptation to a narrower
        neighbourhood of the via-point (less divergence, more acceleration).
    smoothing : float, default=0.1
        Weight, in the least squares of ``via_coef="smooth"``, of the squared
        change of the trajectory's second derivative (times the squared rule
        width, so dimensionless) against the squared divergence from the learned
        trajectory; 0 minimises the divergence alone.
    via_constraints : list of constraint objects or None, default=None
        :class:`~t2fmp_sklearn.fuzzy.OutputBounds`,
        :class:`~t2fmp_sklearn.fuzzy.SlopeBounds` or
        :class:`~t2fmp_sklearn.fuzzy.LinearConstraint` on the local models of the
        via-point rules (Eq. (22) with Eq. (13)). A constraint's ``output`` names the
        output model, its ``rules`` the via-points by their row in ``via_inputs``
        (None: every via-point); ``bound`` is irrelevant (lower = upper). Bounds
        without an ``input_range`` hold over the training inputs' range. With
        constraints, at most 200 via-points are accepted (the quadratic
        programme is dense): more are refused before it is set up.
    solver_options : dict or None, default=None
        Keyword arguments of ``cvxpy.Problem.solve`` for ``via_constraints``.

    Attributes
    ----------
    estimator_ : estimator
        The fitted primitive (shared, not copied, by :meth:`modulate`).
    rules_ : RuleSet
        The modulated model of each output: with ``"smooth"``, the learned rules
        with new coefficients; with crisp via rules, the kept learned rules, then
        one rule per distinct via-point that fixes this output.
    models_ : list of Type2FuzzyModel
        ``list(rules_.models)``, read-only.
    via_inputs_ : ndarray of shape (n_via, n_features)
        The via-point inputs applied.
    via_outputs_ : ndarray of shape (n_via, n_outputs)
        The via-point outputs applied (NaN where free).
    via_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index in ``rules_[r]`` of the rule of via-point ``i``; -1 where the output
        is free or the via-point has no rule of its own (``"smooth"``).
    nearest_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index of the learned rule nearest to via-point ``i`` (Eq. (20)), whose norm
        matrices its rule took; -1 where it has none.
    replaced_rules_ : ndarray of shape (n_outputs, n_via) of int
        Index of the learned rule that via-point ``i`` replaced (Eq. (21)); -1 where
        none was replaced.
    transformer_ : fitted transformer or None
        The pose primitive's transformer, through which :meth:`predict` maps the
        rules' outputs back to poses (None for a primitive of the outputs
        themselves). ``rules_``, ``predict_derivatives`` and the per-output
        attributes then refer to the rules' outputs (positions and rotation
        vectors).
    threshold_ : ndarray of shape (n_outputs,)
        ``ζ`` of each output model.
    n_outputs_ : int
        Number of outputs, those of the learned primitive.
    n_features_in_ : int
        Number of inputs of the learned primitive (the via inputs have as many).
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        The string column names of ``X`` at :meth:`fit`, if it had them.

    See Also
    --------
    TrajectorySuperposition : Blend several modulated trajectories.
    t2fmp_sklearn.baselines.KMPRegressor : KMP and its via-point update.

    Notes
    -----
    Exact pass-through (EQUATIONS.md, 11.1): with ``"smooth"``, equality
    constraints on the output; otherwise crisp via rules, whose membership damps
    the interval spreads of every rule by ``1 - μ``. Choice of Eq. (22)
    (EQUATIONS.md, 11.2), of ``smoothing``, ``via_width`` and ``ζ``: measured on
    the letters in ``benchmarks/results/modulation.md``. The band
    (``predict(X, return_std=True)``) closes at every via-point, which the
    trajectory meets exactly, as KMP's does with a via-point variance of zero:
    with ``"smooth"`` the learned band is conditioned on the via-points, as a
    Gaussian process whose correlations are the rules' normalised memberships
    (:func:`~t2fmp_sklearn.fuzzy.via_conditioning`), so it opens again over the
    rules' ranges of influence; crisp via rules carry no variance of their own.
    A primitive with ``band="paper"`` keeps Eq. (19)'s band of the modulated
    models.

    Every least-squares problem is solved on standardised inputs with local models
    centred at their rules, so moving the time origin (to epoch seconds, say) or
    changing the units of the inputs or outputs does not change the modulated
    trajectory. The printed Algorithm 2 is ``via_coef="min_norm"`` with a
    primitive ``Type2FuzzyRegressor(**PAPER_PARAMETERS)``.

    The cost of :meth:`modulate` is, with ``"smooth"``, a membership evaluation at
    the via inputs and a linear system of the size of the via set (the learned
    least squares are inverted once); with crisp via rules, the rules packed
    again, a membership evaluation on the reference grid and a small linear
    system per output (cvxpy only with ``via_constraints``).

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
    >>> modulator.predict([[0.5]]).round(9)
    array([[0., 0.]])
    >>> moved = modulator.modulate([[1.0]], [[2.0, 3.0]])  # no refit
    >>> moved.predict([[1.0]]).round(9)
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
        "via_width": [Interval(Real, 0.0, None, closed="neither")],
        "smoothing": [Interval(Real, 0.0, None, closed="left")],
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
        via_coef="smooth",
        via_width=1.0,
        smoothing=DEFAULT_SMOOTHING,
        via_constraints=None,
        solver_options=None,
    ):
        self.estimator = estimator
        self.via_inputs = via_inputs
        self.via_outputs = via_outputs
        self.threshold = threshold
        self.via_coef = via_coef
        self.via_width = via_width
        self.smoothing = smoothing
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
        rules, transformer = self._check_primitive(X, y)
        self.learned_ = self._learned(rules, transformer, X)
        self.n_outputs_ = 1 if y.ndim == 1 else y.shape[1]
        self.output_ndim_ = 1 if y.ndim == 1 else 2
        via_inputs, via_outputs = check_via_points(
            self.via_inputs, self.via_outputs, self.n_features_in_, self.n_outputs_
        )
        self._apply(self, via_inputs, via_outputs)
        return self

    def _check_primitive(self, X, y):
        """The primitive's rules and transformer: one type-2 fuzzy model per
        output of ``y`` (of its transformer's output, for a pose primitive)."""
        rules, transformer = fitted_rules(self.estimator_)
        if rules is None:  # a pose primitive, through its transformer
            rules, transformer = pose_primitive_parts(self.estimator_)
        if rules is None:
            raise TypeError(
                "The estimator must expose its fitted type-2 fuzzy models as "
                "`rules_` (a RuleSet), as Type2FuzzyRegressor does, or be a "
                "TransformedTargetRegressor around one; got "
                f"{type(self.estimator_).__name__}."
            )
        models = rules.models
        n_outputs = 1 if y.ndim == 1 else y.shape[1]
        if transformer is not None:
            n_outputs = model_outputs(transformer, y[:1].reshape(1, -1)).shape[1]
        n_inputs = models[0].centers.shape[1] - 1
        if len(models) != n_outputs or n_inputs != X.shape[1]:
            raise ValueError(
                f"The primitive has {len(models)} output model(s) on {n_inputs} "
                f"input(s), but the data have {n_outputs} output(s) and {X.shape[1]} "
                "input(s)."
            )
        return rules, transformer

    @staticmethod
    def _learned(rules, transformer, X):
        """The :class:`LearnedPrimitive` of the learned models, computed once."""
        n_inputs = X.shape[1]
        return LearnedPrimitive(
            rules=rules,
            transformer=transformer,
            reference=modulation_reference(rules, X),
            inverse_cache={},  # shared by the modulators that modulate() returns
            input_range=np.stack([X.min(axis=0), X.max(axis=0)]),
            centre_spacing=np.array(
                [centre_spacing(model.centers[:, :n_inputs]) for model in rules.models]
            ),
        )

    def _thresholds(self):
        """``ζ`` of every output model (read at each modulation, like via_coef)."""
        if isinstance(self.threshold, str):  # "auto"
            return AUTO_THRESHOLD_FRACTION * self.learned_.centre_spacing
        thresholds = np.asarray(self.threshold, dtype=float).ravel()
        if thresholds.size == 1:
            thresholds = np.repeat(thresholds, self.learned_.n_models)
        if (
            np.ndim(self.threshold) > 1
            or thresholds.size != self.learned_.n_models
            or not np.all(thresholds >= 0)
        ):
            raise ValueError(
                "threshold must be 'auto', a non-negative float or one non-negative "
                f"float per output model ({self.learned_.n_models}), got "
                f"{self.threshold!r}."
            )
        return thresholds

    def _constraint_rows(self, n_via):
        """Constraint rows per output: {output: [(via positions, C, d), ...]}."""
        rows = {}
        for constraint in self.via_constraints or []:
            output = constraint_output(
                constraint, self.learned_.n_models, "via_constraints"
            )
            positions, C, d, _ = constraint.rows(
                self.n_features_in_, n_via, self.learned_.input_range
            )
            rows.setdefault(output, []).append((positions, C, d))
        return rows

    def _via_sets(self, via_inputs, via_outputs, constraint_rows):
        """Per output: the distinct via-points fixing it, their rows, constraints."""
        tolerance = self.learned_.reference.tolerance
        if len(via_inputs) and not np.isnan(via_outputs).any() and not constraint_rows:
            # Every output fixed at every via-point: one check for all outputs.
            inputs, _, position = distinct_via_points(
                via_inputs, np.zeros(len(via_inputs)), "the via-points", tolerance
            )
            if len(inputs) == len(via_inputs):
                everyone = np.arange(len(via_inputs))
                via_sets = [(via_inputs, column) for column in via_outputs.T]
                return via_sets, [(everyone, everyone)] * self.learned_.n_models, {}
        via_sets, positions, rows = [], [], {}
        for r in range(self.learned_.n_models):
            fixed = np.flatnonzero(~np.isnan(via_outputs[:, r]))
            if fixed.size == 0:
                via_sets.append(None)
                positions.append((fixed, None))
                continue
            inputs, values, position = distinct_via_points(
                via_inputs[fixed], via_outputs[fixed, r], f"output {r}", tolerance
            )
            via_sets.append((inputs, values))
            positions.append((fixed, position))
            mapped = _rows_at(constraint_rows.get(r, []), fixed, position)
            if mapped:
                rows[r] = mapped
        return via_sets, positions, rows

    def _apply(self, target, via_inputs, via_outputs):
        """Modulate every output model of the primitive (Algorithm 2, steps 1-3)
        and state the result as the fitted model of ``target`` (this modulator at
        :meth:`fit`, a new one in :meth:`modulate`)."""
        learned = self.learned_
        n_via = via_inputs.shape[0]
        if self.via_constraints and n_via > MAX_CONSTRAINED_VIA_POINTS:
            raise ValueError(
                f"{n_via} via-points with via_constraints: at most "
                f"{MAX_CONSTRAINED_VIA_POINTS} are allowed (the constrained least "
                "squares are a dense quadratic programme). Use fewer via-points, or "
                "no via_constraints."
            )
        constraint_rows = self._constraint_rows(n_via) if n_via else {}
        # A pose primitive's rules meet the via-poses' positions and rotation
        # vectors; via_outputs_ keeps the poses as given.
        rule_outputs = via_outputs
        if learned.transformer is not None:
            rule_outputs = model_outputs(learned.transformer, via_outputs)
        via_sets, positions, rows = self._via_sets(
            via_inputs, rule_outputs, constraint_rows
        )
        thresholds = self._thresholds()
        rules, structure = modulate_models(
            learned.rules,
            via_sets,
            thresholds=thresholds,
            reference=learned.reference,
            via_coef=self.via_coef,
            via_width=self.via_width,
            smoothing=self.smoothing,
            constraint_rows=rows,
            solver_options=self.solver_options,
            cache=learned.inverse_cache,
        )
        shape = (learned.n_models, n_via)
        via_rules = np.full(shape, -1)
        nearest_rules_ = np.full(shape, -1)
        replaced = np.full(shape, -1)
        for r, (fixed, position) in enumerate(positions):
            if structure[r] is None:
                continue
            nearest, replace = structure[r]
            first_via_rule = rules[r].n_rules - len(nearest)
            via_rules[r, fixed] = first_via_rule + position
            nearest_rules_[r, fixed] = nearest[position]
            replaced[r, fixed] = np.where(replace, nearest, -1)[position]
        target.rules_ = rules
        target.transformer_ = learned.transformer
        target.threshold_ = thresholds
        target.via_inputs_ = via_inputs
        target.via_outputs_ = via_outputs
        target.via_rules_ = via_rules
        target.nearest_rules_ = nearest_rules_
        target.replaced_rules_ = replaced

    def modulate(self, via_inputs, via_outputs):
        """Apply new via-points to the learned models, without refitting.

        The via-points replace those of this modulator (pass the concatenation to
        keep both). The primitive is shared, not refitted or copied; only the small
        per-output model arrays are new. This modulator is not changed. The
        current ``threshold``, ``via_coef``, ``via_width``, ``smoothing`` and
        ``via_constraints`` apply.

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
            If a shape disagrees with the training data, an input is not finite,
            two via-points have the same input and different values, or there are
            more than 200 via-points with ``via_constraints``.
        """
        if not hasattr(self, "rules_"):  # the real-time path: a cheap check
            check_is_fitted(self)
        inputs, outputs = check_via_points(
            via_inputs, via_outputs, self.n_features_in_, self.n_outputs_
        )
        params = {name: getattr(self, name) for name in _parameter_names(type(self))}
        params.update(via_inputs=via_inputs, via_outputs=via_outputs)
        modulated = type(self)(**params)
        # The learned state is shared, never changed after fit.
        for name in self._SHARED:
            if hasattr(self, name):
                setattr(modulated, name, getattr(self, name))
        self._apply(modulated, inputs, outputs)
        return modulated

    #: The fitted attributes that :meth:`modulate` shares with the modulators it
    #: returns: the learned primitive and the shape of its data.
    _SHARED = (
        "estimator_",
        "learned_",
        "n_features_in_",
        "feature_names_in_",
        "n_outputs_",
        "output_ndim_",
    )
