"""The DMP baseline's own steps: phase averaging, the phase-time rollout, its spline.

The DMP of ``movement_primitives`` is time-scaled: with the execution time ``τ``,
``τ² ÿ = α_y (β_y (g − y) − τ ẏ) + f(z) + c̈`` and ``τ ẏ += ċ`` (``ċ, c̈`` a
coupling term), so that on the phase ``u = t / τ`` it is the same system with
``τ = 1``. It is therefore learnt and integrated on the phase ``u ∈ [0, 1]`` and on
standardised outputs ``(y − o) / s``: the rollout is the same in any units of time
and outputs, and its number of steps depends on ``dt / τ`` only. A coupling term,
written for the training units, sees the positions ``o + s y`` and the velocities
``s ẏ / τ`` (:class:`PhaseCoupling`).
"""

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

#: Largest number of rollout steps ``τ / dt``: the rollout is integrated step by
#: step and stored (8 MB per output at this limit).
MAX_DMP_STEPS = 1_000_000
#: Largest integration substep, in phase: 2 000 substeps per rollout at least.
_MAX_INT_DT = 5e-4


def phase_average(demos, n_steps):
    """The mean of demonstrations on a common grid of their normalised phases.

    Every demonstration is mapped to its own phase ``(t − t_0) / (t_end − t_0)``
    (the sample index when it has no duration), so that demonstrations of
    different durations are averaged synchronised, stroke with stroke. Samples
    of a demonstration at the same time count by their mean.

    Parameters
    ----------
    demos : list of (ndarray of shape (n_k,), ndarray of shape (n_k, O))
        Every demonstration's times (sorted, at least two) and outputs.
    n_steps : int
        Points of the common phase grid.

    Returns
    -------
    grid : ndarray of shape (n_steps,)
        ``linspace(0, 1, n_steps)``.
    mean : ndarray of shape (n_steps, O)
    """
    grid = np.linspace(0.0, 1.0, n_steps)
    total = 0.0
    for times, outputs in demos:
        if times[-1] > times[0]:
            # Samples at the same time (stacked demonstrations) by their mean.
            times, inverse, counts = np.unique(
                times, return_inverse=True, return_counts=True
            )
            sums = np.zeros((times.size, outputs.shape[1]))
            np.add.at(sums, inverse.ravel(), outputs)
            outputs = sums / counts[:, None]
            phase = (times - times[0]) / (times[-1] - times[0])
        else:
            phase = np.linspace(0.0, 1.0, times.size)
        total = total + np.column_stack([np.interp(grid, phase, y) for y in outputs.T])
    return grid, total / len(demos)


class PhaseCoupling:
    """A coupling term of the training units, for the DMP on phase and standard units.

    Parameters
    ----------
    coupling_term : object
        With ``coupling(y, yd)`` returning a velocity and an acceleration term,
        in the training units.
    offset : ndarray of shape (n_outputs,)
    scale : float
        The outputs' standardisation ``y = offset + scale · ỹ``.
    duration : float
        ``τ``, the training time per unit of phase.
    """

    def __init__(self, coupling_term, offset, scale, duration):
        self.coupling_term = coupling_term
        self.offset, self.scale, self.duration = offset, scale, duration

    def coupling(self, y, yd):
        """The coupling term at standardised positions and phase velocities."""
        cd, cdd = self.coupling_term.coupling(
            self.offset + self.scale * y, self.scale * yd / self.duration
        )
        return np.asarray(cd) / self.scale, np.asarray(cdd) / self.scale


def integration_steps(dt, n_steps):
    """The rollout step and the integration substep, in phase.

    Parameters
    ----------
    dt : float or None
        Rollout step in phase; None: that of ``n_steps`` samples.
    n_steps : int
        Samples of the mean demonstration.

    Returns
    -------
    dt, int_dt : float

    Raises
    ------
    ValueError
        If the rollout would have more than :data:`MAX_DMP_STEPS` steps, or
        fewer than 3.
    """
    dt = 1.0 / (n_steps - 1) if dt is None else dt
    if not dt <= 0.5:
        raise ValueError(
            f"dt is {dt:.3g} of the demonstrations' duration; at most half of it "
            "is allowed (a rollout of at least 3 samples)."
        )
    if not dt * MAX_DMP_STEPS >= 1.0:
        raise ValueError(
            f"dt is {dt:.3g} of the demonstrations' duration: the rollout would "
            f"have more than {MAX_DMP_STEPS} steps. Use a dt of at least 1/"
            f"{MAX_DMP_STEPS} of the duration."
        )
    return dt, min(dt, _MAX_INT_DT)


def rollout_spline(phases, positions):
    """Breakpoints and coefficients of the not-a-knot cubic spline of a rollout.

    Parameters
    ----------
    phases : ndarray of shape (n_steps,)
    positions : ndarray of shape (n_steps, n_outputs)

    Returns
    -------
    breakpoints : ndarray of shape (n_steps,)
    coefficients : ndarray of shape (4, n_steps - 1, n_outputs)
        Of :class:`scipy.interpolate.PPoly`.
    """
    spline = CubicSpline(phases, positions, axis=0)
    return spline.x, spline.c


def evaluate_rollout(breakpoints, coefficients, phase, order):
    """The rollout spline and its phase derivatives; the ends held outside.

    Parameters
    ----------
    breakpoints, coefficients : ndarray
        Of :func:`rollout_spline`.
    phase : ndarray of shape (n_samples,)
    order : int
        Derivatives besides the value.

    Returns
    -------
    values : list of ndarray of shape (n_samples, n_outputs)
        The value and its first ``order`` phase derivatives: outside the rollout
        the end state, with zero derivatives.
    """
    spline = PPoly.construct_fast(coefficients, breakpoints, extrapolate=True)
    clamped = np.clip(phase, breakpoints[0], breakpoints[-1])
    inside = (phase >= breakpoints[0]) & (phase <= breakpoints[-1])
    values = [spline(clamped)]
    for k in range(1, order + 1):
        values.append(np.where(inside[:, None], spline(clamped, nu=k), 0.0))
    return values
