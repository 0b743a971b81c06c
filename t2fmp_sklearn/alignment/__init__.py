"""Demonstrations of different lengths and speeds, aligned in time.

:func:`align_demonstrations` resamples every demonstration onto the time axis of
one reference by dynamic time warping (dtaidistance, the optional ``alignment``
extra), with smooth, strictly increasing warps; the result suits any estimator.
``Type2FuzzyRegressor(time_alignment="dtw")`` runs it inside ``fit``.
"""

from ._align import REFERENCES, AlignedDemonstrations, align_demonstrations
from ._dtw import DTW_LIBRARY
from ._warps import MIN_SLOPE, monotone_warp, resample_along

__all__ = [
    "DTW_LIBRARY",
    "MIN_SLOPE",
    "REFERENCES",
    "AlignedDemonstrations",
    "align_demonstrations",
    "monotone_warp",
    "resample_along",
]
