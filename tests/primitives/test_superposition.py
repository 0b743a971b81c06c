"""Tests of TrajectorySuperposition: Eqs. (23)-(25) and the joint distance."""

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.dummy import DummyRegressor
from sklearn.frozen import FrozenEstimator
from sklearn.linear_model import LinearRegression
from sklearn.model_selection import GridSearchCV, KFold

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import refinement_test
from t2fmp_sklearn.primitives import (
    TrajectoryModulator,
    TrajectorySuperposition,
    keypoint_log_distances,
    superpose,
    superposition_memberships,
)


@pytest.fixture(scope="module")
def letter():
    return make_letter_demos("G", n_demos=6, random_state=0)


@pytest.fixture(scope="module")
def learned(letter):
    """A fitted modulator without via-points, the source of every candidate."""
    X, y, groups = letter
    return TrajectoryModulator(Type2FuzzyRegressor(8, random_state=0)).fit(
        X, y, groups=groups
    )


def _superposition(estimators, **params):
    """A superposition by the priorities of Eqs. (23)-(25), unless told."""
    params.setdefault("method", "priority")
    return TrajectorySuperposition(estimators, **params)


def _candidates(learned, times, offsets):
    """One frozen, modulated candidate per (time, offset): one keypoint each."""
    candidates = []
    for u, (time, offset) in enumerate(zip(times, offsets, strict=True)):
        inputs = np.array([[time]])
        outputs = learned.estimator_.predict(inputs) + np.asarray(offset)
        candidates.append((f"c{u}", FrozenEstimator(learned.modulate(inputs, outputs))))
    return candidates


# ---------------------------------------------------------------------------
# The equations against naive loops
# ---------------------------------------------------------------------------


def _naive(candidates, inputs, keypoint_inputs, keypoint_outputs, scale, m):
    """Eqs. (23)-(25) one sample and one candidate at a time."""
    U, N, _ = candidates.shape
    out = np.zeros(candidates.shape[1:])
    for n in range(N):
        Dx = np.ones(U)
        for u in range(U):
            for s_k, x_k in zip(keypoint_inputs, keypoint_outputs, strict=True):
                d2 = np.sum((candidates[u, n] - x_k) ** 2)
                d2 += scale**2 * np.sum((inputs[n] - s_k) ** 2)
                Dx[u] *= np.sqrt(d2)
        if np.any(Dx == 0):
            mu = (Dx == 0) / np.sum(Dx == 0)
        else:
            mu = np.array([1 / np.sum((Dx[u] / Dx) ** (2 / (m - 1))) for u in range(U)])
        out[n] = mu @ candidates[:, n]
    return out


@pytest.mark.parametrize("scale", [0.0, 0.7])
@pytest.mark.parametrize("fuzzifier", [1.5, 2.0, 3.0])
def test_equations_match_naive_loops(scale, fuzzifier):
    rng = np.random.default_rng(0)
    candidates = rng.normal(size=(3, 20, 2))
    inputs = rng.normal(size=(20, 1))
    keypoint_inputs = rng.normal(size=(4, 1))
    keypoint_outputs = rng.normal(size=(4, 2))
    # Candidate 1 sits exactly on keypoint 2 at sample 5 (at its input when joint).
    candidates[1, 5] = keypoint_outputs[2]
    inputs[5] = keypoint_inputs[2]
    log_distances = keypoint_log_distances(
        candidates,
        keypoint_outputs,
        inputs=inputs,
        keypoint_inputs=keypoint_inputs,
        input_scale=scale,
    )
    memberships = superposition_memberships(log_distances, fuzzifier)
    np.testing.assert_allclose(memberships.sum(axis=1), 1.0)
    np.testing.assert_array_equal(memberships[5], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(
        superpose(candidates, memberships),
        _naive(candidates, inputs, keypoint_inputs, keypoint_outputs, scale, fuzzifier),
        rtol=1e-10,
    )


def test_memberships_of_degenerate_distances_are_never_nan():
    log_distances = np.array(
        [[-np.inf, -np.inf, 0.0], [-np.inf, 0.0, 0.0], [0.0, 0.0, 0.0]]
    )
    memberships = superposition_memberships(log_distances)
    np.testing.assert_array_equal(
        memberships, [[0.5, 0.5, 0.0], [1.0, 0.0, 0.0], [1 / 3, 1 / 3, 1 / 3]]
    )
    huge = superposition_memberships(np.array([[-800.0, 800.0], [900.0, 900.0]]))
    assert np.all(np.isfinite(huge))
    np.testing.assert_allclose(huge, [[1.0, 0.0], [0.5, 0.5]])


def test_free_keypoint_outputs_are_left_out_of_the_distance():
    candidates = np.array([[[0.0, 5.0]], [[1.0, 0.0]]])
    with_nan = keypoint_log_distances(candidates, np.array([[0.0, np.nan]]))
    np.testing.assert_allclose(np.exp(with_nan), [[0.0, 1.0]])


# ---------------------------------------------------------------------------
# The estimator: keypoints met, continuity
# ---------------------------------------------------------------------------


def test_superposition_reaches_every_keypoint(learned, letter):
    X, y, groups = letter
    candidates = _candidates(learned, [0.4, 1.0, 1.6], [[2, -1], [-2, 2], [1, 2]])
    superposition = _superposition(candidates).fit(X, y, groups=groups)
    assert superposition.keypoint_inputs_.shape == (3, 1)
    np.testing.assert_array_equal(superposition.keypoint_owners_, [0, 1, 2])
    extent = np.max(np.ptp(y, axis=0))
    reached = superposition.predict(superposition.keypoint_inputs_)
    assert np.abs(reached - superposition.keypoint_outputs_).max() <= 1e-6 * extent
    # Continuous: on a grid 100x finer than the data, no step is much larger than
    # the candidates' own.
    fine = np.linspace(0, 2, 20_001)[:, None]
    steps = np.linalg.norm(np.diff(superposition.predict(fine), axis=0), axis=1)
    candidate_steps = max(
        np.linalg.norm(np.diff(c.predict(fine), axis=0), axis=1).max()
        for c in superposition.estimators_
    )
    assert steps.max() <= 3 * candidate_steps


@settings(max_examples=30, deadline=None)
@given(
    times=st.lists(
        st.integers(-200, 2200).map(lambda ms: ms / 1000),
        min_size=2,
        max_size=4,
        unique=True,
    ),
    offsets=st.lists(st.floats(-3, 3), min_size=8, max_size=8),
    distance=st.sampled_from(["joint", "output"]),
)
def test_keypoints_are_met_for_random_candidates(
    learned, letter, times, offsets, distance
):
    X, y, _ = letter
    offsets = np.reshape(offsets, (4, 2))[: len(times)]
    superposition = _superposition(
        _candidates(learned, times, offsets), distance=distance
    ).fit(X[:10], y[:10])
    extent = np.max(np.ptp(y, axis=0))
    reached = superposition.predict(superposition.keypoint_inputs_)
    assert np.all(np.isfinite(reached))
    assert np.abs(reached - superposition.keypoint_outputs_).max() <= 1e-6 * extent


def test_printed_distance_misses_a_keypoint_of_a_holding_candidate():
    """A candidate that stays at its keypoint (a hold) has Dx = 0 at every input with
    the output distance of Eq. (23): it ties with the owner of every other keypoint
    and the superposition misses them by half the gap. The joint distance is zero
    only at the keypoint's own input."""
    t = np.linspace(0, 1, 51)[:, None]
    line = FrozenEstimator(LinearRegression().fit(t, np.c_[t, t]))
    hold = DummyRegressor(strategy="constant", constant=[1.0, 0.0])
    hold = FrozenEstimator(hold.fit(t, np.zeros((51, 2))))
    keypoints = (np.array([[0.3], [0.8]]), np.array([[0.3, 0.3], [1.0, 0.0]]))
    y = np.c_[t, t]
    results = {}
    for distance in ("output", "joint"):
        superposition = _superposition(
            [("line", line), ("hold", hold)], keypoints=keypoints, distance=distance
        ).fit(t, y)
        results[distance] = superposition.predict([[0.3], [0.8]])
    np.testing.assert_allclose(results["output"][0], [0.65, 0.15])  # missed
    np.testing.assert_allclose(results["joint"], keypoints[1], atol=1e-12)


def test_identical_candidates_and_no_keypoints(learned, letter):
    X, y, _ = letter
    t = np.unique(X)[:, None]
    twin = FrozenEstimator(learned)
    superposition = _superposition([("a", twin), ("b", twin)]).fit(X, y)
    assert superposition.keypoint_inputs_.shape == (0, 1)
    np.testing.assert_allclose(superposition.predict(t), learned.predict(t))
    np.testing.assert_allclose(superposition.candidate_memberships(t), 0.5)


def test_two_candidates_through_the_same_keypoint(learned, letter):
    X, y, _ = letter
    inputs, outputs = np.array([[1.0]]), np.array([[3.0, 3.0]])
    same = learned.modulate(inputs, outputs)
    superposition = _superposition(
        [("a", FrozenEstimator(same)), ("b", FrozenEstimator(same))]
    ).fit(X, y)
    assert len(superposition.keypoint_inputs_) == 1  # merged
    np.testing.assert_allclose(superposition.predict(inputs), outputs)
    assert np.all(np.isfinite(superposition.predict(np.unique(X)[:, None])))


def test_candidates_are_fitted_on_the_demonstrations(letter):
    X, y, groups = letter
    X, y, groups = X[::2], y[::2], groups[::2]
    primitive = Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0)
    superposition = _superposition(
        [
            (
                "a",
                TrajectoryModulator(
                    primitive, via_inputs=[[0.5]], via_outputs=[[0.0, 0.0]]
                ),
            ),
            (
                "b",
                TrajectoryModulator(
                    primitive, via_inputs=[[1.5]], via_outputs=[[4.0, np.nan]]
                ),
            ),
        ]
    ).fit(X, y, groups=groups)
    assert not hasattr(primitive, "models_")  # cloned
    np.testing.assert_allclose(superposition.predict([[0.5]]), [[0.0, 0.0]], atol=1e-9)
    assert superposition.predict([[1.5]])[0, 0] == pytest.approx(4.0)
    assert set(superposition.named_estimators_) == {"a", "b"}
    assert superposition.named_estimators_.a is superposition.estimators_[0]


def test_explicit_keypoints_are_added(learned, letter):
    X, y, _ = letter
    candidates = _candidates(learned, [0.5], [[1.0, 1.0]])
    on_learned = learned.predict([[1.5]])
    superposition = _superposition(
        candidates + [("learned", FrozenEstimator(learned))],
        keypoints=([[1.5]], on_learned),
    ).fit(X, y)
    np.testing.assert_array_equal(superposition.keypoint_owners_, [0, -1])
    np.testing.assert_allclose(superposition.predict([[1.5]]), on_learned, atol=1e-9)


def test_conflicting_keypoints_are_an_error(learned, letter):
    X, y, _ = letter
    candidates = _candidates(learned, [0.5, 0.5], [[1.0, 1.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="Conflicting keypoints"):
        _superposition(candidates).fit(X, y)


def test_unreachable_keypoint_warns(learned, letter):
    X, y, _ = letter
    with pytest.warns(UserWarning, match="No candidate passes through keypoint"):
        _superposition(
            [("learned", FrozenEstimator(learned))],
            keypoints=([[1.0]], [[50.0, 50.0]]),
        ).fit(X, y)


@pytest.mark.parametrize(
    "estimators, error",
    [
        ([], ValueError),
        ([("a", "not an estimator")], TypeError),
        ([("a", LinearRegression()), ("a", LinearRegression())], ValueError),
    ],
)
def test_bad_estimators(letter, estimators, error):
    X, y, _ = letter
    with pytest.raises(error):
        _superposition(estimators).fit(X, y)


def test_bad_keypoints(learned, letter):
    X, y, _ = letter
    frozen = [("learned", FrozenEstimator(learned))]
    with pytest.raises(ValueError, match=r"keypoints\[1\] \(outputs\) must have shape"):
        _superposition(frozen, keypoints=([[1.0]], [[1.0]])).fit(X, y)
    with pytest.raises(ValueError, match=r"keypoints\[0\] \(inputs\) must have shape"):
        _superposition(frozen, keypoints=([[1.0, 2.0]], [[1.0, 1.0]])).fit(
            X, y
        )
    with pytest.raises(ValueError, match=r"keypoints\[0\] \(inputs\) must be finite"):
        _superposition(frozen, keypoints=([[np.nan]], [[1.0, 1.0]])).fit(X, y)
    with pytest.raises(ValueError, match="tuple"):
        _superposition(frozen, keypoints=([[1.0]],)).fit(X, y)


def test_candidates_with_other_outputs_are_an_error(learned, letter):
    X, y, _ = letter
    one_output = FrozenEstimator(LinearRegression().fit(X, y[:, 0]))
    with pytest.raises(ValueError, match="Candidate 'line' predicts 1 output"):
        _superposition(
            [("learned", FrozenEstimator(learned)), ("line", one_output)]
        ).fit(X, y)
    three = FrozenEstimator(
        Type2FuzzyRegressor(2, random_state=0).fit(X[::10], np.c_[y, y[:, 0]][::10])
    )
    with pytest.raises(ValueError, match="Candidate 'three' predicts 3 output"):
        _superposition([("three", three)]).fit(X, y)


def test_fuzzifier_above_two_is_rejected(learned, letter):
    X, y, _ = letter
    with pytest.raises(ValueError, match="fuzzifier"):
        _superposition(
            [("learned", FrozenEstimator(learned))], fuzzifier=3.0
        ).fit(X, y)


@pytest.mark.parametrize("fuzzifier", [2.0, 1.5])
@pytest.mark.parametrize("distance", ["joint", "output"])
def test_superposed_trajectory_is_twice_differentiable(
    learned, letter, fuzzifier, distance
):
    """The refinement test over the whole range and around each keypoint, where a
    candidate's priority reaches 1: no kink in Eq. (24)'s blend."""
    X, y, _ = letter
    times = [0.4, 1.0, 1.6]
    superposition = _superposition(
        _candidates(learned, times, [[2, -1], [-2, 2], [1, 2]]),
        fuzzifier=fuzzifier,
        distance=distance,
    ).fit(X, y)
    for start, stop in [(0.0, 2.0)] + [(t - 0.01, t + 0.01) for t in times]:
        result = refinement_test(superposition.predict, start, stop, n_points=1000)
        assert result.velocity_ratio >= 3.0, (start, stop)
        assert result.acceleration_ratio >= 3.0, (start, stop)


def _finite_differences(predict_derivatives, X, h=1e-5):
    """Central differences of the values and of the analytic first derivative."""
    Y0 = predict_derivatives(X, 0)[0]
    slope = (predict_derivatives(X + h, 0)[0] - predict_derivatives(X - h, 0)[0]) / (
        2 * h
    )
    curvature = (
        predict_derivatives(X + h, 1)[1] - predict_derivatives(X - h, 1)[1]
    ) / (2 * h)
    return Y0, slope, curvature[..., 0]


@pytest.mark.parametrize("distance", ["joint", "output"])
def test_predict_derivatives_match_finite_differences(learned, letter, distance):
    X, y, _ = letter
    times = [0.4, 1.0, 1.6]
    superposition = _superposition(
        _candidates(learned, times, [[2, -1], [-2, 2], [1, 2]]), distance=distance
    ).fit(X, y)
    # A grid, and exactly the keypoints' inputs (a candidate's distance is 0).
    points = np.r_[np.linspace(-0.2, 2.2, 25), times][:, None]
    Y, dY, d2Y = superposition.predict_derivatives(points)
    assert Y.shape == (28, 2) and dY.shape == (28, 2, 1) and d2Y.shape == (28, 2, 1, 1)
    np.testing.assert_allclose(Y, superposition.predict(points), atol=1e-10)
    _, slope, curvature = _finite_differences(superposition.predict_derivatives, points)
    np.testing.assert_allclose(dY[..., 0], slope, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(d2Y[..., 0, 0], curvature, rtol=1e-4, atol=1e-3)


class _Line(RegressorMixin, BaseEstimator):
    """A straight trajectory with its analytic derivatives (not a fuzzy model)."""

    def fit(self, X, y):
        self.coef_ = np.linalg.lstsq(np.c_[np.ones(len(X)), X], y, rcond=None)[0]
        return self

    def predict(self, X):
        return np.c_[np.ones(len(X)), X] @ self.coef_

    def predict_derivatives(self, X, order=2):
        X = np.asarray(X, dtype=float)
        result = [self.predict(X)]
        slope = self.coef_[1:].T  # (n_outputs, n_features)
        if order > 0:
            result.append(np.broadcast_to(slope, (len(X),) + slope.shape).copy())
        if order > 1:
            result.append(np.zeros((len(X),) + slope.shape + (X.shape[1],)))
        return result


class _RulesOnly(RegressorMixin, BaseEstimator):
    """A candidate of a class the superposition does not know, with fitted rules:
    its predict must not be needed."""

    def __init__(self, source=None):
        self.source = source

    def fit(self, X, y):
        self.rules_ = self.source.rules_
        self.n_features_in_ = X.shape[1]
        return self

    def predict(self, X):
        raise AssertionError("a candidate with rules_ is reproduced from its rules")


def test_candidates_with_rules_are_reproduced_in_one_pass(learned, letter):
    X, y, _ = letter
    keyed = _candidates(learned, [1.0], [[2.0, -2.0]])
    own = _RulesOnly(FrozenEstimator(learned))  # clone keeps a frozen source
    by_rules = _superposition(keyed + [("own", own)])
    by_class = _superposition(keyed + [("own", FrozenEstimator(learned))])
    points = np.linspace(0.1, 1.9, 13)[:, None]
    np.testing.assert_array_equal(
        by_rules.fit(X, y).predict(points), by_class.fit(X, y).predict(points)
    )
    for a, b in zip(
        by_rules.predict_derivatives(points),
        by_class.predict_derivatives(points),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)


def test_derivatives_of_candidates_that_are_not_fuzzy_models(learned, letter):
    X, y, _ = letter
    candidates = _candidates(learned, [1.0], [[2.0, -2.0]]) + [
        ("line", FrozenEstimator(_Line().fit(X, y)))
    ]
    superposition = _superposition(candidates).fit(X, y)
    points = np.linspace(0.1, 1.9, 13)[:, None]
    Y, dY, d2Y = superposition.predict_derivatives(points)
    _, slope, curvature = _finite_differences(superposition.predict_derivatives, points)
    np.testing.assert_allclose(Y, superposition.predict(points), atol=1e-10)
    np.testing.assert_allclose(dY[..., 0], slope, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(d2Y[..., 0, 0], curvature, rtol=1e-4, atol=1e-3)
    no_derivatives = candidates[:1] + [
        ("plain", FrozenEstimator(LinearRegression().fit(X, y)))
    ]
    superposition = _superposition(no_derivatives).fit(X, y)
    with pytest.raises(TypeError, match="'plain'.*no predict_derivatives"):
        superposition.predict_derivatives(points)
    assert superposition.predict(points).shape == (13, 2)


# ---------------------------------------------------------------------------
# Composition
# ---------------------------------------------------------------------------


def test_nested_parameters_and_grid_search(letter):
    X, y, _ = letter
    X, y = X[::3], y[::3]
    superposition = _superposition(
        [
            (
                "a",
                TrajectoryModulator(
                    Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0),
                    via_inputs=[[0.5]],
                    via_outputs=[[0.0, 0.0]],
                ),
            ),
            ("b", Type2FuzzyRegressor(4, membership_spread=0.05, random_state=0)),
        ]
    )
    params = superposition.get_params()
    assert params["a__estimator__n_clusters"] == 4
    superposition.set_params(a__threshold=0.1, b__n_clusters=5)
    assert superposition.named_estimators.a.threshold == 0.1
    assert superposition.named_estimators.b.n_clusters == 5
    search = GridSearchCV(
        superposition,
        {"a__estimator__n_clusters": [3, 4], "fuzzifier": [1.5, 2.0]},
        cv=KFold(2, shuffle=True, random_state=0),
    ).fit(X, y)
    assert np.all(np.isfinite(search.cv_results_["mean_test_score"]))
    cloned = clone(superposition)
    assert cloned.estimators[0][1] is not superposition.estimators[0][1]


def test_pickle_round_trip(learned, letter):
    X, y, _ = letter
    superposition = _superposition(
        _candidates(learned, [0.4, 1.2], [[1, 1], [-1, 2]])
    ).fit(X, y)
    restored = pickle.loads(pickle.dumps(superposition))
    t = np.unique(X)[:, None]
    np.testing.assert_array_equal(restored.predict(t), superposition.predict(t))


def test_demo_section_reaches_the_keypoints(tmp_path):
    from t2fmp_sklearn.demo import DemoContext, superposition_section

    context = DemoContext(output_dir=tmp_path)
    _, table, notes = superposition_section(context)
    assert len(table) == 3 and table["error"].max() <= 1e-9
    assert table["error, Eq. (24) blend"].max() <= 1e-9
    np.testing.assert_allclose(table["priority of its candidate"], 1.0)
    assert "joint" in notes
    pytest.importorskip("matplotlib")
    assert (tmp_path / "superposition.png").is_file()


# ---------------------------------------------------------------------------
# Joint re-estimation: one modulation through every keypoint
# ---------------------------------------------------------------------------

_KEY_TIMES = [0.5, 1.0, 1.5]
_KEY_OFFSETS = [[1.5, -1.0], [-1.5, 1.5], [1.0, 1.5]]


def _jerk(estimator, start=0.0, stop=2.0):
    return refinement_test(estimator.predict, start, stop, n_points=2000).jerk


def test_joint_is_one_modulation_through_every_keypoint(learned, letter):
    X, y, _ = letter
    candidates = _candidates(learned, _KEY_TIMES, _KEY_OFFSETS)
    superposition = TrajectorySuperposition(candidates).fit(X, y)
    assert superposition.method_ == "joint"
    one = learned.modulate(
        superposition.keypoint_inputs_, superposition.keypoint_outputs_
    )
    t = np.linspace(0.0, 2.0, 301)[:, None]
    np.testing.assert_allclose(superposition.predict(t), one.predict(t), atol=1e-12)
    for ours, theirs in zip(
        superposition.predict_derivatives(t), one.predict_derivatives(t), strict=True
    ):
        np.testing.assert_allclose(ours, theirs, atol=1e-9 * np.abs(theirs).max())
    extent = np.max(np.ptp(y, axis=0))
    gap = superposition.predict(superposition.keypoint_inputs_)
    assert np.abs(gap - superposition.keypoint_outputs_).max() <= 1e-6 * extent
    assert superposition.joint_estimator_ is not None
    with pytest.raises(ValueError, match="no priorities"):
        superposition.candidate_memberships(t)


def test_joint_is_smoother_than_the_priority_blend(learned, letter):
    X, y, _ = letter
    candidates = _candidates(learned, _KEY_TIMES, _KEY_OFFSETS)
    joint = TrajectorySuperposition(candidates).fit(X, y)
    blended = _superposition(candidates).fit(X, y)
    one = learned.modulate(joint.keypoint_inputs_, joint.keypoint_outputs_)
    assert _jerk(joint) <= 1.5 * _jerk(one)
    assert _jerk(blended) > 2.0 * _jerk(joint)
    result = refinement_test(joint.predict, 0.0, 2.0, n_points=1000)
    assert 3.0 < result.velocity_ratio < 5.0
    assert 3.0 < result.acceleration_ratio < 5.0


def test_auto_falls_back_to_the_priorities(learned, letter):
    X, y, groups = letter
    candidates = _candidates(learned, _KEY_TIMES[:2], _KEY_OFFSETS[:2])
    # A candidate that modulates nothing: no learned primitive to share.
    mixed = candidates + [("plain", FrozenEstimator(learned.estimator_))]
    superposition = TrajectorySuperposition(mixed).fit(X, y)
    assert superposition.method_ == "priority"
    assert superposition.joint_estimator_ is None
    with pytest.raises(ValueError, match="method='priority'"):
        TrajectorySuperposition(mixed, method="joint").fit(X, y)
    # Other modulation parameters: auto blends, joint takes the first's.
    other = learned.modulate([[1.5]], learned.estimator_.predict([[1.5]]) + 1.0)
    other.set_params(via_width=0.5)
    differing = candidates + [("wide", FrozenEstimator(other))]
    assert TrajectorySuperposition(differing).fit(X, y).method_ == "priority"
    forced = TrajectorySuperposition(differing, method="joint").fit(X, y)
    assert forced.method_ == "joint"
    assert forced.joint_estimator_.via_width == candidates[0][1].via_width
    # Candidates fitted apart on the same data share their learned primitive.
    modulators = [
        (
            f"m{u}",
            TrajectoryModulator(
                Type2FuzzyRegressor(6, random_state=0),
                via_inputs=[[time]],
                via_outputs=[[0.0, float(u)]],
            ),
        )
        for u, time in enumerate(_KEY_TIMES)
    ]
    fitted = TrajectorySuperposition(modulators).fit(X, y, groups=groups)
    assert fitted.method_ == "joint"
    np.testing.assert_allclose(
        fitted.predict(np.array(_KEY_TIMES)[:, None]),
        [[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]],
        atol=1e-6 * np.max(np.ptp(y, axis=0)),
    )


def test_an_input_scale_whose_square_overflows_is_refused(learned, letter):
    X, y, _ = letter
    from sklearn.utils._param_validation import InvalidParameterError

    with pytest.raises(InvalidParameterError, match="input_scale"):
        _superposition(
            [("learned", FrozenEstimator(learned))], input_scale=1e300
        ).fit(X, y)


def test_boolean_and_integer_outputs_are_taken_as_numbers(letter):
    X, y, groups = letter
    rounded = np.round(y).astype(int)
    candidates = [
        ("a", Type2FuzzyRegressor(4, random_state=0)),
        ("b", Type2FuzzyRegressor(5, random_state=0)),
    ]
    for outputs in (rounded, rounded > 0):
        superposition = TrajectorySuperposition(candidates).fit(X, outputs)
        expected = TrajectorySuperposition(candidates).fit(X, outputs.astype(float))
        t = np.linspace(0.0, 2.0, 21)[:, None]
        np.testing.assert_allclose(superposition.predict(t), expected.predict(t))
