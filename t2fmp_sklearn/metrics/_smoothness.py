"""Smoothness of a trajectory as a robot executes it: acceleration, jerk, steps.

The paper's St (:func:`~t2fmp_sklearn.metrics.smoothness`) sums squared position
steps, which a velocity jump barely changes. A controller follows the velocity and
acceleration of the trajectory, so these metrics look at them directly, by finite
differences on a sampled trajectory ``ξ(t_k)`` with a single, increasing input:

- the RMS acceleration ``sqrt(mean ‖d²ξ/dt²‖²)`` and RMS jerk
  ``sqrt(mean ‖d³ξ/dt³‖²)`` (:func:`rms_acceleration`, :func:`rms_jerk`);
- the largest change of velocity and of acceleration between two neighbouring
  samples (:func:`largest_velocity_step`, :func:`largest_acceleration_step`): on a
  C¹ trajectory the first shrinks in proportion to the sampling step, on a C²
  trajectory the second too, while a velocity (or acceleration) jump keeps its
  size however fine the sampling;
- the refinement test (:func:`refinement_test`): the same input range sampled on
  ``N`` and on ``factor · N`` points; both steps shrink about ``factor`` times for a
  C² trajectory (a ratio near 1 reveals a jump).
"""

from numbers import Integral, Real

import numpy as np
from sklearn.utils import Bunch
from sklearn.utils.validation import check_array

from ..utils import Interval, validate_params


def _check_sampled(trajectory, inputs):
    """A trajectory and its strictly increasing single input, as float arrays."""
    trajectory = check_array(
        trajectory, ensure_2d=False, dtype=np.float64, input_name="trajectory"
    )
    if trajectory.ndim == 1:
        trajectory = trajectory[:, None]
    inputs = check_array(inputs, ensure_2d=False, dtype=np.float64, input_name="inputs")
    if inputs.ndim == 2 and inputs.shape[1] == 1:
        inputs = inputs[:, 0]
    if inputs.ndim != 1 or inputs.shape[0] != trajectory.shape[0]:
        raise ValueError(
            "inputs must be one increasing input per sample of the trajectory, of "
            f"shape ({trajectory.shape[0]},); got {inputs.shape}."
        )
    if trajectory.shape[0] < 4:
        raise ValueError(
            f"A trajectory of {trajectory.shape[0]} samples has no jerk: at least 4 "
            "samples are needed."
        )
    if not np.all(np.diff(inputs) > 0.0):
        raise ValueError("inputs must be strictly increasing.")
    return trajectory, inputs


def _derivative(values, inputs):
    """Forward differences ``Δvalues / Δt`` and the midpoints of the inputs."""
    step = np.diff(inputs)
    return np.diff(values, axis=0) / step[:, None], 0.5 * (inputs[1:] + inputs[:-1])


def finite_derivatives(trajectory, inputs, order=3):
    """Velocity, acceleration and jerk of a sampled trajectory by differences.

    Each derivative is the forward difference of the previous one over the
    distance between its sample points (midpoints of the previous level), so a
    non-uniform sampling is handled.

    Parameters
    ----------
    trajectory : array-like of shape (n_samples, n_outputs) or (n_samples,)
    inputs : array-like of shape (n_samples,) or (n_samples, 1)
        Strictly increasing inputs (time stamps).
    order : int, default=3

    Returns
    -------
    derivatives : list of ndarray
        ``order`` arrays; the ``k``-th of shape (n_samples - k, n_outputs).
    """
    trajectory, inputs = _check_sampled(trajectory, inputs)
    result, values, points = [], trajectory, inputs
    for _ in range(order):
        values, points = _derivative(values, points)
        result.append(values)
    return result


def _rms(values):
    return float(np.sqrt(np.mean(np.sum(values * values, axis=1))))


def _largest_step(values):
    """``max ‖Δv‖`` between neighbouring rows."""
    return float(np.max(np.linalg.norm(np.diff(values, axis=0), axis=1)))


#: The parameter checks of the metrics of one sampled trajectory.
_sampled_metric = validate_params(
    {"trajectory": ["array-like"], "inputs": ["array-like"]},
    prefer_skip_nested_validation=True,
)


@_sampled_metric
def rms_acceleration(trajectory, inputs):
    """RMS acceleration ``sqrt(mean ‖d²ξ/dt²‖²)`` of a sampled trajectory.

    Parameters
    ----------
    trajectory : array-like of shape (n_samples, n_outputs) or (n_samples,)
    inputs : array-like of shape (n_samples,) or (n_samples, 1)
        Strictly increasing inputs (time stamps).

    Returns
    -------
    rms : float
        In output units per squared input unit.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import rms_acceleration
    >>> t = np.linspace(0, 1, 101)
    >>> round(rms_acceleration(t**2, t), 6)
    2.0
    """
    return _rms(finite_derivatives(trajectory, inputs, 2)[1])


@_sampled_metric
def rms_jerk(trajectory, inputs):
    """RMS jerk ``sqrt(mean ‖d³ξ/dt³‖²)`` of a sampled trajectory.

    Parameters
    ----------
    trajectory, inputs : array-like
        As for :func:`rms_acceleration`.

    Returns
    -------
    rms : float
        In output units per cubed input unit.

    Examples
    --------
    A cubic has a constant jerk, and an acceleration that grows linearly:

    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import rms_acceleration, rms_jerk
    >>> t = np.linspace(0, 1, 101)
    >>> [round(metric(t**3, t), 3) for metric in (rms_acceleration, rms_jerk)]
    [3.455, 6.0]
    """
    return _rms(finite_derivatives(trajectory, inputs, 3)[2])


@_sampled_metric
def largest_velocity_step(trajectory, inputs):
    """Largest change of velocity between neighbouring samples, ``max ‖Δv‖``.

    Parameters
    ----------
    trajectory, inputs : array-like
        As for :func:`rms_acceleration`.

    Returns
    -------
    step : float
        In output units per input unit.
    """
    return _largest_step(finite_derivatives(trajectory, inputs, 1)[0])


@_sampled_metric
def largest_acceleration_step(trajectory, inputs):
    """Largest change of acceleration between neighbouring samples, ``max ‖Δa‖``.

    Parameters
    ----------
    trajectory, inputs : array-like
        As for :func:`rms_acceleration`.

    Returns
    -------
    step : float
        In output units per squared input unit.
    """
    return _largest_step(finite_derivatives(trajectory, inputs, 2)[1])


@validate_params(
    {
        "predict": [callable],
        "start": [Real],
        "stop": [Real],
        "n_points": [Interval(Integral, 4, None, closed="left")],
        "factor": [Interval(Integral, 2, None, closed="left")],
    },
    prefer_skip_nested_validation=True,
)
def refinement_test(predict, start, stop, *, n_points=4000, factor=4):
    """The refinement test of smoothness on a single input range.

    ``predict`` is sampled on ``n_points`` and on ``factor · n_points`` evenly
    spaced inputs of ``[start, stop]``. On a C² trajectory the largest velocity and
    acceleration steps between neighbouring samples shrink about ``factor`` times;
    a jump of the velocity (a kink) keeps its velocity step, a jump of the
    acceleration its acceleration step.

    Parameters
    ----------
    predict : callable
        Maps inputs of shape (n, 1) to outputs of shape (n,) or (n, n_outputs),
        e.g. a fitted estimator's ``predict``.
    start, stop : float
        The input range, ``start < stop``.
    n_points : int, default=4000
    factor : int, default=4

    Returns
    -------
    result : Bunch
        ``velocity_ratio`` and ``acceleration_ratio`` (coarse step / fine step),
        ``velocity_step``, ``acceleration_step`` (on the fine grid), and the RMS
        ``acceleration`` and ``jerk`` on the fine grid.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import refinement_test
    >>> smooth = refinement_test(np.sin, 0.0, 3.0, n_points=400)
    >>> round(smooth.velocity_ratio, 1), round(smooth.acceleration_ratio, 1)
    (4.0, 4.0)
    >>> kinked = refinement_test(np.abs, -1.0, 2.0, n_points=400)
    >>> round(kinked.velocity_ratio, 1)
    1.0
    """
    if not start < stop:
        raise ValueError(f"start must be less than stop, got {start} and {stop}.")
    steps = []
    for n in (n_points, factor * n_points):
        t = np.linspace(start, stop, n)
        y = np.asarray(predict(t[:, None]), dtype=float)
        steps.append(
            (largest_velocity_step(y, t), largest_acceleration_step(y, t), y, t)
        )
    (v0, a0, _, _), (v1, a1, y, t) = steps
    return Bunch(
        velocity_ratio=_ratio(v0, v1),
        acceleration_ratio=_ratio(a0, a1),
        velocity_step=v1,
        acceleration_step=a1,
        acceleration=rms_acceleration(y, t),
        jerk=rms_jerk(y, t),
    )


def _ratio(coarse, fine):
    """``coarse / fine``, infinite for a step that vanished on the fine grid."""
    if fine == 0.0:
        return np.inf if coarse > 0.0 else 1.0
    return coarse / fine
