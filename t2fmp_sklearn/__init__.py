"""Type-2 Fuzzy Model-based Movement Primitives (T2FMP) as scikit-learn estimators.

Equations, algorithms and sections are numbered as in the paper, D. Sun, Q. Liao,
A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for Imitation Learning",
IEEE Transactions on Robotics.
"""

from .cluster import GKClustering
from .environment import FMPEC, EnvironmentClassifier
from .fuzzy import Type2FuzzyRegressor
from .primitives import TrajectoryModulator, TrajectorySuperposition

__version__ = "0.1.0"

__all__ = [
    "FMPEC",
    "EnvironmentClassifier",
    "GKClustering",
    "TrajectoryModulator",
    "TrajectorySuperposition",
    "Type2FuzzyRegressor",
    "__version__",
]
