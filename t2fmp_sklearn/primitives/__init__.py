"""Trajectory modulation and superposition of the T2FMP (Section III.A-B of [1]_).

- :class:`TrajectoryModulator`: via-points and end-points, Algorithm 2 (Eqs. 20-22);
- :class:`TrajectorySuperposition`: several candidate trajectories blended so that
  the result passes through all their keypoints (Eqs. 23-25).

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "..metrics": ["modulation_error_scorer"],
        "._modulation": ["LearnedPrimitive", "TrajectoryModulator"],
        "._reference": ["ModulationReference", "modulation_reference"],
        "._rule_base": [
            "AUTO_THRESHOLD_FRACTION",
            "VIA_COEF",
            "centre_spacing",
            "nearest_rules",
            "replacements",
        ],
        "._superposed": ["CandidateEstimators", "Superposition"],
        "._superposition": [
            "TrajectorySuperposition",
            "keypoint_log_distances",
            "superpose",
            "superposition_memberships",
        ],
        "._via_coefficients": ["DEFAULT_SMOOTHING", "modulate_model"],
    },
)
