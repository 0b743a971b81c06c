"""Rotation vectors as an axis and a length, in NumPy alone.

Shared by the orientation chart (:mod:`t2fmp_sklearn.orientation`) and the
evaluator of pose files (:mod:`t2fmp_sklearn.export`), which must not import SciPy.
"""

import numpy as np


def rotvec_axis_length(rotvecs):
    """Unit axes and lengths, reduced modulo 4π, of rotation vectors.

    ``exp(v/2)`` is 4π-periodic along any direction, so the reduction changes
    neither the rotation nor the sign of its quaternion. Lengths are taken with
    scaling: a huge finite vector does not overflow, and one whose length
    overflows counts 0.

    Parameters
    ----------
    rotvecs : ndarray of shape (n, 3)

    Returns
    -------
    axis : ndarray of shape (n, 3)
        Unit vectors (zero for a zero vector).
    length : ndarray of shape (n, 1)
        In [0, 4π).
    """
    scale = np.max(np.abs(rotvecs), axis=1, keepdims=True)
    direction = rotvecs / np.where(scale == 0.0, 1.0, scale)
    unit_norm = np.linalg.norm(direction, axis=1, keepdims=True)
    with np.errstate(over="ignore"):
        length = scale * unit_norm
    length = np.fmod(np.where(np.isfinite(length), length, 0.0), 4.0 * np.pi)
    return direction / np.where(unit_norm == 0.0, 1.0, unit_norm), length
