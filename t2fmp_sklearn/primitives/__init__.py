"""Trajectory modulation and superposition of the T2FMP (Section III.A-B of [1]_).

- :class:`TrajectoryModulator`: via-points and end-points, Algorithm 2 (Eqs. 20-22);
- :class:`TrajectorySuperposition`: several candidate trajectories blended so that
  the result passes through all their keypoints (Eqs. 23-25).

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
"""

from ..metrics import modulation_error_scorer
from ._modulation import TrajectoryModulator
from ._reference import ModulationReference, modulation_reference
from ._rule_base import (
    AUTO_THRESHOLD_FRACTION,
    VIA_COEF,
    centre_spacing,
    nearest_rules,
    replacements,
)
from ._superposition import (
    TrajectorySuperposition,
    keypoint_log_distances,
    superpose,
    superposition_memberships,
)
from ._via_coefficients import DEFAULT_SMOOTHING, modulate_model

__all__ = [
    "AUTO_THRESHOLD_FRACTION",
    "DEFAULT_SMOOTHING",
    "VIA_COEF",
    "ModulationReference",
    "TrajectoryModulator",
    "TrajectorySuperposition",
    "centre_spacing",
    "keypoint_log_distances",
    "modulate_model",
    "modulation_error_scorer",
    "modulation_reference",
    "nearest_rules",
    "replacements",
    "superpose",
    "superposition_memberships",
]
