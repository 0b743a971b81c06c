"""FMPEC: collision avoidance of a T2FMP trajectory, Algorithm 3 of the paper.

Notation (Section III-C of the paper; ``docs/user_guide/fmpec.rst``): a T2FMP reproduces
positions ``ξ(s) ∈ R^O`` (``O`` = 2 or 3) along the evaluation inputs ``s(k)``; an
environment classifier gives ``Γ`` (Eq. (29), ``< 1`` in the collision area);
``p_o`` is a known free point (the origin), ``p_s`` the anchor of the shape-keeping
scale (both the start of the trajectory by default); ``ψ`` the plane offset.
One iteration:

- the check (Step E, and the start of Step A): the path is certified free between
  the evaluation inputs, or points in collision are found on it
  (:mod:`~t2fmp_sklearn.environment._certification`);
- Steps A-B (:mod:`~t2fmp_sklearn.environment._planes`, Eqs. (30)-(32)): the
  colliding segment ``[a, b]`` of evaluation points, its dominant rules ``L_r,ab``,
  and the plane ``Λc`` just beyond its chord, on the origin's side;
- Step C, the regulation: by default the least change of the learnt T2FMP's
  consequents that puts the colliding segments on the origin's side of their
  planes (:mod:`~t2fmp_sklearn.environment._regulation`); or, as printed, the
  consequents identified again on the demonstrations with the bounds of
  Eqs. (33)-(37) (:mod:`~t2fmp_sklearn.environment._reidentification`);
- Step D (optional, Eqs. (38)-(39), :mod:`~t2fmp_sklearn.environment._shape`):
  the original trajectory scaled about ``p_s`` by how far Step C moved the middle
  of the colliding segment.
"""

import warnings
from numbers import Integral, Real

import numpy as np
from scipy.spatial import cKDTree
from sklearn.base import MetaEstimatorMixin, clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils.validation import check_is_fitted, validate_data

from ..alignment import align_demonstrations
from ..fuzzy import RuleBasedRegressor, Type2FuzzyRegressor, refit_consequents
from ..orientation import fit_pose_primitive, join_pose_rules
from ..utils import HasMethods, Interval, StrOptions, _fit_context, check_groups
from ._certification import check_path, classifier_form, core_surface
from ._classifier import EnvironmentClassifier
from ._planes import _DEGENERATE, _memberships, colliding_runs, collision_plane
from ._regulation import MinimalRegulation, PlaneConstraint, refined_inputs
from ._reidentification import _accumulate_bounds, _bound_constraints, _demonstrations
from ._shape import _scaled_regressor, _shape_scale

#: Default ``ψ`` as a fraction of the largest width of the original trajectory.
_DEFAULT_OFFSET_FRACTION = 0.05

#: Constraint inputs of the minimal regulation per evaluation step of a segment.
_PLANE_REFINEMENT = 2

#: Two colliding runs are separate collisions (a plane each) when a point of the
#: path between them is this far from the obstacle, in units of the extent.
_SEPARATION = 0.2


class FMPECConvergenceWarning(ConvergenceWarning):
    """FMPEC stopped with the trajectory not certified free of collisions."""


class _Push:
    """Step C of an iteration, for either regulation, and the ``ω`` of Step D.

    Parameters
    ----------
    fmpec : FMPEC
        The estimator being fitted (its original T2FMP, evaluation inputs, anchor
        and ``regulation``).
    X, Y : ndarray
        The training data (the demonstrations of the paper's Step C).
    form : ClassifierForm
        The environment's Γ (:func:`classifier_form`).
    """

    def __init__(self, fmpec, X, Y, form):
        self.original = fmpec.original_estimator_
        self.inputs = fmpec.evaluation_inputs_
        self.anchor = fmpec.anchor_
        self.X, self.Y = X, Y
        self.input_range = np.stack([X.min(axis=0), X.max(axis=0)])
        self.minimal = fmpec.regulation == "minimal"
        self.obstacle = core_surface(form)
        self._obstacle_tree = cKDTree(self.obstacle)
        extent = float(np.ptp(fmpec.original_trajectory_, axis=0).max())
        self._separation = _SEPARATION * extent
        if self.minimal:
            self.regulation = MinimalRegulation(
                self.original,
                self.inputs,
                obstacle=self.obstacle,
                constraints=list(self.original.constraints or []),
                input_range=self.input_range,
            )
        else:
            self.demos = _demonstrations(self.original, X, Y)
            self.bounds = {}

    def clear(self, points):
        """Whether points are far from the obstacle (they separate collisions)."""
        if points.shape[0] == 0:
            return np.zeros(0, dtype=bool)
        return self._obstacle_tree.query(points)[0] >= self._separation

    def _plane_constraint(self, plane, check):
        """``Λc`` at the inputs of ``[a, b]`` and the collisions found between."""
        segment = self.inputs[plane.first : plane.last + 1]
        inside = (check.colliding_segments >= plane.first) & (
            check.colliding_segments < plane.last
        )
        inputs = np.vstack(
            [
                refined_inputs(segment, _PLANE_REFINEMENT),
                check.colliding_inputs[inside],
            ]
        )
        return PlaneConstraint(plane.normal, plane.offset, inputs)

    @staticmethod
    def _hits(check, trajectory):
        """The points found in collision on the checked path."""
        return np.vstack([trajectory[check.scores < 1.0], check.colliding_points])

    def regulate(self, planes, check, trajectory):
        """The regulated T2FMP under these planes and every earlier one."""
        if self.minimal:
            hits = self._hits(check, trajectory)
            for plane in planes:
                self.regulation.add(self._plane_constraint(plane, check), hits)
                hits = hits[:0]
            return self.regulation.solve()
        for plane in planes:
            _accumulate_bounds(self.bounds, plane, self.Y, self.demos)
        constraints = _bound_constraints(self.bounds, self.demos.inputs)
        return refit_consequents(
            self.original,
            self.X,
            self.Y,
            constraints=self.demos.constraints + constraints,
        )

    def shape_step(self, scale, trajectory, plane, check):
        """Step C on the current scaled model, then ``ω`` of Step D (Eq. (38)).

        The current trajectory is the original scaled by ``scale`` about ``p_s``;
        Step C regulates that model (the paper's: on the demonstrations scaled
        alike) under the current plane alone. The estimator's own constraints are
        not imposed on the scaled copy.
        """
        base = _scaled_regressor(self.original, scale, self.anchor)
        if self.minimal:
            regulation = MinimalRegulation(base, self.inputs, obstacle=self.obstacle)
            regulation.add(
                self._plane_constraint(plane, check), self._hits(check, trajectory)
            )
            pushed = regulation.solve()
        else:
            base_y = scale * (self.Y - self.anchor) + self.anchor
            bounds = {}
            _accumulate_bounds(bounds, plane, base_y, self.demos)
            pushed = refit_consequents(
                base,
                self.X,
                base_y,
                constraints=self.demos.constraints
                + _bound_constraints(bounds, self.demos.inputs),
            )
        return _shape_scale(
            trajectory,
            pushed.predict(self.inputs),
            self.anchor,
            plane.first,
            plane.last,
        )


class FMPEC(MetaEstimatorMixin, RuleBasedRegressor):
    """Fuzzy movement primitive with environmental constraints (FMPEC).

    Learns a T2FMP of positions and regulates it out of the collision area of an
    environment (Algorithm 3 of the paper, Eqs. (30)-(39)): while the reproduced path is
    not certified free of ``Γ < 1`` (Eq. (29)) between its evaluation inputs, the
    colliding segment is pushed to the origin's side of a plane ``Λc`` just beyond
    its chord (Steps A-C), or, keeping the shape, the trajectory is scaled about its
    start by how far that push moved it (Step D), until the whole path is certified
    free (Step E).

    Parameters
    ----------
    estimator : Type2FuzzyRegressor or None, default=None
        The T2FMP of the positions (cloned and fitted; the given object is never
        modified). ``None``: ``Type2FuzzyRegressor()``. Its own ``constraints`` are
        kept in every regulation. A pose primitive (a
        :class:`~sklearn.compose.TransformedTargetRegressor` around a T2FMP with a
        :class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`) is fitted to
        the poses; its regressor learns and FMPEC regulates the positions, and
        the learnt orientations are kept.
    environment : EnvironmentClassifier or None, default=None
        The collision classifier ``Γ``. With ``cloud=None`` it must be fitted and is
        used as it is (wrap it in :class:`sklearn.frozen.FrozenEstimator` to keep
        it fitted through :func:`~sklearn.base.clone`, as in a search); with a
        ``cloud``, a clone of it (of ``EnvironmentClassifier()`` when ``None``) is
        fitted to the cloud. The certificate reads its clusters, norm matrices,
        ``λη²`` and fuzzifier, so it must be an :class:`EnvironmentClassifier`.
    cloud : array-like of shape (n_points, n_outputs) or None, default=None
        The point cloud of the environment, for a clone of ``environment``.
    origin : array-like of shape (n_outputs,) or None, default=None
        The known free point ``p_o`` (robot base, depth sensor) towards which
        colliding segments are pushed. ``None``: the start of the original
        trajectory. It must be free (``Γ(p_o) >= 1``).
    keep_shape : bool, default=False
        Apply Step D (Eqs. (38)-(39)): the regulated trajectory is the original one
        scaled about ``anchor`` by ``scale_``. It needs the pushes of Step C to
        point roughly at the anchor (the defaults: origin and anchor both the
        start); pushes across the line from the anchor hardly change the scale.
    anchor : array-like of shape (n_outputs,) or None, default=None
        ``p_s``, the fixed point of the Step D scale. ``None``: the start of the
        original trajectory.
    plane_offset : float or None, default=None
        ``ψ`` of Eq. (31), in position units: how far beyond the chord of the
        colliding segment ``Λc`` lies. ``None``: 5 % of the largest width of the
        original trajectory's bounding box. When an iteration leaves the trajectory
        where it was (every new bound already met), ``ψ`` doubles for the next
        plane, up to that width.
    membership_threshold : float in (0, 1], default=0.1
        For ``regulation="paper"``: besides the dominant rules ``L_r,ab`` of the
        colliding segment (Step A), the rules whose membership reaches this value
        somewhere on the segment are regulated (their weight there would otherwise
        pull the output back), but for the rules that dominate at the start or the
        end of the trajectory. ``1.0`` regulates ``L_r,ab`` alone, as in the paper.
        Recorded in ``planes_`` in both regulations.
    max_iter : int, default=20
        Largest number of iterations (Steps A-E).
    regulation : {"minimal", "paper"}, default="minimal"
        Step C. ``"minimal"``: the learnt T2FMP is kept, and the lower and upper
        local models of its rules move by the least amount (the trajectory's
        squared deviation from the learnt one, weighted up away from the
        collisions) that puts every colliding segment on the origin's side of its
        plane, with the ends of the trajectory fixed
        (:mod:`~t2fmp_sklearn.environment._regulation`): the regulated trajectory
        is as smooth as the learnt one, and the free part stays where it was.
        ``"paper"``: Step C as printed, the consequents identified again on the
        demonstrations with the plane bounds of Eqs. (33)-(37) on the local models,
        on a clone of ``estimator`` with ``interval="clip", softening=0.0`` and
        local consequents (Eqs. (9), (12) and (15) as printed), whose trajectory
        has velocity jumps.
    consequent : {"local", "global"} or None, default=None
        Consequent estimation set on the clone of ``estimator``. ``None``: the
        estimator's own for ``regulation="minimal"``, ``"local"`` (Eq. (12) of
        the paper, so that Step C changes the regulated rules only) for
        ``regulation="paper"``; with the paper's Step C, ``"global"`` refits all
        rules together and the free ones counteract the constraints (2 of the 12
        scenes of ``benchmarks/bench_environment.py`` converged).
    evaluation_inputs : array-like of shape (n_points, n_features), int or None, \
            default=None
        The inputs along which the trajectory is reproduced and checked, in
        trajectory order; the path between consecutive inputs (the straight line
        between them in the input space) is certified too. ``None``: the inputs of
        the first demonstration in time order (the distinct rows of ``X`` of the
        smallest label of ``groups``; without ``groups``, the distinct rows of
        ``X``; sorted by the first input, then the next, so that the order of the
        rows does not matter; for a T2FMP fitted with ``time_alignment="dtw"``,
        the time stamps of its alignment's reference). An int
        ``n``: ``n`` inputs evenly spaced over the training range of a single input
        (300 in the experiments of the paper).

    Attributes
    ----------
    estimator_ : Type2FuzzyRegressor
        The regulated T2FMP, with the antecedents of ``original_estimator_``.
        ``predict`` uses it.
    rules_ : RuleSet
        The rules of ``estimator_`` (the regulated model of each output), which
        :meth:`predict` reproduces; for a pose primitive, the regulated position
        models and the learnt rotation-vector models, in the transformer's layout.
    transformer_ : fitted transformer or None
        A pose primitive's transformer, through which :meth:`predict` maps
        ``rules_`` back to poses (None otherwise).
    original_estimator_ : Type2FuzzyRegressor
        The T2FMP fitted to the demonstrations, before regulation.
    environment_ : EnvironmentClassifier
        The classifier used (``environment`` itself, or the clone fitted to
        ``cloud``).
    evaluation_inputs_ : ndarray of shape (n_points, n_features)
        The inputs of the checked trajectory.
    original_trajectory_ : ndarray of shape (n_points, n_outputs)
        The original reproduction at ``evaluation_inputs_``.
    trajectory_ : ndarray of shape (n_points, n_outputs)
        The regulated reproduction at ``evaluation_inputs_``.
    scores_ : ndarray of shape (n_points,)
        ``Γ`` at the points of ``trajectory_``.
    segment_scores_ : ndarray of shape (n_points - 1,)
        Per segment between consecutive evaluation inputs: the certified lower
        bound of ``Γ`` along it, or, where a point in collision was found on it,
        the lowest ``Γ`` found there.
    min_score_ : float
        The check of the whole path: the certified lower bound of ``Γ`` along it
        (at most ``scores_.min()``), or the lowest ``Γ`` found if a point collides.
    converged_ : bool
        ``min_score_ >= 1``: the whole regulated path, between the evaluation
        inputs too, is certified free. ``False`` comes with a
        :class:`FMPECConvergenceWarning`: the regulated trajectory collides, or
        could not be certified free, and is not a safe path.
    n_iter_ : int
        Iterations run (0 when the original path is certified free).
    planes_ : list of CollisionPlane
        The plane ``Λc`` (``β``, ``γ``, ``ε``, ``ψ``), the colliding indices ``a``
        and ``b``, and the rules of every iteration.
    scale_ : float
        The product of the ``ω`` of all iterations with ``keep_shape``, so that
        ``trajectory_ - anchor_ = scale_ * (original_trajectory_ - anchor_)``; 1.0
        without Step D.
    origin_ : ndarray of shape (n_outputs,)
        ``p_o``.
    anchor_ : ndarray of shape (n_outputs,)
        ``p_s``.
    plane_offset_ : float
        ``ψ`` of the first plane.
    n_outputs_ : int
        Number of position coordinates (2 or 3).
    n_features_in_ : int
        Number of inputs ``s`` (usually one: the time).
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the inputs, when ``X`` has string column names.

    See Also
    --------
    t2fmp_sklearn.Type2FuzzyRegressor : The T2FMP being regulated.
    t2fmp_sklearn.environment.EnvironmentClassifier : The collision classifier.
    t2fmp_sklearn.fuzzy.refit_consequents : The paper's Step C re-identification.

    Notes
    -----
    Where the printed algorithm is ambiguous (``docs/user_guide/fmpec.rst``):

    - the check is certified between evaluation inputs (the closed form of ``Γ``
      bounded on each segment, bisected in the input where the bound fails,
      :mod:`~t2fmp_sklearn.environment._certification`); a segment with a
      collision between free evaluation points counts as colliding in Step A;
    - while the colliding segments of two iterations overlap, ``β`` keeps the side
      it had, so that a segment pushed past the line of sight of ``p_o`` goes on
      instead of swinging back; the constraints of all the planes so far are kept;
    - the minimal regulation bounds the output ``ξ(s)`` (Eq. (18)) by ``Λc`` at the
      inputs of the colliding segment, the paper's bounds each local model by the
      projection of the demonstrations (Eqs. (33)-(37); coordinates with
      ``|β_r| < 0.1 max |β|`` are not bounded, and each rule's bounds are reduced
      exactly to the upper convex hull of its ``(input, bound)`` points);
    - with Step D, Step C regulates the current (scaled) T2FMP, and the result is
      the original T2FMP with its local models scaled, so that :meth:`predict`
      gives the scaled copy at any input. The estimator's own constraints are not
      imposed on the scaled copy.

    With the minimal regulation the ends of the trajectory stay where they were;
    with the paper's they move through the regulated rules' memberships there
    (the T2FMP's ends can be pinned again by via-point modulation); with Step D
    the anchor stays fixed.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier
    >>> t = np.linspace(0.0, 1.0, 100)
    >>> X = np.tile(t, 3)[:, None]
    >>> y = np.concatenate([np.c_[4 * t - 2, 0.3 * np.sin(np.pi * t) + e]
    ...                     for e in (-0.02, 0.0, 0.02)])
    >>> disk = 0.5 * make_point_cloud("disk", 1000, random_state=0)
    >>> fmpec = FMPEC(Type2FuzzyRegressor(6, random_state=0),
    ...               EnvironmentClassifier(10, random_state=0), cloud=disk,
    ...               origin=[0.0, 1.5])
    >>> fmpec.fit(X, y, groups=np.repeat([0, 1, 2], 100)).converged_
    True
    >>> bool(fmpec.environment_.score_samples(fmpec.predict(t[:, None])).min() >= 1)
    True
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict"]), None],
        "environment": [HasMethods(["score_samples"]), None],
        "cloud": ["array-like", None],
        "origin": ["array-like", None],
        "keep_shape": ["boolean"],
        "anchor": ["array-like", None],
        "plane_offset": [Interval(Real, 0.0, None, closed="neither"), None],
        "membership_threshold": [Interval(Real, 0.0, 1.0, closed="right")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "regulation": [StrOptions({"minimal", "paper"})],
        "consequent": [StrOptions({"local", "global"}), None],
        "evaluation_inputs": [
            "array-like",
            Interval(Integral, 2, None, closed="left"),
            None,
        ],
    }

    def __init__(
        self,
        estimator=None,
        environment=None,
        *,
        cloud=None,
        origin=None,
        keep_shape=False,
        anchor=None,
        plane_offset=None,
        membership_threshold=0.1,
        max_iter=20,
        regulation="minimal",
        consequent=None,
        evaluation_inputs=None,
    ):
        self.estimator = estimator
        self.environment = environment
        self.cloud = cloud
        self.origin = origin
        self.keep_shape = keep_shape
        self.anchor = anchor
        self.plane_offset = plane_offset
        self.membership_threshold = membership_threshold
        self.max_iter = max_iter
        self.regulation = regulation
        self.consequent = consequent
        self.evaluation_inputs = evaluation_inputs

    # -- validation ---------------------------------------------------------------

    def _fitted_environment(self, n_outputs):
        """The classifier ``Γ``: the fitted ``environment``, or a clone fitted to
        ``cloud``."""
        if self.cloud is not None:
            environment = self.environment
            environment = clone(
                EnvironmentClassifier() if environment is None else environment
            )
            try:
                environment.fit(self.cloud)
            except ValueError as error:
                message = f"The point cloud cannot be classified: {error}"
                raise ValueError(message) from error
        elif self.environment is None:
            raise ValueError(
                "FMPEC needs an environment: pass a fitted EnvironmentClassifier as "
                "environment, or a point cloud as cloud."
            )
        else:
            environment = self.environment
            check_is_fitted(
                environment,
                msg=(
                    "The environment is not fitted: fit it, pass cloud=... to fit a "
                    "clone here, or wrap a fitted one in "
                    "sklearn.frozen.FrozenEstimator to keep it through clone()."
                ),
            )
        if environment.n_features_in_ != n_outputs:
            raise ValueError(
                f"The environment has {environment.n_features_in_} dimensions but y "
                f"has {n_outputs} position coordinates."
            )
        classifier_form(environment)  # the certificate needs the fuzzy classifier
        return environment

    def _evaluation_inputs(self, X, groups):
        """The inputs of the checked trajectory, in trajectory order."""
        inputs = self.evaluation_inputs
        if inputs is None:
            if groups is not None:
                X = X[groups == np.unique(groups)[0]]
            # Distinct rows, sorted: time order, whatever the order of the rows.
            return np.unique(X, axis=0)
        if isinstance(inputs, Integral):
            if X.shape[1] != 1:
                raise ValueError(
                    "An int evaluation_inputs spaces inputs evenly over a single "
                    f"input; X has {X.shape[1]} features: pass the inputs instead."
                )
            return np.linspace(X.min(), X.max(), int(inputs))[:, None]
        inputs = validate_data(self, inputs, dtype=np.float64, reset=False)
        if inputs.shape[0] < 2:
            raise ValueError("evaluation_inputs needs at least 2 inputs.")
        return inputs

    def _point(self, value, default, name, n_outputs):
        """``origin`` or ``anchor`` as a finite point of the position space."""
        if value is None:
            return default.copy()
        point = np.asarray(value, dtype=np.float64).ravel()
        if point.shape != (n_outputs,) or not np.all(np.isfinite(point)):
            raise ValueError(
                f"{name} must be a finite point of {n_outputs} coordinates, got "
                f"{np.asarray(value).tolist()}."
            )
        return point

    # -- fit ------------------------------------------------------------------------

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, groups=None):
        """Learn the T2FMP of the positions and regulate it (Algorithm 3 of the paper).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs ``s`` (e.g. time), demonstrations stacked row by row.
        y : array-like of shape (n_samples, n_outputs)
            Positions ``ξ`` (2 or 3 coordinates), in the frame of the environment.
        groups : array-like of shape (n_samples,), default=None
            Demonstration of each sample (the samples of a demonstration in order):
            passed to the T2FMP (Eq. (8)), and the demonstration of the smallest
            label gives the default evaluation inputs.

        Returns
        -------
        self : FMPEC
            The fitted estimator.
        """
        # A pose primitive: FMPEC regulates its positions, keeps its orientations.
        primitive, estimator, y = fit_pose_primitive(
            self.estimator, X, y, groups
        )
        X, y, groups = self._validate_fit_data(X, y, groups)
        self.n_outputs_ = y.shape[1]
        self.environment_ = self._fitted_environment(self.n_outputs_)
        self.original_estimator_ = self._fitted_estimator(X, y, groups, estimator)
        X, y, groups = self._on_model_axis(X, y, groups)
        self.evaluation_inputs_ = self._evaluation_inputs(X, groups)
        self.original_trajectory_ = self.original_estimator_.predict(
            self.evaluation_inputs_
        )
        self._check_free_ends(self.original_trajectory_)
        start = self.original_trajectory_[0]
        self.origin_ = self._point(self.origin, start, "origin", self.n_outputs_)
        self.anchor_ = self._point(self.anchor, start, "anchor", self.n_outputs_)
        if self.environment_.score_samples(self.origin_[None])[0] < 1.0:
            raise ValueError(
                f"The origin {self.origin_.tolist()} is in the collision area "
                "(Γ < 1): FMPEC pushes trajectories towards a free point."
            )
        extent = float(np.ptp(self.original_trajectory_, axis=0).max())
        self.plane_offset_ = (
            _DEFAULT_OFFSET_FRACTION * extent
            if self.plane_offset is None
            else float(self.plane_offset)
        )
        regulated = self._regulate(X, y)
        if primitive is None:
            self._set_model(regulated, y)
        else:
            self._set_model(
                join_pose_rules(primitive, regulated), y, primitive.transformer_
            )
        return self

    def _validate_fit_data(self, X, y, groups):
        """``X``, ``y`` (2 or 3 position columns) and ``groups``, validated."""
        X, y = validate_data(
            self, X, y, multi_output=True, y_numeric=True, dtype=np.float64
        )
        if y.ndim != 2 or y.shape[1] not in (2, 3):
            raise ValueError(
                "FMPEC regulates positions: y must have 2 or 3 columns, got shape "
                f"{y.shape}."
            )
        return X, y, check_groups(groups, X.shape[0])

    def _fitted_estimator(self, X, y, groups, estimator):
        """A clone of the T2FMP fitted to the data (``consequent`` set on it)."""
        estimator = Type2FuzzyRegressor() if estimator is None else estimator
        if not isinstance(estimator, Type2FuzzyRegressor):
            raise TypeError(
                "FMPEC regulates the rules of a T2FMP: estimator must be a "
                f"Type2FuzzyRegressor, got {type(estimator).__name__}."
            )
        estimator = clone(estimator)
        if self.regulation == "paper":
            # Step C as printed: per-rule re-identification (Eq. (12)) with the
            # memberships of Eqs. (9) and (15) as printed.
            consequent = "local" if self.consequent is None else self.consequent
            estimator.set_params(consequent=consequent, interval="clip", softening=0.0)
        elif self.consequent is not None:
            estimator.set_params(consequent=self.consequent)
        return estimator.fit(X, y, groups=groups)

    def _on_model_axis(self, X, y, groups):
        """The demonstrations on the time axis of the learnt T2FMP.

        A T2FMP fitted with ``time_alignment="dtw"`` learnt the demonstrations
        aligned to its reference; the same (deterministic) alignment gives the
        default evaluation inputs (the reference's time stamps) and the data of
        the paper's Step C on that axis.
        """
        if getattr(self.original_estimator_, "alignment_reference_", None) is None:
            return X, y, groups
        aligned = align_demonstrations(X, y, groups)
        return aligned.X, aligned.y, aligned.groups

    def _check_free_ends(self, trajectory):
        """The start and end of the trajectory must be free: FMPEC keeps them."""
        scores = self.environment_.score_samples(trajectory[[0, -1]])
        for name, score in zip(("start", "end"), scores, strict=True):
            if score < 1.0:
                raise ValueError(
                    f"The {name} of the reproduced trajectory is in the collision "
                    f"area (Γ = {score:.3g} < 1); FMPEC regulates the segment between "
                    "free ends: move the demonstrations' ends or the obstacle."
                )

    def _check(self, regressor, form):
        """The certified check of a regressor's path (Step E)."""
        return check_path(regressor, self.environment_, form, self.evaluation_inputs_)

    def _regulate(self, X, Y):
        """Steps A-E of Algorithm 3, iterated at most ``max_iter`` times."""
        original = self.original_estimator_
        inputs = self.evaluation_inputs_
        form = classifier_form(self.environment_)
        context = {
            "origin": self.origin_,
            "centres": form.centers,
            "threshold": self.membership_threshold,
        }
        memberships = _memberships(original, inputs)
        push = _Push(self, X, Y, form)
        extent = float(np.ptp(self.original_trajectory_, axis=0).max())
        regressor, trajectory = original, self.original_trajectory_
        check = self._check(original, form)
        planes, n_iter, scale, stop = [], 0, 1.0, None
        offset = self.plane_offset_
        while not check.certified:
            if n_iter == self.max_iter:
                stop = f"max_iter={self.max_iter} iterations"
                break
            new = [
                collision_plane(
                    trajectory, np.array(run), memberships, context, planes, offset
                )
                for run in self._runs(check, trajectory, push)
            ]
            try:
                if self.keep_shape:
                    scale *= push.shape_step(scale, trajectory, new[0], check)
                    regressor = _scaled_regressor(original, scale, self.anchor_)
                else:
                    regressor = push.regulate(new, check, trajectory)
            except ValueError as error:  # the estimator's own constraints conflict
                stop = f"a failed constrained fit ({error})"
                break
            planes += new
            n_iter += 1
            previous, trajectory = trajectory, regressor.predict(inputs)
            check = self._check(regressor, form)
            if np.abs(trajectory - previous).max() <= _DEGENERATE * extent:
                # Every new bound was met already: push farther next time.
                if offset >= extent:
                    stop = f"{n_iter} iterations (the trajectory stopped moving)"
                    break
                offset *= 2.0
        self._set_result(regressor, trajectory, check, planes, n_iter, scale, stop)
        return regressor.rules_

    def _runs(self, check, trajectory, push):
        """``(a, b)`` of the colliding segments of this iteration (Step A).

        Separate collisions get a plane each; Step D scales the whole trajectory by
        one ``ω``, so it takes the first and last colliding points, as printed.
        """
        runs = colliding_runs(check, trajectory, push.clear)
        return [(runs[0][0], runs[-1][1])] if self.keep_shape else runs

    def _set_result(self, regressor, trajectory, check, planes, n_iter, scale, stop):
        """The fitted attributes of the regulation, and the warning of a failure."""
        self.estimator_ = regressor
        self.trajectory_ = trajectory
        self.scores_ = check.scores
        self.segment_scores_ = check.segment_scores
        self.min_score_ = check.min_score
        self.converged_ = check.certified
        self.n_iter_ = n_iter
        self.planes_ = planes
        self.scale_ = float(scale)
        if not self.converged_:
            n_points = int(np.sum(check.scores < 1.0))
            n_between = int(np.sum(check.inner))
            warnings.warn(
                f"FMPEC stopped after {stop} with {n_points} of {check.scores.size} "
                f"trajectory points in the collision area and {n_between} segments "
                "between them not certified free (lowest Γ found or certified: "
                f"{self.min_score_:.3g}): the regulated trajectory is NOT "
                "collision-free (converged_=False). Increase max_iter or "
                "plane_offset, or choose another origin.",
                FMPECConvergenceWarning,
                stacklevel=4,
            )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.single_output = False  # 2 or 3 position columns
        return tags
