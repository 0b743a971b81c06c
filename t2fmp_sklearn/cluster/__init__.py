"""Gustafson-Kessel fuzzy clustering and the fuzzy-membership mathematics it shares."""

from .._fuzzy_math import (
    fuzzy_covariances,
    fuzzy_memberships,
    norm_inducing_matrices,
    regularize_covariances,
    squared_norm_distances,
)
from ._gk import GKClustering, GKResult, gustafson_kessel

__all__ = [
    "GKClustering",
    "GKResult",
    "fuzzy_covariances",
    "fuzzy_memberships",
    "gustafson_kessel",
    "norm_inducing_matrices",
    "regularize_covariances",
    "squared_norm_distances",
]
