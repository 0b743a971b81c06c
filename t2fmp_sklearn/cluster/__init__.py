"""Gustafson-Kessel fuzzy clustering and the fuzzy-membership mathematics it shares."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        ".._fuzzy_math": [
            "fuzzy_covariances",
            "fuzzy_memberships",
            "norm_inducing_matrices",
            "regularize_covariances",
            "squared_norm_distances",
        ],
        "._gk": ["GKClustering", "GKResult", "gustafson_kessel"],
    },
)
