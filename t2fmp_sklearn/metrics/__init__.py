"""Trajectory metrics: the paper's Et, St, Em, smoothness as executed, scorers."""

from ._orientation import angular_velocity, geodesic_angle, mean_orientation_error
from ._scorers import (
    get_scorer,
    modulation_error_scorer,
    smoothness_scorer,
    trajectory_error_scorer,
)
from ._smoothness import (
    finite_derivatives,
    largest_acceleration_step,
    largest_velocity_step,
    refinement_test,
    rms_acceleration,
    rms_jerk,
)
from ._trajectory import (
    demonstration_mean,
    demonstration_median,
    modulation_error,
    smoothness,
    trajectory_error,
)

__all__ = [
    "angular_velocity",
    "demonstration_mean",
    "demonstration_median",
    "finite_derivatives",
    "geodesic_angle",
    "get_scorer",
    "largest_acceleration_step",
    "largest_velocity_step",
    "mean_orientation_error",
    "modulation_error",
    "modulation_error_scorer",
    "refinement_test",
    "rms_acceleration",
    "rms_jerk",
    "smoothness",
    "smoothness_scorer",
    "trajectory_error",
    "trajectory_error_scorer",
]
