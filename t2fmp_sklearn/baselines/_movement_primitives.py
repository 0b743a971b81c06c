"""ProMP and DMP baselines: scikit-learn estimators around ``movement_primitives``.

The probabilistic movement primitive (ProMP, [1]) and the dynamical movement
primitive (DMP, [2]) are the two primitives this field compares with most;
``movement_primitives`` [3] implements both (and the DMP obstacle coupling term
of [4]). These estimators wrap its ``ProMP`` and ``DMP`` classes: they turn
stacked, time-indexed demonstrations ``fit(X, y, groups)`` (X: one time column,
groups: the demonstration labels) into the package's calls and its outputs into
a C² trajectory of time. The package is an optional dependency, imported when
an estimator is fitted: ``pip install "t2fmp-sklearn[baselines]"``.

References
----------
.. [1] A. Paraschos, C. Daniel, J. Peters, G. Neumann, "Probabilistic movement
   primitives", NeurIPS 26, 2013.
.. [2] A. J. Ijspeert, J. Nakanishi, H. Hoffmann, P. Pastor, S. Schaal,
   "Dynamical movement primitives: learning attractor models for motor
   behaviors", Neural Computation 25(2), 328-373, 2013.
.. [3] A. Fabisch, "movement_primitives: Imitation learning of cartesian
   motion with movement primitives", Journal of Open Source Software 9(97),
   6695, 2024.
.. [4] D.-H. Park, H. Hoffmann, P. Pastor, S. Schaal, "Movement reproduction
   and obstacle avoidance with dynamic movement primitives and potential
   fields", IEEE-RAS Humanoids, 2008.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.base import clone
from sklearn.utils.validation import check_is_fitted

from ..utils import Interval
from ._base import BaselineRegressor, output_standardization
from ._dmp_math import (
    PhaseCoupling,
    evaluate_rollout,
    integration_steps,
    phase_average,
    rollout_spline,
)
from ._promp_math import (
    condition_weights,
    merge_via_points,
    promp_basis,
    promp_mean_var,
)

#: How the optional dependency is installed, for the error that names it.
_INSTALL = 'pip install "t2fmp-sklearn[baselines]"'
#: Distinct times closer than this many float steps of their magnitude have lost
#: their precision.
_RESOLUTION_STEPS = 1e4
#: Largest ``n_steps · n_outputs`` of one ProMP demonstration: ``ProMP.imitate``
#: forms dense matrices of that size squared (128 MB each at this limit).
MAX_PROMP_DEMO_SIZE = 4000
#: Largest number of ProMP weights ``n_weights_per_dim · n_outputs``: every EM
#: iteration inverts matrices of that size squared per demonstration.
MAX_PROMP_WEIGHTS = 200


def _movement_primitives():
    """The ``movement_primitives`` modules used here, imported on first use."""
    try:
        from movement_primitives import dmp, promp
    except ImportError as exc:
        raise ImportError(
            f"ProMPRegressor and DMPRegressor wrap movement_primitives: {_INSTALL}."
        ) from exc
    return promp, dmp


def _time_column(estimator, X):
    """The single time column of validated inputs, or a ValueError."""
    if X.shape[1] != 1:
        raise ValueError(
            f"{type(estimator).__name__} learns time-indexed demonstrations: X "
            f"must have one column (time), got {X.shape[1]}."
        )
    return X[:, 0]


def _demonstrations(estimator, X, Y, groups):
    """The time column, and the stacked data split into demonstrations.

    Parameters
    ----------
    estimator : ProMPRegressor or DMPRegressor
        For the error message when X is not one column.
    X : ndarray of shape (n_samples, 1)
    Y : ndarray of shape (n_samples, n_outputs)
    groups : ndarray of shape (n_samples,) or None
        None: one demonstration.

    Returns
    -------
    time : ndarray of shape (n_samples,)
    demos : list of (ndarray of shape (n_steps,), ndarray of shape (n_steps, O))
        Every demonstration's times and outputs, in time order.
    """
    time = _time_column(estimator, X)
    labels = np.zeros(time.size) if groups is None else groups
    order = np.lexsort((time, labels))
    _, starts = np.unique(labels[order], return_index=True)
    return time, [
        (time[rows], Y[rows]) for rows in np.split(order, np.sort(starts)[1:])
    ]


def _phases(times):
    """Normalised phase ``(t − t_0) / (t_end − t_0)`` of a demonstration, in [0, 1].

    A demonstration without duration gets its sample index as time.
    """
    shifted = times - times[0]
    if not shifted[-1] > 0:
        shifted = np.arange(times.size, dtype=float)
    return shifted / shifted[-1]


def _check_demonstrations(estimator, demos):
    """Refuse demonstrations without a phase: one sample, or times at the float
    resolution.

    A demonstration whose samples all have the same time is read by sample
    index. Repeated times are allowed (stacked demonstrations without
    ``groups``), but distinct times closer than 1e4 float steps of their
    magnitude have lost their precision (times with a large offset, e.g.
    ``t + 1e15`` for steps of 0.02, collapse so): their order and spacing are
    no longer the data's.
    """
    name = type(estimator).__name__
    short = [k for k, (times, _) in enumerate(demos) if times.size < 2]
    if short:
        raise ValueError(
            f"{name} learns every demonstration (group) over its own phase: each "
            f"needs at least 2 samples, but demonstration(s) {short[:5]} (in the "
            "order of their labels) have 1."
        )
    coarse = [
        k
        for k, (times, _) in enumerate(demos)
        if _time_step(times) < _RESOLUTION_STEPS * np.spacing(np.max(np.abs(times)))
    ]
    if coarse:
        raise ValueError(
            f"{name}: the times of demonstration(s) {coarse[:5]} (in the order of "
            "their labels) are spaced at the float resolution of their magnitude, "
            "so their order and spacing are lost. Times far from 0 lose precision "
            "(e.g. t + 1e15): subtract their offset."
        )


def _time_step(times):
    """The smallest positive step between the sorted times (inf if none)."""
    steps = np.diff(times)
    steps = steps[steps > 0]
    return float(np.min(steps)) if steps.size else np.inf


class ProMPRegressor(BaselineRegressor):
    """Probabilistic movement primitive (ProMP) of ``movement_primitives``.

    A ProMP [1]_ represents a trajectory as ``ξ(z) = Ψ(z)ᵀ w`` with
    normalised Gaussian basis functions ``Ψ`` of the phase ``z ∈ [0, 1]`` and
    a Gaussian distribution of the weights ``w ~ N(μ_w, Σ_w)`` learnt from the
    demonstrations (one weight vector per demonstration, by the EM of
    ``ProMP.imitate``). ``predict`` returns the mean ``Ψᵀ μ_w`` and, with
    ``return_std``, the square root of the diagonal of ``Ψᵀ Σ_w Ψ``;
    :meth:`modulate` conditions the weight distribution on via-points
    (``ProMP.condition_position``, Eqs. (5)-(6) of [1]_).

    Parameters
    ----------
    n_weights_per_dim : int, default=20
        Basis functions per output (their widths follow from their number), at
        most 200, and ``n_weights_per_dim · n_outputs`` at most 200 (see
        Notes).
    n_iter : int, default=1000
        Largest number of EM iterations of ``ProMP.imitate``.
    min_delta : float, default=1e-5
        EM stopping threshold on the change of the weight means (of the
        standardised outputs).
    via_covariance : float, default=0.0
        Default covariance ``ε I_O`` of the via-points of :meth:`modulate`; 0
        conditions on exact positions.

    Attributes
    ----------
    promp_ : movement_primitives.promp.ProMP
        The fitted (or conditioned) primitive, on the phase ``z`` and on the
        standardised outputs ``(y − output_offset_) / output_scale_``.
    output_offset_ : ndarray of shape (n_outputs,)
        Mean of the training outputs.
    output_scale_ : float
        Root mean variance of the training outputs: the primitive learns in
        this unit, so that the result does not depend on the outputs' units
        and offsets (and ``min_delta`` is relative to it).
    time_range_ : tuple of float
        ``(t_start, t_end)`` of the training inputs: ``z = (t − t_start) /
        (t_end − t_start)``.
    n_demonstrations_ : int
        Number of demonstrations (groups) learnt from.
    n_outputs_, n_features_in_, feature_names_in_
        As for :class:`GMRRegressor` (``n_features_in_`` is 1: time).

    See Also
    --------
    DMPRegressor : The dynamical movement primitive of the same package.
    KMPRegressor : Kernelized movement primitives, also conditioned on
        via-points.

    Notes
    -----
    Every demonstration is mapped to its own phase [0, 1] (the package's
    convention); queries through the range of the training times. Outside that
    range the phase is clamped to [0, 1]: the trajectory holds its start or
    end (C² within the range, only continuous at its ends). The basis is
    C^∞, so is the trajectory within the range. Every demonstration needs at
    least two samples. ``ProMP.imitate`` forms dense (n_steps·O)² matrices
    per demonstration and inverts (n_weights_per_dim·O)² ones per EM
    iteration: ``fit`` refuses a demonstration of more than 4 000
    ``n_steps·O`` (resample it) and more than 200 weights
    ``n_weights_per_dim·O``, before allocating anything. :meth:`modulate`
    conditions on all the via-points at once in a square-root (Cholesky)
    form, linear in their number. Needs ``movement_primitives``
    (``pip install "t2fmp-sklearn[baselines]"``).

    References
    ----------
    .. [1] A. Paraschos, C. Daniel, J. Peters, G. Neumann, "Probabilistic
       movement primitives", NeurIPS 26, 2013.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.baselines import ProMPRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> promp = ProMPRegressor().fit(*make_letter_demos("S", n_demos=3))
    >>> via = promp.modulate([[1.0]], [[0.0, 0.0]])
    >>> bool(np.allclose(via.predict([[1.0]]), 0.0, atol=1e-6))
    True
    """

    _parameter_constraints: dict = {
        "n_weights_per_dim": [Interval(Integral, 2, MAX_PROMP_WEIGHTS, closed="both")],
        "n_iter": [Interval(Integral, 1, None, closed="left")],
        "min_delta": [Interval(Real, 0.0, None, closed="left")],
        "via_covariance": [Interval(Real, 0.0, None, closed="left")],
    }

    def __init__(
        self, n_weights_per_dim=20, *, n_iter=1000, min_delta=1e-5, via_covariance=0.0
    ):
        self.n_weights_per_dim = n_weights_per_dim
        # The EM's stopping rule.
        self.n_iter, self.min_delta = n_iter, min_delta
        self.via_covariance = via_covariance

    def _fit(self, X, Y, groups):
        """Learn the weight distribution from the demonstrations."""
        time, demos = _demonstrations(self, X, Y, groups)
        _check_demonstrations(self, demos)
        n_outputs = Y.shape[1]
        if self.n_weights_per_dim * n_outputs > MAX_PROMP_WEIGHTS:
            raise ValueError(
                f"ProMPRegressor has n_weights_per_dim * n_outputs = "
                f"{self.n_weights_per_dim} * {n_outputs} weights; at most "
                f"{MAX_PROMP_WEIGHTS} are allowed (the EM inverts matrices of that "
                f"size squared per demonstration and iteration). Set "
                f"n_weights_per_dim to at most {MAX_PROMP_WEIGHTS // n_outputs}."
            )
        longest = max(times.size for times, _ in demos)
        if longest * n_outputs > MAX_PROMP_DEMO_SIZE:
            raise ValueError(
                f"A demonstration has {longest} samples x {n_outputs} outputs; "
                f"ProMPRegressor allows at most {MAX_PROMP_DEMO_SIZE} (ProMP.imitate "
                "forms dense matrices of that size squared). Resample the "
                f"demonstrations to at most {MAX_PROMP_DEMO_SIZE // n_outputs} "
                "samples each."
            )
        promp_module = _movement_primitives()[0]
        self.output_offset_, self.output_scale_ = output_standardization(Y)
        self.time_range_ = (float(time.min()), float(time.max()))
        self.n_demonstrations_ = len(demos)
        self.promp_ = promp_module.ProMP(n_outputs, self.n_weights_per_dim)
        self.promp_.imitate(
            [_phases(times) for times, _ in demos],
            [
                (outputs - self.output_offset_) / self.output_scale_
                for _, outputs in demos
            ],
            n_iter=self.n_iter,
            min_delta=self.min_delta,
        )
        return self

    def _phase(self, time):
        """Phase ``z`` of times, clamped to [0, 1]."""
        start, end = self.time_range_
        span = end - start if end > start else 1.0
        return np.clip((time - start) / span, 0.0, 1.0)

    def _standard_mean_var(self, X):
        """Mean and variance of the standardised outputs at validated inputs."""
        basis = promp_basis(self._phase(_time_column(self, X)), self.n_weights_per_dim)
        return promp_mean_var(basis, self.promp_.weight_mean, self.promp_.weight_cov)

    def _predict_mean(self, X):
        """``Ψᵀ μ_w`` at validated inputs, in the outputs' units."""
        mean, _ = self._standard_mean_var(X)
        return self.output_offset_ + self.output_scale_ * mean

    def _predict_mean_std(self, X):
        """``Ψᵀ μ_w`` and the square root of the diagonal of ``Ψᵀ Σ_w Ψ``."""
        mean, variance = self._standard_mean_var(X)
        return (
            self.output_offset_ + self.output_scale_ * mean,
            self.output_scale_ * np.sqrt(variance),
        )

    def modulate(self, via_inputs, via_outputs, *, via_covariance=None):
        """Condition on via-points; return a new fitted estimator.

        The weight distribution is conditioned on all the via-points at once
        (Gaussian conditioning, Eqs. (5)-(6) of the ProMP paper), in a
        square-root form solved through a Cholesky factor that is definite
        whatever the number of via-points: through many via-points, even more
        than weights, the trajectory stays bounded. Via-points at the same time
        asking the same values are merged. This estimator is not changed.

        Parameters
        ----------
        via_inputs : array-like of shape (n_via, 1)
            Via-times.
        via_outputs : array-like of shape (n_via, n_outputs)
            Desired outputs; NaN leaves an output free at that via-point (it
            is not conditioned on). A 1-D array is accepted for a single
            output.
        via_covariance : float, default=None
            ``ε`` of the via-point covariance ``ε I_O``, in squared output
            units; None uses ``self.via_covariance``. 0 asks exact positions
            (met to about 1e-5 of the predicted spread).

        Returns
        -------
        modulated : ProMPRegressor
            A fitted copy whose ``promp_`` is the conditioned primitive.

        Raises
        ------
        ValueError
            If the estimator is not fitted, a shape is wrong, an input is not
            finite, a via-point asks no output, ``via_covariance`` is negative
            or not finite, or two via-points at the same time ask different
            values of an output.
        """
        check_is_fitted(self)
        via_inputs, via_outputs = self._check_via_arrays(via_inputs, via_outputs)
        epsilon = self.via_covariance if via_covariance is None else via_covariance
        if not (np.isfinite(epsilon) and epsilon >= 0):
            raise ValueError(f"via_covariance must be finite and >= 0, got {epsilon}.")
        phases, targets = merge_via_points(
            self._phase(via_inputs[:, 0]),
            (via_outputs - self.output_offset_) / self.output_scale_,
        )
        if not np.all(np.isfinite(targets[~np.isnan(targets)])):
            raise ValueError(
                "via_outputs are too large for the outputs' scale "
                f"{self.output_scale_:.3g}."
            )
        weight_mean, weight_cov = condition_weights(
            self.promp_.weight_mean,
            self.promp_.weight_cov,
            promp_basis(phases, self.n_weights_per_dim),
            targets,
            float(epsilon) / self.output_scale_ / self.output_scale_,
        )
        modulated = clone(self)
        for name in (
            "n_features_in_",
            "n_outputs_",
            "output_ndim_",
            "time_range_",
            "output_offset_",
            "output_scale_",
            "n_demonstrations_",
        ):
            setattr(modulated, name, getattr(self, name))
        if hasattr(self, "feature_names_in_"):
            modulated.feature_names_in_ = self.feature_names_in_
        modulated.promp_ = (
            _movement_primitives()[0]
            .ProMP(self.n_outputs_, self.n_weights_per_dim)
            .from_weight_distribution(weight_mean, weight_cov)
        )
        return modulated


class DMPRegressor(BaselineRegressor):
    """Dynamical movement primitive (DMP) of ``movement_primitives``.

    A DMP [2]_ is a damped spring towards the goal ``g``, driven by a learnt
    forcing term ``f(z)`` of a decaying phase ``z``:
    ``τ² ÿ = α_y (β_y (g − y) − τ ẏ) + f(z)``. ``fit`` learns ``f`` (its
    weights, by ``DMP.imitate``) from the mean of the demonstrations over
    their normalised phase and integrates the system once
    (``DMP.open_loop``, Runge-Kutta at ``dt``); ``predict`` interpolates that
    rollout. The demonstrations' spread is not modelled: there is no
    ``return_std``.

    Parameters
    ----------
    n_weights_per_dim : int, default=50
        Basis functions of the forcing term per output.
    dt : float or None, default=None
        Sampling step of the rollout, in the training time (the integrator
        substeps at ``min(dt, 5e-4 τ)``, ``τ`` the duration); None: the
        mean step of the demonstrations. The rollout may have at most 1e6
        steps: ``fit`` refuses a ``dt`` below ``τ / 1e6`` before integrating.
    alpha_y : float, default=25.0
        Damping gain ``α_y`` of the transformation system.
    beta_y : float, default=6.25
        Spring gain ``β_y`` (``α_y / 4``: critically damped).
    regularization : float, default=0.0
        Ridge coefficient of the forcing-term regression.

    Attributes
    ----------
    weights_ : ndarray of shape (n_outputs, n_weights_per_dim)
        Weights of the forcing term, on the phase and the standardised
        outputs (:meth:`primitive` builds the ``movement_primitives`` DMP).
    start_, goal_ : ndarray of shape (n_outputs,)
        Start and goal of the standardised mean demonstration.
    output_offset_ : ndarray of shape (n_outputs,)
        Mean of the training outputs.
    output_scale_ : float
        Root mean variance of the training outputs (the unit of the fit).
    rollout_ : tuple of ndarray
        ``(times, positions)`` of the integrated trajectory, shapes
        (n_steps,) and (n_steps, n_outputs), in the training units.
    rollout_breakpoints_ : ndarray of shape (n_steps,)
        Phases of the rollout's samples, from 0 to 1.
    rollout_coef_ : ndarray of shape (4, n_steps - 1, n_outputs)
        Coefficients of the cubic spline of the standardised rollout
        (:class:`scipy.interpolate.PPoly`) that :meth:`predict` evaluates.
    time_range_ : tuple of float
        ``(t_start, t_end)`` of the training inputs.
    dt_, int_dt_ : float
        The rollout step and the integration substep, in phase.
    n_outputs_, n_features_in_, feature_names_in_
        As for :class:`GMRRegressor` (``n_features_in_`` is 1: time).

    See Also
    --------
    ProMPRegressor : The probabilistic movement primitive of the same package.

    Notes
    -----
    The DMP is a numerically integrated system: its rollout is a sequence of
    samples, not a function of time. ``predict`` returns the not-a-knot cubic
    spline through them (:class:`scipy.interpolate.CubicSpline`), C² in time
    (its third derivative is piecewise constant); outside the rollout it
    holds the end state (start before, goal after; zero derivatives), like
    ProMPRegressor. Every demonstration is mapped to its own normalised
    phase ``(t − t_0) / (t_end − t_0)`` and resampled onto a common phase
    grid of their mean length (linear interpolation), and the mean over
    them spans the training time range: demonstrations of different
    durations are averaged synchronised, as ProMPRegressor learns them. The
    DMP is time-scaled, so it is learnt and integrated on the phase and on
    standardised outputs: the result is the same in any units and offsets of
    time and outputs (e.g. ``X * 1e150``, ``X + 1e15``). :meth:`avoid`
    integrates again with a coupling term (e.g. the package's obstacle
    avoidance), which sees the training units. The fitted estimator holds
    arrays only, so it is saved by skops as well as by pickle. Needs
    ``movement_primitives`` (``pip install "t2fmp-sklearn[baselines]"``).

    References
    ----------
    .. [2] A. J. Ijspeert, J. Nakanishi, H. Hoffmann, P. Pastor, S. Schaal,
       "Dynamical movement primitives: learning attractor models for motor
       behaviors", Neural Computation 25(2), 328-373, 2013.

    Examples
    --------
    >>> from t2fmp_sklearn.baselines import DMPRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("S", n_demos=3)
    >>> DMPRegressor().fit(X, y, groups).predict(X[:3]).shape
    (3, 2)
    """

    _parameter_constraints: dict = {
        "n_weights_per_dim": [Interval(Integral, 2, None, closed="left")],
        "dt": [Interval(Real, 0.0, None, closed="neither"), None],
        "alpha_y": [Interval(Real, 0.0, None, closed="neither")],
        "beta_y": [Interval(Real, 0.0, None, closed="neither")],
        "regularization": [Interval(Real, 0.0, None, closed="left")],
    }

    def __init__(
        self,
        n_weights_per_dim=50,
        *,
        dt=None,
        alpha_y=25.0,
        beta_y=6.25,
        regularization=0.0,
    ):
        self.n_weights_per_dim = n_weights_per_dim
        self.dt = dt
        # The gains of the spring-damper.
        self.alpha_y, self.beta_y = alpha_y, beta_y
        self.regularization = regularization

    def _fit(self, X, Y, groups):
        """Learn the forcing term from the phase-mean demonstration, integrate."""
        time, demos = _demonstrations(self, X, Y, groups)
        _check_demonstrations(self, demos)
        start, end = float(time.min()), float(time.max())
        duration = end - start
        if not np.isfinite(duration):
            raise ValueError(
                "The training times span more than the float range; rescale X."
            )
        # Times without duration are read as sample indices (phase per sample).
        self.time_range_ = (start, end)
        n_steps = max(3, round(np.mean([np.unique(t).size for t, _ in demos])))
        dt = None if self.dt is None else self.dt / (duration if duration > 0 else 1.0)
        self.dt_, self.int_dt_ = integration_steps(dt, n_steps)
        self.output_offset_, self.output_scale_ = output_standardization(Y)
        grid, mean = phase_average(
            [(t, (y - self.output_offset_) / self.output_scale_) for t, y in demos],
            n_steps,
        )
        dmp = self._new_dmp()
        dmp.imitate(grid, mean, regularization_coefficient=self.regularization)
        self.weights_ = dmp.get_weights().reshape(Y.shape[1], -1).copy()
        self.start_, self.goal_ = np.array(dmp.start_y), np.array(dmp.goal_y)
        for name, value in self._rollout(dmp, None).items():
            setattr(self, name, value)
        return self

    def _new_dmp(self):
        """An unfitted ``movement_primitives`` DMP on the phase, of these settings."""
        return _movement_primitives()[1].DMP(
            self.n_outputs_,
            execution_time=1.0,
            dt=self.dt_,
            n_weights_per_dim=self.n_weights_per_dim,
            int_dt=self.int_dt_,
            alpha_y=self.alpha_y,
            beta_y=self.beta_y,
        )

    def primitive(self):
        """The fitted DMP as a ``movement_primitives.dmp.DMP``.

        It runs on the phase ``u = (t − t_start) / τ`` in [0, 1] and on the
        standardised outputs ``(y − output_offset_) / output_scale_``.

        Returns
        -------
        dmp : movement_primitives.dmp.DMP
            A new object; changing it does not change this estimator.
        """
        check_is_fitted(self)
        dmp = self._new_dmp()
        dmp.set_weights(self.weights_.ravel())
        dmp.configure(start_y=self.start_.copy(), goal_y=self.goal_.copy())
        return dmp

    def _duration(self):
        """``τ``: the training time per unit of phase (1 without duration)."""
        start, end = self.time_range_
        return end - start if end > start else 1.0

    def _rollout(self, dmp, coupling_term):
        """Integrate the DMP (with a coupling term): the rollout's fitted attributes."""
        if coupling_term is not None:
            coupling_term = PhaseCoupling(
                coupling_term, self.output_offset_, self.output_scale_, self._duration()
            )
        phases, positions = dmp.open_loop(coupling_term=coupling_term)
        # The integrator may step once past the phase 1: the rollout ends there.
        within = phases <= 1.0 + 1e-9
        phases, positions = phases[within], positions[within]
        if not np.all(np.isfinite(positions)):
            raise ValueError(
                "The DMP rollout diverged (non-finite positions); lower the gains "
                "or check the coupling term."
            )
        breakpoints, coefficients = rollout_spline(phases, positions)
        return {
            "rollout_breakpoints_": breakpoints,
            "rollout_coef_": coefficients,
            "rollout_": (
                self.time_range_[0] + phases * self._duration(),
                self.output_offset_ + self.output_scale_ * positions,
            ),
        }

    def avoid(self, coupling_term):
        """The trajectory integrated with a coupling term; a new fitted estimator.

        Parameters
        ----------
        coupling_term : object
            A ``movement_primitives`` coupling term (``coupling(y, yd)``
            returning a velocity and an acceleration), e.g.
            ``movement_primitives.dmp.CouplingTermObstacleAvoidance2D(obstacle)``
            (the potential field of [4] in ``movement_primitives``), in the
            training units (positions, and velocities per unit of time).

        Returns
        -------
        coupled : DMPRegressor
            A fitted copy whose rollout includes the coupling term.
        """
        check_is_fitted(self)
        if not callable(getattr(coupling_term, "coupling", None)):
            raise TypeError(
                "coupling_term must have a coupling(y, yd) method, got "
                f"{type(coupling_term).__name__}."
            )
        coupled = clone(self)
        for name in (
            "n_features_in_",
            "n_outputs_",
            "output_ndim_",
            "time_range_",
            "weights_",
            "start_",
            "goal_",
            "output_offset_",
            "output_scale_",
            "dt_",
            "int_dt_",
        ):
            setattr(coupled, name, getattr(self, name))
        if hasattr(self, "feature_names_in_"):
            coupled.feature_names_in_ = self.feature_names_in_
        for name, value in self._rollout(self.primitive(), coupling_term).items():
            setattr(coupled, name, value)
        return coupled

    def _rollout_values(self, X, order):
        """The rollout spline and its time derivatives at validated inputs."""
        phase = (_time_column(self, X) - self.time_range_[0]) / self._duration()
        values = evaluate_rollout(
            self.rollout_breakpoints_, self.rollout_coef_, phase, order
        )
        scale = self.output_scale_
        return [self.output_offset_ + scale * values[0]] + [
            scale * (derivative / self._duration() ** k)
            for k, derivative in enumerate(values[1:], start=1)
        ]

    def _predict_mean(self, X):
        """The spline of the rollout at validated inputs (the ends held)."""
        return self._rollout_values(X, 0)[0]

    def _predict_mean_std(self, X):
        raise ValueError(
            "DMPRegressor has no predictive distribution: return_std must be False."
        )

    def _derivatives(self, X, order):
        """The spline and its time derivatives, shaped as the other baselines'."""
        values = self._rollout_values(X, order)
        return [values[0]] + [
            derivative.reshape(derivative.shape + (1,) * k)
            for k, derivative in enumerate(values[1:], start=1)
        ]
