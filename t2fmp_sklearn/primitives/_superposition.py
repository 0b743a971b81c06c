"""Trajectory superposition of T2FMPs, Eqs. (23)-(25) of the paper.

Notation (EQUATIONS.md, section 7): ``U`` candidate trajectories ``ξ[n, u]`` on the
same inputs ``s[n]``; keypoints ``(š_κ, ξ̌_κ)``, ``κ = 1..N_K``, collected from all
candidates; fuzzifier ``m``.

- (23) ``Dx[n, u] = Π_κ d(n, u, κ)``, a product of distances to every keypoint;
- (24) ``μ_u[n] = 1 / Σ_υ (Dx[n, u] / Dx[n, υ])^(2/(m-1))`` (1 where ``Dx = 0``, 0
  where another candidate's ``Dx = 0``);
- (25) ``ξ_sup[n] = Σ_u μ_u[n] ξ[n, u]``.

The distance of Eq. (23). As printed, ``d = ‖ξ[n, u] - ξ̌_κ‖`` compares outputs only,
whatever the inputs: a candidate that is at (or passes near) a keypoint's position at
another time than the keypoint's input gets full priority there. If it is there at
the input of another keypoint, the two candidates tie (``Dx = 0`` for both) and the
superposition misses that keypoint by half the distance between them (a hold phase,
or a letter that comes back to a point, does exactly this). The default distance is
therefore measured in the joint input-output space,
``d² = ‖ξ[n, u] - ξ̌_κ‖² + λ² ‖s[n] - š_κ‖²``, with ``λ`` converting input units to
output units; it is zero only at the keypoint's own input, so every keypoint is met
(``distance="output"`` gives Eq. (23) as printed). Free (NaN) keypoint outputs are
left out of the distance.

The products are formed as sums of logarithms, so that many keypoints neither
underflow nor overflow, and Eq. (24) is a soft-max of ``-(2/(m-1)) log Dx``.

Joint re-estimation. Near a keypoint its candidate's priority rises to 1 over a
width set by the distances to the other candidates, not by the rules: the blended
path turns within that width, and its jerk is many times that of one modulation
through the same keypoints. When every candidate is a modulation of one learned
primitive, the superposition is therefore, by default, that primitive modulated
through all the keypoints at once (``method="joint"``): one rule set, as smooth as
one re-plan, through every keypoint; Eqs. (23)-(25) remain ``method="priority"``.
"""

import warnings
from numbers import Real

import numpy as np
from sklearn.base import clone
from sklearn.frozen import FrozenEstimator
from sklearn.utils import Bunch
from sklearn.utils.validation import check_is_fitted, has_fit_parameter, validate_data

from ..fuzzy import RuleBasedRegressor, RuleSet, fitted_rules
from ..orientation import common_transformer, model_outputs, pose_primitive_parts
from ..utils import (
    Interval,
    StrOptions,
    _BaseComposition,
    _fit_context,
    check_via_points,
)
from ._superposed import CandidateEstimators, Superposition

# A keypoint counts as reached by a candidate within this fraction of the extent.
_REACH_RTOL = 1e-6

# Largest input_scale λ: λ² times a squared input distance stays finite.
_LARGEST_SCALE = 1e100

# Two candidates modulate the same learned primitive when their learned
# trajectories agree to this fraction of the extent on the training inputs.
_SAME_PRIMITIVE_RTOL = 1e-9

# Modulation parameters that differ between the candidates by design.
_VIA_PARAMS = ("via_inputs", "via_outputs")


def keypoint_log_distances(
    candidate_outputs,
    keypoint_outputs,
    *,
    inputs=None,
    keypoint_inputs=None,
    input_scale=0.0,
):
    """``log Dx[n, u]`` of Eq. (23): the log of the product of keypoint distances.

    Parameters
    ----------
    candidate_outputs : ndarray of shape (n_candidates, n_samples, n_outputs)
        ``ξ[n, u]``.
    keypoint_outputs : ndarray of shape (n_keypoints, n_outputs)
        ``ξ̌_κ``; NaN entries are left out of the distance.
    inputs : ndarray of shape (n_samples, n_inputs), default=None
        ``s[n]``; needed when ``input_scale > 0``.
    keypoint_inputs : ndarray of shape (n_keypoints, n_inputs), default=None
        ``š_κ``; needed when ``input_scale > 0``.
    input_scale : float, default=0.0
        ``λ`` of the joint distance ``d² = ‖ξ - ξ̌‖² + λ² ‖s - š‖²``; 0 gives the
        output distance of Eq. (23) as printed.

    Returns
    -------
    log_distances : ndarray of shape (n_samples, n_candidates)
        ``-inf`` where a candidate is exactly at a keypoint; 0 without keypoints
        (an empty product).

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import keypoint_log_distances
    >>> candidates = np.array([[[0.0], [1.0]], [[3.0], [3.0]]])  # 2 candidates
    >>> np.exp(keypoint_log_distances(candidates, np.array([[1.0], [2.0]])))
    array([[2., 2.],
           [0., 2.]])
    """
    diff = candidate_outputs[:, :, None, :] - keypoint_outputs[None, None, :, :]
    diff = np.nan_to_num(diff, nan=0.0)
    squared = np.einsum("unko,unko->unk", diff, diff)
    if input_scale > 0.0:
        gap = inputs[:, None, :] - keypoint_inputs[None, :, :]
        squared += input_scale**2 * np.einsum("nki,nki->nk", gap, gap)[None]
    with np.errstate(divide="ignore"):
        log_distance = 0.5 * np.log(squared)
    return log_distance.sum(axis=2).T


def superposition_memberships(log_distances, fuzzifier=2.0):
    """Candidate memberships ``μ_u[n]`` of Eq. (24), from ``log Dx``.

    ``μ_u = Dx_u^(-2/(m-1)) / Σ_υ Dx_υ^(-2/(m-1))``; a candidate with ``Dx = 0``
    takes membership 1 and the others 0; several candidates with ``Dx = 0`` share it
    equally (the limit of the formula), so that no case gives NaN.

    Parameters
    ----------
    log_distances : ndarray of shape (n_samples, n_candidates)
        From :func:`keypoint_log_distances`.
    fuzzifier : float, default=2.0
        ``m > 1``.

    Returns
    -------
    memberships : ndarray of shape (n_samples, n_candidates)
        In [0, 1]; each row sums to one.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.primitives import superposition_memberships
    >>> log_distances = np.array([[0.0, np.log(3.0)], [-np.inf, np.log(2.0)]])
    >>> superposition_memberships(log_distances)
    array([[0.9, 0.1],
           [1. , 0. ]])
    """
    exact = np.isneginf(log_distances)
    scores = -(2.0 / (fuzzifier - 1.0)) * np.where(exact, 0.0, log_distances)
    scores -= scores.max(axis=1, keepdims=True)
    memberships = np.exp(scores)
    rows = exact.any(axis=1)
    if rows.any():
        # Eq. (24)'s special cases: the candidates exactly at a keypoint share it.
        memberships[rows] = exact[rows]
    return memberships / memberships.sum(axis=1, keepdims=True)


def superpose(candidate_outputs, memberships):
    """The superposed trajectory of Eq. (25), ``Σ_u μ_u[n] ξ[n, u]``.

    Parameters
    ----------
    candidate_outputs : ndarray of shape (n_candidates, n_samples, n_outputs)
    memberships : ndarray of shape (n_samples, n_candidates)

    Returns
    -------
    trajectory : ndarray of shape (n_samples, n_outputs)
    """
    return np.einsum("nu,uno->no", memberships, candidate_outputs)


def _fitted_rules(candidate):
    """The fitted rule set of a candidate (the ``rules_`` protocol), or None.

    A fitted estimator whose ``rules_`` is a :class:`~t2fmp_sklearn.fuzzy.RuleSet`
    predicts that rule set's reproduction (a T2FMP, a modulator, FMPEC; also
    behind a ``FrozenEstimator``, which exposes its estimator's attributes), or,
    for a pose primitive, the rules of the tangent-space outputs.
    """
    rules = fitted_rules(candidate)[0]
    return pose_primitive_parts(candidate)[0] if rules is None else rules


def _distinct_keypoints(inputs, outputs, owners):
    """Merge duplicated keypoints; reject keypoints that no trajectory can meet.

    Two keypoints at the same input conflict when an output that both fix differs.

    Returns
    -------
    inputs, outputs, owners : the keypoints without exact duplicates
    """
    if len(inputs) < 2:
        return inputs, outputs, owners
    order = np.lexsort(inputs.T[::-1])
    ordered = inputs[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    group = np.cumsum(starts) - 1
    keep = np.ones(len(order), dtype=bool)
    # A loop over the few keypoints sharing an input, not over samples.
    for g in np.flatnonzero(np.bincount(group) > 1):
        members = order[group == g]
        values = outputs[members]
        both = ~np.isnan(values[:, None, :]) & ~np.isnan(values[None, :, :])
        differ = both & (values[:, None, :] != values[None, :, :])
        if differ.any():
            a, b = np.argwhere(differ.any(axis=2))[0]
            raise ValueError(
                f"Conflicting keypoints at the input {inputs[members[a]].tolist()}: "
                f"{values[a].tolist()} and {values[b].tolist()}; no trajectory "
                "passes through both."
            )
        same = np.all(
            (values[:, None, :] == values[None, :, :])
            | (np.isnan(values[:, None, :]) & np.isnan(values[None, :, :])),
            axis=2,
        )
        # Drop a keypoint identical to an earlier one of the group.
        keep[members[np.triu(same, k=1).any(axis=0)]] = False
    return inputs[keep], outputs[keep], owners[keep]


def _modulation_params(candidate):
    """A modulator's parameters but its via-points and its primitive (of the
    estimator behind a ``FrozenEstimator``)."""
    if isinstance(candidate, FrozenEstimator):
        candidate = candidate.estimator
    params = candidate.get_params(deep=False)
    for name in (*_VIA_PARAMS, "estimator"):
        params.pop(name, None)
    return params


def _equal_params(a, b):
    """Whether two parameter dicts hold equal values (arrays element-wise)."""
    if a.keys() != b.keys():
        return False
    for name, value in a.items():
        other = b[name]
        if value is other:
            continue
        try:
            if not np.array_equal(np.asarray(value), np.asarray(other)):
                return False
        except (TypeError, ValueError):
            if value != other:
                return False
    return True


def _joint_obstacle(candidates, X, extent, same_params):
    """Why the candidates cannot be re-estimated jointly, or None if they can.

    They can when every one has ``modulate`` and ``learned_`` (a fitted
    :class:`TrajectoryModulator`, perhaps behind a ``FrozenEstimator``), their
    learned primitives give the same trajectory on the training inputs ``X`` and,
    if ``same_params``, they share their modulation parameters.
    """
    for candidate in candidates:
        if not (hasattr(candidate, "modulate") and hasattr(candidate, "learned_")):
            return f"{type(candidate).__name__} has no modulate method and learned_"
    first = candidates[0]
    learned = first.learned_.rules.predict(X)
    for candidate in candidates[1:]:
        if candidate.learned_ is first.learned_:
            continue
        gap = np.max(np.abs(candidate.learned_.rules.predict(X) - learned))
        if not gap <= _SAME_PRIMITIVE_RTOL * max(extent, np.finfo(float).tiny):
            return "their learned primitives differ"
    if same_params:
        reference = _modulation_params(first)
        if not all(
            _equal_params(_modulation_params(c), reference) for c in candidates[1:]
        ):
            return "their modulation parameters differ"
    return None


class TrajectorySuperposition(RuleBasedRegressor, _BaseComposition):
    """Superposition of candidate trajectories through all their keypoints.

    Eqs. (23)-(25) of the paper: at every input, each candidate trajectory gets a
    priority (a fuzzy membership, Eq. (24)) from the product of its distances to all
    keypoints (Eq. (23)), and the superposed trajectory is the membership-weighted
    mean of the candidates (Eq. (25)). A candidate at a keypoint takes priority 1
    there, so the superposition passes through every keypoint that a candidate passes
    through, and it is continuous. No weights are set by hand.

    Composed like scikit-learn's voting ensembles: ``estimators`` is a list of
    ``(name, estimator)``, parameters are reachable as ``name__param``, and the
    fitted candidates are in ``named_estimators_``.

    Parameters
    ----------
    estimators : list of (str, estimator)
        The candidates: regressors predicting outputs of the same shape, typically
        :class:`TrajectoryModulator` instances with different via-points (which
        become the keypoints). Cloned and fitted on the same demonstrations by
        :meth:`fit`; fitted candidates wrapped in
        :class:`sklearn.frozen.FrozenEstimator` are used as they are. When every
        fitted candidate has a ``rules_`` attribute, a
        :class:`~t2fmp_sklearn.fuzzy.RuleSet` whose reproduction is what it
        predicts (a T2FMP, a modulator, FMPEC), all of them are reproduced in one
        pass of their rules; otherwise each candidate's ``predict`` is called.
    keypoints : tuple (inputs, outputs) or None, default=None
        Further keypoints, arrays of shape (n_keypoints, n_features) and
        (n_keypoints, n_outputs) (NaN: output free). They are added to the via-points
        of the candidates that have some (``via_inputs_``, ``via_outputs_``).
        Without any keypoint the superposition is the mean of the candidates (the
        empty product of Eq. (23) is 1 for all).
    fuzzifier : float, default=2.0
        ``m`` in (1, 2] of Eq. (24): larger values blend the candidates more
        evenly. Above 2 a candidate's priority would have a cusp at its keypoint
        (``1 - μ`` behaves like ``|s - š|^(2/(m-1))``), and the superposed
        trajectory would not be C² there.
    distance : {"joint", "output"}, default="joint"
        The distance of Eq. (23). ``"output"``: ``‖ξ[n, u] - ξ̌_κ‖`` as printed;
        ``"joint"``: ``sqrt(‖ξ[n, u] - ξ̌_κ‖² + λ² ‖s[n] - š_κ‖²)``, zero only at
        the keypoint's own input, so that a candidate that is at a keypoint's
        position at another time gets no priority from it (see the module notes).
    input_scale : "auto" or float, default="auto"
        ``λ`` of the joint distance, in output units per input unit. ``"auto"``: the
        ratio of the norms of the ranges of the training outputs and inputs (for a
        time input, about the mean speed of the trajectory).
    method : {"auto", "joint", "priority"}, default="auto"
        How the candidates are combined. ``"priority"``: Eqs. (23)-(25), the
        candidates blended by their priorities (with ``distance="output"``, as
        printed). ``"joint"``: the learned primitive that every candidate
        modulates, modulated once through all the keypoints (with the first
        candidate's modulation parameters): one rule set, as smooth as a single
        re-plan; every candidate must have ``modulate`` and ``learned_``
        (:class:`TrajectoryModulator`) and the same learned primitive.
        ``"auto"``: ``"joint"`` when every candidate is a modulation of the same
        learned primitive with the same modulation parameters, else
        ``"priority"``.

    Attributes
    ----------
    estimators_ : list of estimators
        The fitted candidates.
    named_estimators_ : Bunch
        The fitted candidates by name.
    keypoint_inputs_ : ndarray of shape (n_keypoints, n_features)
        ``š_κ``.
    keypoint_outputs_ : ndarray of shape (n_keypoints, n_outputs)
        ``ξ̌_κ`` (NaN where free).
    keypoint_owners_ : ndarray of shape (n_keypoints,) of int
        The candidate each keypoint came from (-1: given in ``keypoints``).
    input_scale_ : float
        ``λ`` used (0 for ``distance="output"``).
    method_ : {"joint", "priority"}
        The combination used (``method`` with ``"auto"`` resolved).
    joint_estimator_ : TrajectoryModulator or None
        For ``method_ == "joint"``, the first candidate modulated through all the
        keypoints (what :meth:`predict` reproduces); else None.
    rules_ : Superposition or RuleSet
        The fitted model, reproduced in one way for :meth:`predict`,
        :meth:`predict_derivatives` and the exported evaluator. For
        ``"priority"``, a :class:`Superposition`: the candidates (one rule set of
        all their models when every candidate has fitted rules, else the
        candidates themselves), the keypoints and the priorities' parameters. For
        ``"joint"``, the rule set of ``joint_estimator_``.
    output_ndim_ : {1, 2}
        Dimensions of ``y`` at fit.
    transformer_ : fitted transformer or None
        For pose candidates, their common transformer: the candidates are blended
        in its space (positions and rotation vectors) and :meth:`predict` maps
        the result back to poses; :meth:`predict_derivatives` and
        :meth:`candidate_memberships` are those of the blended outputs.
    n_outputs_ : int
        Number of outputs, the same for every candidate.
    n_features_in_ : int
        Number of inputs, the same for every candidate and keypoint.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Input names (only when ``X`` at :meth:`fit` had string column names).

    See Also
    --------
    TrajectoryModulator : Candidates with via-points.
    keypoint_log_distances, superposition_memberships, superpose : The equations.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> from t2fmp_sklearn.primitives import (
    ...     TrajectoryModulator, TrajectorySuperposition)
    >>> X, y, groups = make_letter_demos("G", n_demos=6, random_state=0)
    >>> def candidate(t, position):
    ...     return TrajectoryModulator(Type2FuzzyRegressor(8, random_state=0),
    ...                                via_inputs=[[t]], via_outputs=[position])
    >>> superposition = TrajectorySuperposition(
    ...     [("early", candidate(0.5, [0.0, 0.0])),
    ...      ("late", candidate(1.5, [5.0, 5.0]))],
    ... ).fit(X, y, groups=groups)
    >>> superposition.predict([[0.5], [1.5]]).round(9) + 0.0  # + 0.0: no -0.
    array([[0., 0.],
           [5., 5.]])
    """

    _parameter_constraints: dict = {
        "estimators": [list],
        "keypoints": [tuple, list, None],
        "fuzzifier": [Interval(Real, 1.0, 2.0, closed="right")],
        "distance": [StrOptions({"joint", "output"})],
        "input_scale": [
            StrOptions({"auto"}),
            Interval(Real, 0.0, _LARGEST_SCALE, closed="neither"),
        ],
        "method": [StrOptions({"auto", "joint", "priority"})],
    }

    def __init__(
        self,
        estimators,
        *,
        keypoints=None,
        fuzzifier=2.0,
        distance="joint",
        input_scale="auto",
        method="auto",
    ):
        self.estimators = estimators
        self.keypoints = keypoints
        self.fuzzifier = fuzzifier
        self.distance = distance
        self.input_scale = input_scale
        self.method = method

    def get_params(self, deep=True):
        """Get the parameters, those of the candidates as ``name__param``.

        Parameters
        ----------
        deep : bool, default=True
            Also return the candidates and their parameters.

        Returns
        -------
        params : dict
        """
        return self._get_params("estimators", deep=deep)

    def set_params(self, **params):
        """Set parameters, a candidate by its name, or its parameters as ``name__p``.

        Parameters
        ----------
        **params : dict
            Parameters.

        Returns
        -------
        self : TrajectorySuperposition
        """
        self._set_params("estimators", **params)
        return self

    @property
    def named_estimators(self):
        """The (unfitted) candidates by name, as a :class:`~sklearn.utils.Bunch`."""
        return Bunch(**dict(self.estimators))

    def _validate_estimators(self):
        if not self.estimators or not all(
            isinstance(item, tuple | list)
            and len(item) == 2
            and isinstance(item[0], str)
            for item in self.estimators
        ):
            raise ValueError(
                "estimators must be a non-empty list of (name, estimator) tuples."
            )
        names, estimators = zip(*self.estimators, strict=True)
        self._validate_names(names)
        for estimator in estimators:
            if not hasattr(estimator, "predict"):
                raise TypeError(
                    f"Every candidate must have a predict method, got {estimator!r}."
                )
        return names, estimators

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, groups=None):
        """Fit the candidates on the demonstrations and collect the keypoints.

        Parameters
        ----------
        X, y : array-like
            The demonstrations, as for :meth:`TrajectoryModulator.fit
            <t2fmp_sklearn.primitives.TrajectoryModulator.fit>`.
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample, passed to the candidates whose ``fit``
            takes ``groups``.

        Returns
        -------
        self : TrajectorySuperposition
            The fitted superposition.

        Warns
        -----
        UserWarning
            If no candidate passes through a keypoint (within 1e-6 of the extent
            of the outputs): the superposition then misses it too.
        """
        X, y = validate_data(
            self, X, y, multi_output=True, y_numeric=True, dtype=np.float64
        )
        y = y.astype(np.float64, copy=False)  # boolean or integer outputs too
        names, estimators = self._validate_estimators()
        self.n_outputs_ = 1 if y.ndim == 1 else y.shape[1]
        fitted = []
        for estimator in estimators:
            candidate = clone(estimator)
            if groups is not None and has_fit_parameter(candidate, "groups"):
                candidate.fit(X, y, groups=groups)
            else:
                candidate.fit(X, y)
            fitted.append(candidate)
        self.estimators_ = fitted
        self.named_estimators_ = Bunch(**dict(zip(names, fitted, strict=True)))
        transformer = common_transformer(self.estimators_, y)
        y_model = y.reshape(len(y), -1)
        if transformer is not None:
            # Pose candidates (a TransformedTargetRegressor around a T2FMP, or a
            # wrapper around one) are blended in their transformer's space
            # (positions and rotation vectors at one reference rotation) and mapped
            # back to poses, so that the superposed quaternions are unit and meet
            # the keypoint poses.
            y_model = transformer.transform(y)
        n_models = y_model.shape[1]
        self._check_candidate_outputs(names, X[:1], n_models)
        self._collect_keypoints()
        extent = np.ptp(y_model, axis=0)
        self.input_scale_ = self._input_scale(X, extent)
        self.method_ = self._resolve_method(X, float(np.max(extent)))
        self.joint_estimator_ = None
        if self.method_ == "joint":
            joint = self.estimators_[0].modulate(
                self.keypoint_inputs_, self.keypoint_outputs_
            )
            self.joint_estimator_ = joint
            self._set_model(joint.rules_, y, joint.transformer_)
            return self
        model = Superposition(
            self._candidates(names, n_models),
            len(self.estimators_),
            self.keypoint_inputs_,
            model_outputs(transformer, self.keypoint_outputs_),
            self.input_scale_,
            self.fuzzifier,
        )
        self._set_model(model, y, transformer)
        self._check_reached(float(np.max(extent)))
        return self

    def _resolve_method(self, X, extent):
        """``method`` with ``"auto"`` resolved; raise if ``"joint"`` cannot apply."""
        if self.method == "priority":
            return "priority"
        reason = _joint_obstacle(self.estimators_, X, extent, self.method == "auto")
        if reason is None:
            return "joint"
        if self.method == "auto":
            return "priority"
        raise ValueError(
            f"method='joint' needs candidates that modulate one learned primitive: "
            f"{reason}. Use method='priority' (Eqs. (23)-(25)) for other candidates."
        )

    def _check_candidate_outputs(self, names, X, n_models):
        """Every candidate predicts the outputs of ``y``, one column per output."""
        for name, candidate in zip(names, self.estimators_, strict=True):
            rules = _fitted_rules(candidate)
            expected = self.n_outputs_
            if rules is not None:
                n_outputs, expected = rules.n_outputs, n_models
            else:
                prediction = np.asarray(candidate.predict(X))
                n_outputs = 1 if prediction.ndim == 1 else prediction.shape[1]
            if n_outputs != expected:
                raise ValueError(
                    f"Candidate {name!r} predicts {n_outputs} output(s), but y has "
                    f"{self.n_outputs_}: every candidate of a superposition must "
                    "predict the same outputs."
                )

    def _collect_keypoints(self):
        """The candidates' via-points and the explicit keypoints, merged."""
        n_inputs, n_outputs = self.n_features_in_, self.n_outputs_
        inputs, outputs, owners = [], [], []
        for u, candidate in enumerate(self.estimators_):
            via_inputs = getattr(candidate, "via_inputs_", None)
            via_outputs = getattr(candidate, "via_outputs_", None)
            if via_inputs is None or via_outputs is None:
                continue
            via_inputs, via_outputs = check_via_points(
                via_inputs, via_outputs, n_inputs, n_outputs
            )
            inputs.append(via_inputs)
            outputs.append(via_outputs)
            owners.append(np.full(len(via_inputs), u))
        if self.keypoints is not None:
            if len(self.keypoints) != 2:
                raise ValueError(
                    "keypoints must be a tuple (inputs, outputs), got "
                    f"{len(self.keypoints)} items."
                )
            extra_inputs, extra_outputs = check_via_points(
                *self.keypoints,
                n_inputs,
                n_outputs,
                names=("keypoints[0] (inputs)", "keypoints[1] (outputs)"),
            )
            inputs.append(extra_inputs)
            outputs.append(extra_outputs)
            owners.append(np.full(len(extra_inputs), -1))
        if not inputs:
            inputs, outputs, owners = (
                [np.empty((0, n_inputs))],
                [np.empty((0, n_outputs))],
                [np.empty(0, dtype=int)],
            )
        (
            self.keypoint_inputs_,
            self.keypoint_outputs_,
            self.keypoint_owners_,
        ) = _distinct_keypoints(
            np.concatenate(inputs), np.concatenate(outputs), np.concatenate(owners)
        )

    def _input_scale(self, X, output_extent):
        """``λ``: 0 for the printed distance, else given or from the data ranges."""
        if self.distance == "output":
            return 0.0
        if self.input_scale != "auto":
            return float(self.input_scale)
        input_norm = np.linalg.norm(np.ptp(X, axis=0))
        output_norm = np.linalg.norm(output_extent)
        if input_norm == 0.0 or output_norm == 0.0:
            return 1.0
        return float(output_norm / input_norm)

    def _candidates(self, names, n_models):
        """The candidates reproduced together: the rule set of all their models
        when every candidate has fitted rules, else the candidates themselves."""
        rules = [_fitted_rules(candidate) for candidate in self.estimators_]
        if all(r is not None and r.n_outputs == n_models for r in rules):
            return RuleSet.concatenate(rules)
        pairs = list(zip(names, self.estimators_, strict=True))
        return CandidateEstimators(pairs, n_models)

    def _check_reached(self, extent):
        """Warn about keypoints that no candidate passes through."""
        if len(self.keypoint_inputs_) == 0:
            return
        outputs = self.rules_.candidate_outputs(self.keypoint_inputs_)
        gap = np.abs(outputs - self.rules_.keypoint_outputs[None])
        gap = np.nan_to_num(gap, nan=0.0)
        missed = np.flatnonzero(gap.max(axis=2).min(axis=0) > _REACH_RTOL * extent)
        if missed.size:
            warnings.warn(
                f"No candidate passes through keypoint(s) {missed.tolist()} (inputs "
                f"{self.keypoint_inputs_[missed].tolist()}); the superposition only "
                "passes through keypoints that a candidate reaches.",
                UserWarning,
                stacklevel=3,
            )

    def candidate_memberships(self, X):
        """The priority of every candidate at inputs ``X``, Eq. (24).

        Of ``method_ == "priority"`` only: a joint re-estimation has no
        priorities (a ValueError says so).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs.

        Returns
        -------
        memberships : ndarray of shape (n_samples, n_candidates)
            Each row sums to one.
        """
        check_is_fitted(self)
        if self.method_ != "priority":
            raise ValueError(
                "This superposition was re-estimated jointly (method_='joint'): "
                "its candidates have no priorities; fit with method='priority' "
                "for those of Eq. (24)."
            )
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return self.rules_.priorities(X)
