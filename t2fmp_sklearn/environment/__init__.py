"""Environment classification on point clouds, Eqs. (26)-(29) of the paper.

Notation: a point cloud ``P`` of ``N_P`` points, ``N_E`` fuzzy clusters with centres
``e_i`` and norm-inducing matrices ``A_i``, the distance loss ``J(p)``, its mean
``η²`` over the cloud, the gain ``λ`` and the classifier ``Γ = J / (λ η²)``
(< 1 collision, > 1 free).
"""

from ._classifier import EnvironmentClassifier, distance_losses
from ._fmpec import FMPEC, FMPECConvergenceWarning
from ._path_metrics import FREE_MARGIN, regulation_report
from ._planes import CollisionPlane

__all__ = [
    "FMPEC",
    "FREE_MARGIN",
    "CollisionPlane",
    "EnvironmentClassifier",
    "FMPECConvergenceWarning",
    "distance_losses",
    "regulation_report",
]
