"""Environment classification on point clouds, Eqs. (26)-(29) of the paper.

Notation: a point cloud ``P`` of ``N_P`` points, ``N_E`` fuzzy clusters with centres
``e_i`` and norm-inducing matrices ``A_i``, the distance loss ``J(p)``, its mean
``η²`` over the cloud, the gain ``λ`` and the classifier ``Γ = J / (λ η²)``
(< 1 collision, > 1 free).
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._classifier": ["EnvironmentClassifier", "distance_losses"],
        "._fmpec": ["FMPEC", "FMPECConvergenceWarning"],
        "._path_metrics": ["FREE_MARGIN", "regulation_report", "signed_clearance"],
        "._planes": ["CollisionPlane"],
    },
)
