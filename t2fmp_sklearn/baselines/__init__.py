"""Baselines the T2FMP is compared with: GMR, KMP, and ProMP and DMP.

ProMP and DMP wrap ``movement_primitives`` (``pip install
"t2fmp-sklearn[baselines]"``), imported when they are fitted.
"""

from ._gmr import GMRRegressor
from ._kmp import KMPRegressor
from ._kmp_superposition import kmp_superpose
from ._movement_primitives import DMPRegressor, ProMPRegressor

__all__ = [
    "DMPRegressor",
    "GMRRegressor",
    "KMPRegressor",
    "ProMPRegressor",
    "kmp_superpose",
]
