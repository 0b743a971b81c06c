"""Fitted estimators of every kind that the export and persistence tests store."""

import numpy as np
import pytest
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import (
    FMPEC,
    EnvironmentClassifier,
    GKClustering,
    TrajectoryModulator,
    TrajectorySuperposition,
    Type2FuzzyRegressor,
)
from t2fmp_sklearn.baselines import GMRRegressor, KMPRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud


@pytest.fixture(scope="package")
def letter():
    return make_letter_demos("G", n_demos=4, random_state=0)


@pytest.fixture(scope="package")
def fitted(letter):
    """``{name: (fitted estimator, query inputs)}``, one of every exported kind."""
    X, y, groups = letter
    t2fmp = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    modulator = TrajectoryModulator(Type2FuzzyRegressor(8, random_state=0)).fit(
        X, y, groups=groups
    )
    via = np.array([[0.5], [1.5]])
    modulated = modulator.modulate(via, t2fmp.predict(via) + [[1.0, -1.0], [0.5, 2]])
    late = np.array([[1.0]])
    raised = modulator.modulate(late, t2fmp.predict(late) + 2.0)
    candidates = [("up", FrozenEstimator(raised)), ("down", FrozenEstimator(modulated))]
    # Eq. (24)'s blend (a superposition file) and the joint re-estimation (a
    # rule-set file).
    superposition = TrajectorySuperposition(candidates, method="priority")
    superposition.fit(X, y, groups=groups)
    joint = TrajectorySuperposition(candidates).fit(X, y, groups=groups)
    # Two inputs (a time and a phase), three noisy demonstrations of one output
    # given as a 1-D y.
    rng = np.random.default_rng(0)
    X2 = np.tile(rng.uniform(0.0, 1.0, size=(100, 2)), (3, 1))
    y2 = np.sin(3.0 * X2[:, 0]) + X2[:, 1] ** 2 + rng.normal(0.0, 0.05, 300)
    groups2 = np.repeat([0, 1, 2], 100)
    two_inputs = Type2FuzzyRegressor(5, random_state=0).fit(X2, y2, groups=groups2)
    # An obstacle on the trajectory: FMPEC regulates the rules once.
    cloud = make_point_cloud("disk", 400, random_state=0) * 0.8 + t2fmp.predict([[1]])
    environment = EnvironmentClassifier(6, random_state=0).fit(cloud)
    fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=0), environment)
    fmpec.fit(X, y, groups=groups)
    assert fmpec.planes_  # regulated
    beyond = np.linspace(X.min() - 0.3, X.max() + 0.3, 57)[:, None]
    grid = rng.uniform(-0.2, 1.2, size=(41, 2))
    return {
        "t2fmp": (t2fmp, beyond),
        "modulator": (modulator, beyond),
        "modulated": (modulated, beyond),
        "superposition": (superposition, beyond),
        "joint_superposition": (joint, beyond),
        "two_inputs": (two_inputs, grid),
        "gmr": (GMRRegressor(5, random_state=0).fit(X, y), beyond),
        "gmr_two_inputs": (GMRRegressor(3, random_state=0).fit(X2, y2), grid),
        "fmpec": (fmpec, beyond),
        "environment": (environment, cloud),
    }


@pytest.fixture(scope="package")
def other_fitted(letter, fitted):
    """The fitted public estimators that the model file does not hold."""
    X, y, groups = letter
    return {
        "environment": fitted["environment"],
        "gk": (GKClustering(5, random_state=0).fit(np.c_[X, y]), np.c_[X, y][::7]),
        "kmp": (KMPRegressor(random_state=0).fit(X, y, groups=groups), X[::7]),
    }
