"""Trajectory metrics: the paper's Et, St, Em, smoothness as executed, shape error,
scorers."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._orientation": [
            "angular_velocity",
            "geodesic_angle",
            "mean_orientation_error",
        ],
        "._shape": ["shape_error"],
        "._scorers": [
            "get_scorer",
            "modulation_error_scorer",
            "smoothness_scorer",
            "trajectory_error_scorer",
        ],
        "._smoothness": [
            "finite_derivatives",
            "largest_acceleration_step",
            "largest_velocity_step",
            "refinement_test",
            "rms_acceleration",
            "rms_jerk",
        ],
        "._uncertainty": ["band_coverage", "winkler_score"],
        "._trajectory": [
            "demonstration_mean",
            "demonstration_median",
            "modulation_error",
            "smoothness",
            "trajectory_error",
        ],
    },
)
