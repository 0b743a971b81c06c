"""Demonstrations of different lengths and speeds, aligned in time.

:func:`align_demonstrations` resamples every demonstration onto the time axis of
one reference by dynamic time warping (dtaidistance, the optional ``alignment``
extra), with smooth, strictly increasing warps; the result suits any estimator.
``Type2FuzzyRegressor(time_alignment="dtw")`` runs it inside ``fit``.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._align": ["REFERENCES", "AlignedDemonstrations", "align_demonstrations"],
        "._dtw": ["DTW_LIBRARY"],
        "._warps": ["MIN_SLOPE", "monotone_warp", "resample_along"],
    },
)
