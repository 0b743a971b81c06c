"""The chart of a pose primitive in a model file: rotation vectors to quaternions.

A pose primitive's rules reproduce positions and the rotation vectors ``v`` of
its orientations at a reference rotation ``q̄`` (a fitted
:class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`); its ``predict``
returns the unit quaternions ``q̄ ⊗ exp(v/2)``. :class:`PoseChart` is that map in
NumPy alone, so that the evaluator of a pose file returns what ``predict`` does.
"""

import numpy as np

from .._rotvec import rotvec_axis_length


def _quaternion_product(p, q):
    """Hamilton products ``p ⊗ q`` of quaternions ``(x, y, z, w)``, row by row."""
    pv, pw = p[..., :3], p[..., 3:]
    qv, qw = q[..., :3], q[..., 3:]
    vector = pw * qv + qw * pv + np.cross(pv, qv)
    scalar = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    return np.concatenate([vector, scalar], axis=-1)


def _exp_half(rotvecs):
    """Unit quaternions ``exp(v/2)`` ``(x, y, z, w)`` of rotation vectors.

    Lengths are taken with scaling (no overflow of a huge finite vector; one
    that overflows counts 0) and reduced modulo 4π, over which ``exp(v/2)`` is
    periodic, as the transformer does.
    """
    axis, length = rotvec_axis_length(rotvecs)
    return np.concatenate([np.sin(0.5 * length) * axis, np.cos(0.5 * length)], axis=1)


class PoseChart:
    """Map a rule set's outputs (positions, rotation vector) to poses.

    Parameters
    ----------
    reference : ndarray of shape (4,)
        ``q̄`` as ``(x, y, z, w)``, the unit quaternion of the reference rotation.
    quaternion_columns : sequence of 4 int
        The quaternion's columns in a pose (scalar last, or first with
        ``scalar_first``).
    scalar_first : bool
    n_outputs : int
        Outputs of the rules; a pose has one more.
    """

    def __init__(self, reference, quaternion_columns, scalar_first, n_outputs):
        self.reference = np.asarray(reference, dtype=np.float64)
        self.quaternion = np.asarray(quaternion_columns, dtype=int)
        self.scalar_first = bool(scalar_first)
        self.n_poses = int(n_outputs) + 1
        others = np.setdiff1d(np.arange(self.n_poses), self.quaternion)
        before = int(np.sum(others < self.quaternion.min()))
        # The rotation vector takes the place of the first quaternion column.
        self.tangent = np.arange(before, before + 3)
        self.positions = others
        self.kept = np.setdiff1d(np.arange(n_outputs), self.tangent)

    def poses(self, outputs):
        """Poses of the rules' outputs, shape (n_samples, n_outputs + 1)."""
        rotations = _quaternion_product(
            self.reference, _exp_half(outputs[:, self.tangent])
        )
        if self.scalar_first:
            rotations = np.roll(rotations, 1, axis=1)
        poses = np.empty((outputs.shape[0], self.n_poses))
        poses[:, self.positions] = outputs[:, self.kept]
        poses[:, self.quaternion] = rotations
        return poses
