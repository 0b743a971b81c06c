"""Baselines the T2FMP is compared with: GMR, KMP, HSMM, and ProMP and DMP.

ProMP and DMP wrap ``movement_primitives``, HSMM fits its HMM with ``hmmlearn``
(both ``pip install "t2fmp-sklearn[baselines]"``), imported when they are fitted.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._gmr": ["GMRRegressor"],
        "._gmr_math": [
            "ConditionalGaussians",
            "condition_gaussians",
            "gmr_derivatives",
            "gmr_predict",
        ],
        "._hsmm": ["HSMMRegressor"],
        "._kmp": ["KMPRegressor"],
        "._kmp_superposition": ["kmp_superpose"],
        "._movement_primitives": ["DMPRegressor", "ProMPRegressor"],
    },
)
