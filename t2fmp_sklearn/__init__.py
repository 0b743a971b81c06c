"""Type-2 Fuzzy Model-based Movement Primitives (T2FMP) as scikit-learn estimators.

Equations, algorithms and sections are numbered as in the paper, D. Sun, Q. Liao,
A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for Imitation Learning",
IEEE Transactions on Robotics.
"""

from ._lazy import attach

__version__ = "0.1.0"

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        ".cluster": ["GKClustering"],
        ".environment": ["FMPEC", "EnvironmentClassifier"],
        ".fuzzy": ["Type2FuzzyRegressor"],
        ".primitives": ["TrajectoryModulator", "TrajectorySuperposition"],
    },
    submodules=(
        "alignment",
        "baselines",
        "cluster",
        "datasets",
        "demo",
        "environment",
        "export",
        "fuzzy",
        "metrics",
        "orientation",
        "plotting",
        "primitives",
        "utils",
    ),
)
__all__ += ["__version__"]
