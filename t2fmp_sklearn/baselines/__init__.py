"""Baselines the T2FMP is compared with: GMR and kernelized movement primitives."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._gmr": ["GMRRegressor"],
        "._kmp": ["KMPRegressor"],
        "._kmp_superposition": ["kmp_superpose"],
    },
)
