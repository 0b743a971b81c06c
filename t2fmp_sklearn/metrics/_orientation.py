"""Orientation metrics: the geodesic angle between orientations, angular velocity.

The distance between two orientations is the angle of the rotation that takes one
to the other, ``θ = ‖log(R_a⁻¹ R_b)‖ ∈ [0, π]`` (the geodesic distance on the
rotations); it is the same for ``q`` and ``-q``.
"""

import numpy as np
from scipy.spatial.transform import Rotation
from sklearn.utils.validation import check_array


def _quaternions(values, name):
    values = check_array(values, dtype=np.float64, ensure_2d=False)
    values = np.atleast_2d(values)
    if values.shape[1] != 4:
        raise ValueError(
            f"{name} must hold quaternions of 4 components per row, got shape "
            f"{values.shape}."
        )
    return values


def geodesic_angle(quaternions_true, quaternions_pred, *, scalar_first=False):
    """The angle of the rotation between two orientations, row by row.

    Parameters
    ----------
    quaternions_true : array-like of shape (n_samples, 4)
        Reference orientations, quaternions of any sign and non-zero norm.
    quaternions_pred : array-like of shape (n_samples, 4)
        Compared orientations.
    scalar_first : bool, default=False
        Whether the scalar part comes first (``(w, x, y, z)``).

    Returns
    -------
    angles : ndarray of shape (n_samples,)
        In radians, in ``[0, π]``.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import geodesic_angle
    >>> half = np.sqrt(0.5)
    >>> np.degrees(geodesic_angle([[0, 0, 0, 1], [0, 0, 0, 1]],
    ...                           [[0, 0, half, half], [0, 0, 0, -1]])).round(6)
    array([90.,  0.])
    """
    a = Rotation.from_quat(
        _quaternions(quaternions_true, "quaternions_true"), scalar_first=scalar_first
    )
    b = Rotation.from_quat(
        _quaternions(quaternions_pred, "quaternions_pred"), scalar_first=scalar_first
    )
    if len(a) != len(b):
        raise ValueError(
            f"quaternions_true has {len(a)} rows and quaternions_pred {len(b)}."
        )
    return (a.inv() * b).magnitude()


def mean_orientation_error(quaternions_true, quaternions_pred, *, scalar_first=False):
    """The mean geodesic angle between two orientation trajectories, in degrees.

    Parameters
    ----------
    quaternions_true, quaternions_pred : array-like of shape (n_samples, 4)
        As :func:`geodesic_angle`.
    scalar_first : bool, default=False
        Whether the scalar part comes first.

    Returns
    -------
    error : float
        ``mean(θ)`` in degrees.
    """
    angles = geodesic_angle(
        quaternions_true, quaternions_pred, scalar_first=scalar_first
    )
    return float(np.degrees(angles.mean()))


def angular_velocity(times, quaternions, *, scalar_first=False):
    """Angular velocity of an orientation trajectory by finite differences.

    ``ω_k = log(R_k⁻¹ R_{k+1}) / (t_{k+1} - t_k)`` in the body frame, at the
    midpoints of the samples: a rotation vector rate, the same for any sign of the
    quaternions, whose steps shrink on a refined grid when the orientation is C¹.

    Parameters
    ----------
    times : array-like of shape (n_samples,)
        Strictly increasing sample times.
    quaternions : array-like of shape (n_samples, 4)
        Orientations.
    scalar_first : bool, default=False
        Whether the scalar part comes first.

    Returns
    -------
    omega : ndarray of shape (n_samples - 1, 3)
        In radians per unit of time.
    """
    times = check_array(times, dtype=np.float64, ensure_2d=False).ravel()
    rotations = Rotation.from_quat(
        _quaternions(quaternions, "quaternions"), scalar_first=scalar_first
    )
    steps = np.diff(times)
    if len(times) != len(rotations) or len(times) < 2 or np.any(steps <= 0):
        raise ValueError(
            "times must be strictly increasing, one per quaternion, at least two."
        )
    relative = rotations[:-1].inv() * rotations[1:]
    return relative.as_rotvec() / steps[:, None]
