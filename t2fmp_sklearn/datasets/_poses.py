"""Pose demonstrations: a letter written in a plane in 3-D by a turning tool.

A pose table has one row per sample: the position ``(x, y, z)`` and the unit
quaternion ``(qx, qy, qz, qw)`` of the tool (scalar last, as scipy's
:class:`~scipy.spatial.transform.Rotation`), with the time and the demonstration
of the row apart, as for the letters.
"""

from numbers import Integral, Real

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation
from sklearn.utils import check_random_state

from ..utils import Interval, validate_params
from ._letters import LETTERS, make_letter_demos
from ._loaders import _check_finite, _resolve

#: Column names of a pose table: time, demonstration, position, quaternion.
POSE_COLUMNS = ("t", "demo", "x", "y", "z", "qx", "qy", "qz", "qw")

# The writing plane: tilted by these Euler angles (degrees) and lifted by 5 units.
_PLANE_EULER = ("xy", [30.0, -20.0])
_PLANE_OFFSET = np.array([0.0, 0.0, 5.0])


def _tool_rotations(phase, yaw, tilt, demo_draws):
    """The tool orientations of one demonstration along its phase in [0, 1].

    The tool turns about the plane's normal by ``yaw`` degrees in all
    (smoothstep-timed) and nods about its own x axis by ``tilt`` degrees; each
    demonstration scales the turn and adds a constant small rotation of its own.
    """
    scale, offset = demo_draws
    smooth = phase * phase * (3.0 - 2.0 * phase)
    turn = Rotation.from_euler("z", scale * yaw * (smooth - 0.5)[:, None], degrees=True)
    nod = Rotation.from_euler("x", tilt * np.sin(np.pi * phase)[:, None], degrees=True)
    plane = Rotation.from_euler(*_PLANE_EULER, degrees=True)
    return plane * turn * nod * Rotation.from_rotvec(offset)


@validate_params(
    {
        "letter": [str],
        "n_demos": [Interval(Integral, 1, None, closed="left")],
        "n_points": [Interval(Integral, 2, None, closed="left")],
        "yaw": [Interval(Real, 0.0, None, closed="left")],
        "tilt": [Interval(Real, 0.0, None, closed="left")],
        "orientation_variation": [Interval(Real, 0.0, None, closed="left")],
        "orientation_noise": [Interval(Real, 0.0, None, closed="left")],
        "random_signs": ["boolean"],
        "noise": [Interval(Real, 0.0, None, closed="left")],
        "duration": [Interval(Real, 0.0, None, closed="neither")],
        "random_state": ["random_state"],
        "as_frame": ["boolean"],
    },
    prefer_skip_nested_validation=True,
)
def make_pose_demos(
    letter="S",
    n_demos=8,
    n_points=200,
    *,
    yaw=230.0,
    tilt=20.0,
    orientation_variation=0.5,
    orientation_noise=0.3,
    random_signs=False,
    noise=0.05,
    duration=2.0,
    random_state=None,
    as_frame=False,
):
    """Generate 6-DoF demonstrations: a letter written in a plane with a turning tool.

    The positions are those of :func:`make_letter_demos` (a letter in the box
    [-10, 10]^2) placed in a plane tilted in 3-D; the tool turns about the plane's
    normal by ``yaw`` degrees over the stroke and nods by ``tilt`` degrees about its
    own x axis half-way. Every demonstration scales the turn by ``1 + ε`` (``ε``
    of standard deviation ``orientation_variation / yaw``, relative) and adds a
    constant rotation of its own (``orientation_variation`` degrees per axis);
    every sample gets a random rotation of ``orientation_noise`` degrees per axis.

    Parameters
    ----------
    letter : str, default="S"
        One of :data:`~t2fmp_sklearn.datasets.LETTERS`.
    n_demos : int, default=8
        Number of demonstrations.
    n_points : int, default=200
        Samples per demonstration.
    yaw : float, default=230.0
        Total turn about the plane's normal, in degrees (``±yaw/2`` from the
        middle of the stroke).
    tilt : float, default=20.0
        Largest nod about the tool's x axis, in degrees.
    orientation_variation : float, default=0.5
        Variation between demonstrations, in degrees.
    orientation_noise : float, default=0.3
        Per-sample noise, in degrees per axis.
    random_signs : bool, default=False
        Multiply every quaternion by a random sign (the same orientations, as a
        recording that does not keep the sign continuous gives them).
    noise : float, default=0.05
        Position noise, as in :func:`make_letter_demos`.
    duration : float, default=2.0
        Duration of each demonstration.
    random_state : int, RandomState instance or None, default=None
        Seed.
    as_frame : bool, default=False
        Return one table with the columns :data:`POSE_COLUMNS` instead.

    Returns
    -------
    X : ndarray of shape (n_demos * n_points, 1)
        Time.
    Y : ndarray of shape (n_demos * n_points, 7)
        ``x, y, z, qx, qy, qz, qw``, unit quaternions.
    groups : ndarray of shape (n_demos * n_points,)
        Demonstration of each row.
    frame : pandas.DataFrame
        Only with ``as_frame``, instead of the three arrays.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.datasets import make_pose_demos
    >>> X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    >>> X.shape, Y.shape, np.unique(groups).tolist()
    ((600, 1), (600, 7), [0, 1, 2])
    >>> bool(np.allclose(np.linalg.norm(Y[:, 3:], axis=1), 1.0))
    True
    """
    if letter not in LETTERS:
        raise ValueError(f"letter must be one of {sorted(LETTERS)}, got {letter!r}.")
    rng = check_random_state(random_state)
    X, planar, groups = make_letter_demos(
        letter, n_demos, n_points, noise=noise, duration=duration, random_state=rng
    )
    plane = Rotation.from_euler(*_PLANE_EULER, degrees=True)
    positions = plane.apply(np.column_stack([planar, np.zeros(len(planar))]))
    positions += _PLANE_OFFSET
    # The phase of the turn runs from 0 at the first sample to 1 at the last.
    phase = (X[:, 0] - X[:, 0].min()) / np.ptp(X[:, 0])
    relative = orientation_variation / yaw if yaw > 0 else 0.0
    quaternions = np.empty((len(X), 4))
    for demo in range(n_demos):  # a loop over demonstrations, not samples
        rows = groups == demo
        draws = (
            1.0 + relative * rng.standard_normal(),
            np.radians(orientation_variation) * rng.standard_normal(3),
        )
        rotations = _tool_rotations(phase[rows], yaw, tilt, draws)
        jitter = np.radians(orientation_noise) * rng.standard_normal((rows.sum(), 3))
        quaternions[rows] = (rotations * Rotation.from_rotvec(jitter)).as_quat()
    if random_signs:
        quaternions *= rng.choice([-1.0, 1.0], size=(len(X), 1))
    Y = np.column_stack([positions, quaternions])
    if as_frame:
        return pd.DataFrame(
            np.column_stack([X[:, 0], groups, Y]), columns=list(POSE_COLUMNS)
        ).astype({"demo": int})
    return X, Y, groups


def load_pose_table(
    source,
    *,
    time_column="t",
    group_column="demo",
    position_columns=("x", "y", "z"),
    quaternion_columns=("qx", "qy", "qz", "qw"),
):
    """Load pose demonstrations from a CSV file or a table with named columns.

    Parameters
    ----------
    source : str, os.PathLike or pandas.DataFrame
        A ``.csv`` file (a relative name not found is also looked up in
        ``$T2FMP_DATA_DIR``) or a table, one row per sample.
    time_column : str, default="t"
        The input column.
    group_column : str or None, default="demo"
        The demonstration of each row (None: one demonstration).
    position_columns : sequence of str, default=("x", "y", "z")
        Position columns (may be empty).
    quaternion_columns : sequence of 4 str, default=("qx", "qy", "qz", "qw")
        The quaternion columns, in the order the table stores them.

    Returns
    -------
    X : ndarray of shape (n_samples, 1)
    Y : ndarray of shape (n_samples, n_positions + 4)
        Positions, then the quaternion as stored.
    groups : ndarray of shape (n_samples,)

    Raises
    ------
    ValueError
        If a named column is missing, a value is not finite, or there are not 4
        quaternion columns.

    Examples
    --------
    >>> from t2fmp_sklearn.datasets import load_pose_table, make_pose_demos
    >>> X, Y, groups = load_pose_table(make_pose_demos(n_demos=2, as_frame=True))
    >>> Y.shape
    (400, 7)
    """
    if isinstance(source, pd.DataFrame):
        frame, name = source, "the table"
    else:
        path = _resolve(source, "pose table")
        try:
            frame = pd.read_csv(path)
        except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as exc:
            raise ValueError(f"{path}: not a readable CSV file ({exc}).") from exc
        name = str(path)
    quaternion_columns = list(quaternion_columns)
    if len(quaternion_columns) != 4:
        raise ValueError(
            f"quaternion_columns must name 4 columns, got {quaternion_columns!r}."
        )
    wanted = [time_column, *position_columns, *quaternion_columns]
    if group_column is not None:
        wanted.append(group_column)
    missing = [column for column in wanted if column not in frame.columns]
    if missing:
        raise ValueError(
            f"{name}: no column(s) {missing}; the table has {list(frame.columns)}."
        )
    X = frame[[time_column]].to_numpy(dtype=float)
    Y = frame[[*position_columns, *quaternion_columns]].to_numpy(dtype=float)
    _check_finite(X, f"the column {time_column!r}", name)
    _check_finite(Y, "the pose columns", name)
    if group_column is None:
        groups = np.zeros(len(frame), dtype=int)
    else:
        groups = frame[group_column].to_numpy()
    return X, Y, groups
