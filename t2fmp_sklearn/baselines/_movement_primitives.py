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
from scipy.interpolate import CubicSpline
from sklearn.base import clone
from sklearn.utils import gen_batches
from sklearn.utils.validation import check_is_fitted

from ..utils import Interval
from ._base import BaselineRegressor

#: How the optional dependency is installed, for the error that names it.
_INSTALL = 'pip install "t2fmp-sklearn[baselines]"'
#: Query times per batch of ProMP covariance predictions (its covariance of a
#: batch is (n_dims·batch)² floats).
_PROMP_BATCH = 512
#: Variance given to an output left free (NaN) at a ProMP via-point, relative
#: to the largest predicted variance: it then carries no information.
_FREE_OUTPUT_VARIANCE = 1e8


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
    """Time shifted to start at 0 (``movement_primitives`` scales by the end).

    A demonstration without duration gets its sample index as time.
    """
    shifted = times - times[0]
    return shifted if shifted[-1] > 0 else np.arange(times.size, dtype=float)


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
        Basis functions per output (their widths follow from their number).
    n_iter : int, default=1000
        Largest number of EM iterations of ``ProMP.imitate``.
    min_delta : float, default=1e-5
        EM stopping threshold on the change of the weight means.
    via_covariance : float, default=0.0
        Default covariance ``ε I_O`` of the via-points of :meth:`modulate`; 0
        conditions on exact positions.

    Attributes
    ----------
    promp_ : movement_primitives.promp.ProMP
        The fitted (or conditioned) primitive, on the phase ``z``.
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
    C^∞, so is the trajectory within the range. ``ProMP.imitate`` forms dense
    (n_steps·O)² matrices per demonstration: use it on sampled demonstrations
    of some hundred points. Needs ``movement_primitives``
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
        "n_weights_per_dim": [Interval(Integral, 2, None, closed="left")],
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
        promp_module = _movement_primitives()[0]
        self.time_range_ = (float(time.min()), float(time.max()))
        self.n_demonstrations_ = len(demos)
        self.promp_ = promp_module.ProMP(Y.shape[1], self.n_weights_per_dim)
        self.promp_.imitate(
            [_phases(times) for times, _ in demos],
            [outputs for _, outputs in demos],
            n_iter=self.n_iter,
            min_delta=self.min_delta,
        )
        return self

    def _phase(self, time):
        """Phase ``z`` of times, clamped to [0, 1]."""
        start, end = self.time_range_
        span = end - start if end > start else 1.0
        return np.clip((time - start) / span, 0.0, 1.0)

    def _evaluate(self, X, method):
        """A ``ProMP`` trajectory method at validated inputs, batch by batch.

        ``movement_primitives`` divides the phases it is given by their largest
        value: a phase 1 is appended to every batch and its row dropped.
        """
        phase = self._phase(_time_column(self, X))
        rows = []
        for batch in gen_batches(phase.size, _PROMP_BATCH):
            anchored = np.append(phase[batch], 1.0)
            rows.append(getattr(self.promp_, method)(anchored)[:-1])
        return np.concatenate(rows).reshape(phase.size, self.n_outputs_)

    def _predict_mean(self, X):
        """``Ψᵀ μ_w`` at validated inputs."""
        return self._evaluate(X, "mean_trajectory")

    def _predict_mean_std(self, X):
        """``Ψᵀ μ_w`` and the square root of the diagonal of ``Ψᵀ Σ_w Ψ``."""
        return self._predict_mean(X), np.sqrt(self._evaluate(X, "var_trajectory"))

    def modulate(self, via_inputs, via_outputs, *, via_covariance=None):
        """Condition on via-points; return a new fitted estimator.

        The weight distribution is conditioned on every via-point in turn
        (``ProMP.condition_position``: Gaussian conditioning, Eqs. (5)-(6) of
        the ProMP paper, so the order does not matter). This estimator is not changed.

        Parameters
        ----------
        via_inputs : array-like of shape (n_via, 1)
            Via-times.
        via_outputs : array-like of shape (n_via, n_outputs)
            Desired outputs; NaN leaves an output free at that via-point (it
            gets a variance 1e8 times the largest predicted one). A 1-D array
            is accepted for a single output.
        via_covariance : float, default=None
            ``ε`` of the via-point covariance ``ε I_O``; None uses
            ``self.via_covariance``.

        Returns
        -------
        modulated : ProMPRegressor
            A fitted copy whose ``promp_`` is the conditioned primitive.
        """
        check_is_fitted(self)
        via_inputs, via_outputs = self._check_via_arrays(via_inputs, via_outputs)
        phases = self._phase(via_inputs[:, 0])
        epsilon = self.via_covariance if via_covariance is None else via_covariance
        if not (np.isfinite(epsilon) and epsilon >= 0):
            raise ValueError(f"via_covariance must be finite and >= 0, got {epsilon}.")
        free = np.isnan(via_outputs)
        _, std = self._predict_mean_std(via_inputs)
        free_variance = _FREE_OUTPUT_VARIANCE * max(float(np.max(std)) ** 2, 1.0)
        promp = self.promp_
        for phase, outputs, loose in zip(phases, via_outputs, free, strict=True):
            promp = promp.condition_position(
                np.where(loose, 0.0, outputs),
                y_cov=np.diag(np.where(loose, free_variance, epsilon)),
                t=phase,
                t_max=1.0,
            )
        modulated = clone(self)
        for name in ("n_features_in_", "n_outputs_", "output_ndim_", "time_range_"):
            setattr(modulated, name, getattr(self, name))
        modulated.n_demonstrations_ = self.n_demonstrations_
        modulated.promp_ = promp
        return modulated


def _rollout(dmp, coupling_term, time_range):
    """The DMP integrated (with a coupling term) and the cubic spline of it."""
    times, positions = dmp.open_loop(coupling_term=coupling_term)
    times = times + time_range[0]
    return (times, positions), CubicSpline(times, positions, axis=0)


class DMPRegressor(BaselineRegressor):
    """Dynamical movement primitive (DMP) of ``movement_primitives``.

    A DMP [2]_ is a damped spring towards the goal ``g``, driven by a learnt
    forcing term ``f(z)`` of a decaying phase ``z``:
    ``τ² ÿ = α_y (β_y (g − y) − τ ẏ) + f(z)``. ``fit`` learns ``f`` (its
    weights, by ``DMP.imitate``) from the pointwise mean of the
    demonstrations and integrates the system once (``DMP.open_loop``, Runge-
    Kutta at ``dt``); ``predict`` interpolates that rollout. The
    demonstrations' spread is not modelled: there is no ``return_std``.

    Parameters
    ----------
    n_weights_per_dim : int, default=50
        Basis functions of the forcing term per output.
    dt : float or None, default=None
        Sampling step of the rollout (the integrator substeps at
        ``min(dt, 1e-3)``); None: the mean step of the demonstrations.
    alpha_y : float, default=25.0
        Damping gain ``α_y`` of the transformation system.
    beta_y : float, default=6.25
        Spring gain ``β_y`` (``α_y / 4``: critically damped).
    regularization : float, default=0.0
        Ridge coefficient of the forcing-term regression.

    Attributes
    ----------
    dmp_ : movement_primitives.dmp.DMP
        The fitted primitive (time shifted to start at 0).
    rollout_ : tuple of ndarray
        ``(times, positions)`` of the integrated trajectory, shapes
        (n_steps,) and (n_steps, n_outputs), in the training time.
    rollout_spline_ : scipy.interpolate.CubicSpline
        The cubic spline of the rollout that :meth:`predict` evaluates.
    time_range_ : tuple of float
        ``(t_start, t_end)`` of the training inputs.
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
    (its third derivative is piecewise constant); outside the rollout the
    end pieces extend. The demonstrations are averaged pointwise after
    resampling each onto a common grid of their mean length (linear
    interpolation in time). :meth:`avoid` integrates again with a coupling
    term (e.g. the package's obstacle avoidance). Needs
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
        """Learn the forcing term from the mean demonstration and integrate."""
        time, demos = _demonstrations(self, X, Y, groups)
        start, end = float(time.min()), float(time.max())
        n_steps = max(3, round(np.mean([times.size for times, _ in demos])))
        grid = np.linspace(start, end, n_steps) if end > start else np.arange(n_steps)
        mean = np.mean(
            [
                np.column_stack([np.interp(grid, t, y) for y in outputs.T])
                for t, outputs in demos
            ],
            axis=0,
        )
        phases = grid - grid[0]
        dt = float(phases[1]) if self.dt is None else self.dt
        self.dmp_ = _movement_primitives()[1].DMP(
            Y.shape[1],
            execution_time=float(phases[-1]),
            dt=dt,
            n_weights_per_dim=self.n_weights_per_dim,
            int_dt=min(dt, 1e-3),
            alpha_y=self.alpha_y,
            beta_y=self.beta_y,
        )
        self.dmp_.imitate(phases, mean, regularization_coefficient=self.regularization)
        self.time_range_ = (float(grid[0]), float(grid[-1]))
        self.rollout_, self.rollout_spline_ = _rollout(
            self.dmp_, None, self.time_range_
        )
        return self

    def avoid(self, coupling_term):
        """The trajectory integrated with a coupling term; a new fitted estimator.

        Parameters
        ----------
        coupling_term : object
            A ``movement_primitives`` coupling term (``coupling(y, yd)``
            returning a velocity and an acceleration), e.g.
            ``movement_primitives.dmp.CouplingTermObstacleAvoidance2D(obstacle)``
            (the potential field of [4] in ``movement_primitives``).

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
        for name in ("n_features_in_", "n_outputs_", "output_ndim_", "time_range_"):
            setattr(coupled, name, getattr(self, name))
        coupled.dmp_ = self.dmp_
        coupled.rollout_, coupled.rollout_spline_ = _rollout(
            self.dmp_, coupling_term, self.time_range_
        )
        return coupled

    def _predict_mean(self, X):
        """The spline of the rollout at validated inputs."""
        return self.rollout_spline_(_time_column(self, X))

    def _predict_mean_std(self, X):
        raise ValueError(
            "DMPRegressor has no predictive distribution: return_std must be False."
        )

    def _derivatives(self, X, order):
        """The spline and its time derivatives, shaped as the other baselines'."""
        time = _time_column(self, X)
        result = [self.rollout_spline_(time)]
        for k in range(1, order + 1):
            derivative = self.rollout_spline_(time, nu=k)
            result.append(derivative.reshape(derivative.shape + (1,) * k))
        return result
