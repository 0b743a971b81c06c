"""Pose primitives in model files: the chart makes the evaluator return poses."""

import io
import json

import numpy as np
import pytest
from sklearn.compose import TransformedTargetRegressor
from sklearn.preprocessing import StandardScaler

from t2fmp_sklearn import (
    TrajectoryModulator,
    TrajectorySuperposition,
    Type2FuzzyRegressor,
)
from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.export import export_model, load_evaluator
from t2fmp_sklearn.orientation import QuaternionTangentSpace


def _pose_primitive(columns, scalar_first, X, Y, groups):
    return TransformedTargetRegressor(
        Type2FuzzyRegressor(6, random_state=0),
        transformer=QuaternionTangentSpace(columns, scalar_first=scalar_first),
        check_inverse=False,
    ).fit(X, Y, groups=groups)


@pytest.fixture(scope="module")
def poses():
    X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    # The same poses with the quaternion scalar first, interleaved with positions.
    interleaved = np.empty_like(Y)
    interleaved[:, [0, 2, 4, 6]] = Y[:, [6, 3, 4, 5]]
    interleaved[:, [1, 3, 5]] = Y[:, :3]
    primitive = _pose_primitive([3, 4, 5, 6], False, X, Y, groups)
    modulator = TrajectoryModulator(primitive).fit(X, Y, groups=groups)
    middle = np.array([[np.median(X)]])
    target = primitive.predict(middle) + [[0.05, -0.02, 0.0, 0, 0, 0, 0]]
    modulated = modulator.modulate(middle, target)
    late = np.array([[np.quantile(X, 0.9)]])
    raised = primitive.predict(late) + [[0, 0, 0.04, 0, 0, 0, 0]]
    candidates = [
        (name, TrajectoryModulator(primitive, via_inputs=at, via_outputs=to))
        for name, at, to in (("a", middle, target), ("b", late, raised))
    ]
    superposition = TrajectorySuperposition(candidates).fit(X, Y, groups=groups)
    blend = TrajectorySuperposition(candidates, method="priority")
    blend.fit(X, Y, groups=groups)
    query = np.linspace(X.min() - 0.1, X.max() + 0.1, 41)[:, None]
    return {
        "primitive": primitive,
        "scalar_first": _pose_primitive([0, 2, 4, 6], True, X, interleaved, groups),
        "modulator": modulator,
        "modulated": modulated,
        "superposition": superposition,
        "blend": blend,
        "query": query,
    }


def _evaluator(estimator):
    file = io.BytesIO()
    export_model(estimator, file)
    file.seek(0)
    return load_evaluator(file), file


@pytest.mark.parametrize(
    "name",
    ["primitive", "scalar_first", "modulator", "modulated", "superposition", "blend"],
)
def test_the_evaluator_of_a_pose_file_returns_quaternions_as_predict(poses, name):
    estimator, query = poses[name], poses["query"]
    evaluator, file = _evaluator(estimator)
    expected = estimator.predict(query)
    assert expected.shape == (len(query), 7)
    assert evaluator.n_outputs_ == 7
    np.testing.assert_allclose(evaluator.predict(query), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        evaluator.predict(query[:1]), expected[:1], rtol=0, atol=1e-12
    )
    quaternions = evaluator.predict(query)[:, estimator_quaternion(name)]
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-12)
    file.seek(0)
    with np.load(file, allow_pickle=False) as archive:
        header = json.loads(str(archive["header"]))
    assert header["version"] == 3
    assert header["chart"]["kind"] == "quaternion-tangent"


def estimator_quaternion(name):
    return [0, 2, 4, 6] if name == "scalar_first" else [3, 4, 5, 6]


def test_pose_derivatives_are_those_of_the_rules(poses):
    modulated, query = poses["modulated"], poses["query"]
    evaluator, _ = _evaluator(modulated)
    for actual, expected in zip(
        evaluator.predict_derivatives(query, order=2),
        modulated.predict_derivatives(query, order=2),
        strict=True,
    ):
        assert actual.shape[1] == 6  # positions and rotation vectors
        np.testing.assert_allclose(
            actual, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected))
        )


def test_a_transformer_without_a_chart_is_refused():
    X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    scaled = TransformedTargetRegressor(
        Type2FuzzyRegressor(4, random_state=0), transformer=StandardScaler()
    ).fit(X, Y, groups=groups)
    with pytest.raises(TypeError, match="StandardScaler"):
        export_model(scaled, io.BytesIO())
