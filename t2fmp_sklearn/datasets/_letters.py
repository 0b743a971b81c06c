"""Synthetic handwriting-like letter demonstrations.

Each capital letter is written as a single pen stroke whose control polygon lives in
the box [-10, 10]^2, the scale of the 2Dletters demonstrations of PbDlib. The polygon
is smoothed into a clamped cubic B-spline and resampled at constant pen speed (equal
arc-length steps). Every demonstration then gets its own random shape deformation,
timing variation and additive noise, so that a set of demonstrations has the spread
that a movement-primitive learner is meant to capture.

Notation: ``phase`` is the normalised time in [0, 1]; ``warp`` maps phase to the
fraction of the stroke's arc length already written.
"""

from numbers import Integral, Real

import numpy as np
import pandas as pd
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import BSpline
from sklearn.utils import check_random_state

from ..utils import Interval, validate_params

# One stroke per letter: rows (x, y, multiplicity). A control point repeated three
# times makes the cubic spline pass through it with a sharp corner (a pen reversal or
# a corner of a straight segment); twice gives a slightly rounded corner.
# fmt: off
_LETTER_STROKES = {
    "A": [(-8, -9, 1), (0, 8.5, 3), (8, -9, 3), (4.2, -1, 3), (-4.2, -1, 1)],
    "B": [
        (-6, -9, 1), (-6, 9, 3), (1, 9.5, 1), (6.5, 8.5, 1), (7, 3, 1),
        (2, 0, 1), (-4, 0, 2), (3, 0, 1), (9, -2, 1), (8.5, -8.5, 1),
        (2, -9.5, 1), (-6, -9, 1),
    ],
    "C": [
        (7.5, 7, 1), (4, 10.5, 1), (-4, 10.5, 1), (-9, 6, 1), (-9.5, -5, 1),
        (-4.5, -10.5, 1), (3, -10.5, 1), (7.5, -7, 1),
    ],
    "D": [
        (-6, -9, 1), (-6, 9, 3), (2, 10, 1), (8, 7, 1), (9.5, 0, 1),
        (8, -7, 1), (2, -10, 1), (-6, -9, 1),
    ],
    "E": [
        (7, 8, 1), (3, 10.5, 1), (-5, 10.5, 1), (-8, 6, 1), (-5, 1.5, 1),
        (0.5, 0.5, 2), (-6, -0.5, 1), (-9, -5.5, 1), (-5, -10.5, 1),
        (3, -10.5, 1), (8, -7, 1),
    ],
    "F": [
        (-6, -9, 1), (-6, 9, 3), (7, 9, 3), (-6, 9, 3), (-6, 0.5, 3),
        (5, 0.5, 1),
    ],
    "G": [
        (7.5, 7, 1), (4, 10.5, 1), (-4, 10.5, 1), (-9, 6, 1), (-9.5, -5, 1),
        (-4.5, -10.5, 1), (4, -10.5, 1), (8, -6, 1), (8, -1, 3), (1, -1, 1),
    ],
    "H": [
        (-6, 9, 1), (-6, -9, 3), (-6, 0, 3), (6, 0, 3), (6, 9, 3), (6, -9, 1),
    ],
    "I": [(-3, 9, 1), (3, 9, 3), (0, 9, 3), (0, -9, 3), (-3, -9, 3), (3, -9, 1)],
    "J": [
        (6, 9, 2), (6, -3, 1), (5.5, -10, 1), (-1, -10.5, 1), (-6, -8, 1),
        (-6.5, -4, 1),
    ],
    "K": [
        (-6, 9, 1), (-6, -9, 3), (-6, -1, 3), (6, 9, 3), (-4, 0, 3), (7, -9, 1),
    ],
    "L": [(-6, 9, 1), (-6, -9, 3), (7, -9, 1)],
    "M": [(-8, -9, 1), (-7, 9, 3), (0, -4, 3), (7, 9, 3), (8, -9, 1)],
    "N": [(-6, -9, 1), (-6, 9, 3), (6, -9, 3), (6, 9, 1)],
    "O": [
        (0, 9.5, 1), (-6, 10, 1), (-10, 4, 1), (-10, -5, 1), (-5, -10.5, 1),
        (4, -10.5, 1), (9.5, -5, 1), (10, 4, 1), (5, 10, 1), (-1, 9.5, 1),
    ],
    "P": [
        (-6, -9, 1), (-6, 9, 3), (1, 9.5, 1), (8, 8.5, 1), (8.5, 1.5, 1),
        (2, -0.5, 1), (-6, 0, 1),
    ],
    "Q": [
        (5, -6, 1), (9, -1, 1), (8, 7, 1), (2, 10.5, 1), (-5, 10, 1),
        (-9.5, 3, 1), (-9, -5, 1), (-4, -10, 1), (2, -10, 1), (5, -6, 2),
        (9.5, -10, 1),
    ],
    "R": [
        (-6, -9, 1), (-6, 9, 3), (1, 9.5, 1), (8, 8.5, 1), (8.5, 1.5, 1),
        (2, -0.5, 1), (-4, 0, 3), (7, -9.5, 1),
    ],
    "S": [
        (7, 7, 1), (3, 10.5, 1), (-4, 10.5, 1), (-8, 6, 1), (-4, 1.5, 1),
        (4, -1, 1), (8.5, -5, 1), (4, -10.5, 1), (-3, -10.5, 1), (-7.5, -7, 1),
    ],
    "T": [(-8, 8.5, 1), (8, 8.5, 3), (0, 8.5, 3), (0, -9, 1)],
    "U": [
        (-6, 9, 1), (-6, -3, 1), (-5.5, -10, 1), (5.5, -10, 1), (6, -3, 1),
        (6, 9, 1),
    ],
    "V": [(-7, 9, 1), (0, -9, 3), (7, 9, 1)],
    "W": [(-8, 9, 1), (-4, -9, 3), (0, 4, 3), (4, -9, 3), (8, 9, 1)],
    "X": [(-7, 9, 1), (7, -9, 3), (0, 0, 3), (7, 9, 3), (-7, -9, 1)],
    "Y": [(-7, 9, 1), (0, 1, 3), (7, 9, 3), (0, 1, 3), (0, -9, 1)],
    "Z": [(-7, 9, 1), (7, 9, 3), (-7, -9, 3), (7, -9, 1)],
}
# fmt: on

LETTERS = tuple(sorted(_LETTER_STROKES))

# Half-width of the letter box: the unit of the translation and jitter amplitudes.
_HALF_WIDTH = 10.0
# Number of cosine modes of the random log pen speed (the time warp).
_N_WARP_MODES = 2
# Bound on the absolute log pen speed of the time warp.
_MAX_LOG_SPEED = 3.0
# Fine grids for the arc-length and the time-warp integrals.
_N_DENSE = 4096


def _stroke_polygon(letter):
    """Return the unique control points of a letter and their multiplicities.

    Parameters
    ----------
    letter : str
        One of :data:`LETTERS`.

    Returns
    -------
    points : ndarray of shape (n_control, 2)
        Unique control points of the stroke, in pen order.
    multiplicity : ndarray of shape (n_control,)
        How often each point is repeated in the spline's control polygon.
    """
    rows = np.asarray(_LETTER_STROKES[letter], dtype=float)
    return rows[:, :2], rows[:, 2].astype(int)


def _clamped_bspline(control):
    """Clamped cubic B-spline on [0, 1] with uniform interior knots.

    Parameters
    ----------
    control : ndarray of shape (n_control, 2)
        Control polygon (points may be repeated); at least 2 rows.

    Returns
    -------
    spline : scipy.interpolate.BSpline
        Curve from ``control[0]`` (u = 0) to ``control[-1]`` (u = 1).
    """
    # A short polygon cannot carry a cubic: lower the degree instead of failing.
    degree = min(3, len(control) - 1)
    n_inner = len(control) - degree - 1
    knots = np.concatenate(
        [
            np.zeros(degree + 1),
            np.linspace(0.0, 1.0, n_inner + 2)[1:-1],
            np.ones(degree + 1),
        ]
    )
    return BSpline(knots, control, degree)


def _arc_length_resample(spline, arc_fraction):
    """Points of a curve at given fractions of its arc length.

    Parameters
    ----------
    spline : scipy.interpolate.BSpline
        Planar curve on the parameter interval [0, 1].
    arc_fraction : ndarray of shape (n_points,)
        Fractions in [0, 1] of the total arc length.

    Returns
    -------
    points : ndarray of shape (n_points, 2)
        Curve points at the requested arc lengths.
    """
    u_dense = np.linspace(0.0, 1.0, _N_DENSE)
    steps = np.linalg.norm(np.diff(spline(u_dense), axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    # Invert the (non-decreasing) arc length by linear interpolation, then evaluate
    # the spline exactly at the recovered parameters.
    u = np.interp(arc_fraction * arc[-1], arc, u_dense)
    return spline(u)


def _random_time_warp(phase, time_warp, normal):
    """Smooth, strictly increasing random warp of the phase onto [0, 1].

    The pen speed is ``exp(g)`` with ``g(p) = sum_k c_k cos(k pi p)`` (softly bounded
    to ``|g| < 3``); its normalised integral is the warp. For small amplitudes the
    warp moves a stroke point by about ``time_warp`` (a fraction of the duration)
    earlier or later.

    Parameters
    ----------
    phase : ndarray of shape (n_points,)
        Normalised times in [0, 1].
    time_warp : float
        Scale of the timing variation; 0 gives the identity.
    normal : ndarray of shape (_N_WARP_MODES,)
        Standard normal draws fixing the random speed profile.

    Returns
    -------
    warped : ndarray of shape (n_points,)
        Warped phase, with ``warped(0) = 0`` and ``warped(1) = 1``.
    """
    modes = np.arange(1, _N_WARP_MODES + 1)
    # Mode k alone shifts the phase by c_k / (k pi): scale so that all modes
    # together shift it by about time_warp.
    coef = time_warp * modes * np.pi * normal / np.sqrt(_N_WARP_MODES)
    fine = np.linspace(0.0, 1.0, _N_DENSE)
    log_speed = np.cos(np.pi * np.outer(fine, modes)) @ coef
    # A smooth bound on the log speed keeps the slowest pen speed within e^-6 of
    # the fastest, so the warp stays strictly increasing in floating point.
    speed = np.exp(_MAX_LOG_SPEED * np.tanh(log_speed / _MAX_LOG_SPEED))
    cumulative = cumulative_trapezoid(speed, fine, initial=0.0)
    return np.interp(phase, fine, cumulative / cumulative[-1])


def _one_demo(points, multiplicity, phase, draws, noise, time_warp, deformation):
    """Write one demonstration of a stroke.

    Parameters
    ----------
    points : ndarray of shape (n_control, 2)
        Unique control points of the letter.
    multiplicity : ndarray of shape (n_control,)
        Repetitions of each control point.
    phase : ndarray of shape (n_points,)
        Normalised times in [0, 1].
    draws : dict of ndarray
        Standard normal draws: ``"affine"`` (2, 3), ``"jitter"`` (n_control, 2),
        ``"warp"`` (_N_WARP_MODES,), ``"noise"`` (n_points, 2).
    noise, time_warp, deformation : float
        Amplitudes of the three variations.

    Returns
    -------
    positions : ndarray of shape (n_points, 2)
        Pen positions at the given phases.
    """
    # Small affine map x -> (I + deformation * Z) x + b about the box centre, and
    # independent jitter of each control point; repeated points move together so
    # the corners stay sharp.
    linear = np.eye(2) + deformation * draws["affine"][:, :2]
    shift = deformation * _HALF_WIDTH * draws["affine"][:, 2]
    jitter = 0.5 * deformation * _HALF_WIDTH * draws["jitter"]
    control = (points + jitter) @ linear.T + shift
    spline = _clamped_bspline(np.repeat(control, multiplicity, axis=0))
    arc_fraction = _random_time_warp(phase, time_warp, draws["warp"])
    return _arc_length_resample(spline, arc_fraction) + noise * draws["noise"]


@validate_params(
    {
        "letter": [str],
        "n_demos": [Interval(Integral, 1, None, closed="left")],
        "n_points": [Interval(Integral, 2, None, closed="left")],
        "noise": [Interval(Real, 0, None, closed="left")],
        "time_warp": [Interval(Real, 0, None, closed="left")],
        "deformation": [Interval(Real, 0, None, closed="left")],
        "duration": [Interval(Real, 0, None, closed="neither")],
        "random_state": ["random_state"],
        "as_frame": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_letter_demos(
    letter,
    n_demos=10,
    n_points=200,
    *,
    noise=0.05,
    time_warp=0.05,
    deformation=0.05,
    duration=2.0,
    random_state=None,
    as_frame=False,
):
    """Generate handwriting-like demonstrations of a capital letter.

    Each letter is one pen stroke, defined by a control polygon in the box
    [-10, 10]^2, smoothed into a clamped cubic B-spline and written at constant pen
    speed. Each demonstration varies in shape (a random affine map close to the
    identity plus jitter of the control points), in timing (a random smooth,
    strictly increasing warp of the phase, so the same stroke point is reached at
    different times) and by additive Gaussian noise. With all three amounts 0 the
    demonstrations are identical.

    Parameters
    ----------
    letter : str
        Capital letter to write, one of :data:`LETTERS` (A to Z).
    n_demos : int, default=10
        Number of demonstrations H.
    n_points : int, default=200
        Number of samples N per demonstration (at least 2).
    noise : float, default=0.05
        Standard deviation of the additive Gaussian noise on the positions, in
        position units (the letters are about 18 units tall). Non-negative.
    time_warp : float, default=0.05
        Scale of the timing variation, as a fraction of the duration: stroke points
        are reached about ``time_warp * duration`` earlier or later than at constant
        pen speed. The warp integrates a random positive pen speed (the fastest at
        most e^6 times the slowest), so it stays strictly increasing for any value.
        Non-negative; 0 means constant speed.
    deformation : float, default=0.05
        Relative amount of shape variation. Non-negative. The entries of the affine
        map deviate from the identity with this standard deviation; the translation
        has standard deviation ``10 * deformation`` and every control point is
        jittered with standard deviation ``5 * deformation`` (position units).
    duration : float, default=2.0
        Duration of a demonstration. Sample n has time ``n * duration / n_points``,
        so the defaults give the 0.01 time step of the 2Dletters data.
    random_state : int, RandomState instance or None, default=None
        Seed or generator for the variations; an int gives reproducible output.
    as_frame : bool, default=False
        If True, return one long-format :class:`pandas.DataFrame` instead of arrays.

    Returns
    -------
    X : ndarray of shape (n_demos * n_points, 1)
        Time column; the same grid for every demonstration.
    y : ndarray of shape (n_demos * n_points, 2)
        Pen positions (x, y).
    groups : ndarray of shape (n_demos * n_points,)
        Integer demonstration id in 0..n_demos-1. The samples of a demonstration are
        contiguous and in time order.
    frame : pandas.DataFrame
        Only if ``as_frame=True``, returned alone: columns ``demo``, ``t``, ``x``,
        ``y``, one row per sample.

    Raises
    ------
    ValueError
        If ``letter`` is not one of :data:`LETTERS`.

    See Also
    --------
    load_demonstrations : Read demonstrations in the same layout from files.

    Examples
    --------
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("G", n_demos=3, random_state=0)
    >>> X.shape, y.shape, groups.shape
    ((600, 1), (600, 2), (600,))
    >>> float(X[1, 0])
    0.01
    >>> make_letter_demos("A", n_demos=2, n_points=5, as_frame=True).columns.tolist()
    ['demo', 't', 'x', 'y']
    """
    if letter not in _LETTER_STROKES:
        raise ValueError(
            f"Unknown letter {letter!r}; available letters: {', '.join(LETTERS)}."
        )
    rng = check_random_state(random_state)
    points, multiplicity = _stroke_polygon(letter)
    time = np.arange(n_points) * (duration / n_points)
    phase = np.arange(n_points) / (n_points - 1)

    demos = []
    for _ in range(n_demos):
        # Draw every variation even when its amount is 0, so that changing one
        # amount leaves the random draws of the others unchanged.
        draws = {
            "affine": rng.standard_normal((2, 3)),
            "jitter": rng.standard_normal(points.shape),
            "warp": rng.standard_normal(_N_WARP_MODES),
            "noise": rng.standard_normal((n_points, 2)),
        }
        demos.append(
            _one_demo(points, multiplicity, phase, draws, noise, time_warp, deformation)
        )

    X = np.tile(time, n_demos)[:, np.newaxis]
    y = np.concatenate(demos, axis=0)
    groups = np.repeat(np.arange(n_demos), n_points)
    if as_frame:
        return pd.DataFrame({"demo": groups, "t": X[:, 0], "x": y[:, 0], "y": y[:, 1]})
    return X, y, groups
