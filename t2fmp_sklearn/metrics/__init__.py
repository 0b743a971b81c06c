"""Trajectory metrics: the paper's Et, St, Em, smoothness as executed, shape error,
scorers."""

from ._scorers import (
    get_scorer,
    modulation_error_scorer,
    smoothness_scorer,
    trajectory_error_scorer,
)
from ._shape import shape_error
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
    "demonstration_mean",
    "demonstration_median",
    "finite_derivatives",
    "get_scorer",
    "largest_acceleration_step",
    "largest_velocity_step",
    "modulation_error",
    "modulation_error_scorer",
    "refinement_test",
    "rms_acceleration",
    "rms_jerk",
    "shape_error",
    "smoothness",
    "smoothness_scorer",
    "trajectory_error",
    "trajectory_error_scorer",
]
