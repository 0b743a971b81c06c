"""Baselines the T2FMP is compared with: GMR and kernelized movement primitives."""

from ._gmr import GMRRegressor
from ._kmp import KMPRegressor
from ._kmp_superposition import kmp_superpose

__all__ = ["GMRRegressor", "KMPRegressor", "kmp_superpose"]
