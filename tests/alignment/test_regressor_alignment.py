"""Type2FuzzyRegressor(time_alignment="dtw") and the wrappers on the aligned axis."""

import pickle

import numpy as np
import pytest
from sklearn.base import clone

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.alignment import align_demonstrations
from t2fmp_sklearn.datasets import (
    make_letter_demos,
    make_point_cloud,
    make_retimed_demos,
)
from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier
from t2fmp_sklearn.metrics import demonstration_mean, refinement_test, shape_error
from t2fmp_sklearn.primitives import TrajectoryModulator, TrajectorySuperposition


@pytest.fixture(scope="module")
def retimed():
    return make_retimed_demos("G", n_demos=6, random_state=0)


@pytest.fixture(scope="module")
def aligned(retimed):
    return align_demonstrations(*retimed)


@pytest.fixture(scope="module")
def fitted(retimed):
    X, y, groups = retimed
    return Type2FuzzyRegressor(8, time_alignment="dtw", random_state=0).fit(
        X, y, groups=groups
    )


def _axis(aligned, n=300):
    t = aligned.X[aligned.groups == aligned.reference, 0]
    return np.linspace(t.min(), t.max(), n)[:, None]


def test_dtw_fit_is_the_fit_on_the_aligned_demonstrations(retimed, aligned, fitted):
    X, y, groups = retimed
    assert fitted.alignment_reference_ == aligned.reference
    np.testing.assert_array_equal(fitted.alignment_warps_, aligned.warps)
    plain = Type2FuzzyRegressor(8, random_state=0).fit(
        aligned.X, aligned.y, groups=aligned.groups
    )
    T = _axis(aligned)
    np.testing.assert_allclose(fitted.predict(T), plain.predict(T), atol=1e-9)
    assert Type2FuzzyRegressor(8).fit(X, y).alignment_reference_ is None


def test_dtw_fit_keeps_the_shape_that_raw_time_stamps_blur():
    X, y, groups = make_retimed_demos("G", n_demos=8, random_state=0)
    _, y_sync, g_sync = make_letter_demos("G", n_demos=8, random_state=0)
    mean_path = demonstration_mean(y_sync, g_sync)
    raw = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    dtw = Type2FuzzyRegressor(8, time_alignment="dtw", random_state=0).fit(
        X, y, groups=groups
    )
    T_raw = np.linspace(0.0, X.max(), 400)[:, None]
    T = np.linspace(0.0, dtw.alignment_warps_.shape[1] * 0.01, 400)[:, None]
    assert shape_error(dtw.predict(T), mean_path) < 0.3 * shape_error(
        raw.predict(T_raw), mean_path
    )
    result = refinement_test(dtw.predict, float(T[0, 0]), float(T[-1, 0]), n_points=400)
    assert 3.0 < result.velocity_ratio < 5.0
    assert 3.0 < result.acceleration_ratio < 5.0


def test_dtw_parameters_are_checked(retimed):
    X, y, groups = retimed
    with pytest.raises(ValueError, match="time_alignment"):
        Type2FuzzyRegressor(4, time_alignment="dba").fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="pass groups"):
        Type2FuzzyRegressor(4, time_alignment="dtw").fit(X, y)
    with pytest.raises(ValueError, match="sample_weight"):
        Type2FuzzyRegressor(4, time_alignment="dtw").fit(
            X, y, groups=groups, sample_weight=np.ones(len(X))
        )


def test_the_alignment_survives_clone_pickle_and_with_rules(fitted, aligned):
    assert clone(fitted).get_params()["time_alignment"] == "dtw"
    restored = pickle.loads(pickle.dumps(fitted))
    np.testing.assert_array_equal(restored.alignment_warps_, fitted.alignment_warps_)
    derived = fitted.with_rules(fitted.rules_)
    assert derived.alignment_reference_ == fitted.alignment_reference_
    np.testing.assert_array_equal(derived.alignment_warps_, fitted.alignment_warps_)


def test_modulation_passes_via_points_on_the_reference_axis(retimed, aligned, fitted):
    X, y, groups = retimed
    T = _axis(aligned)
    via_t = T[[60, 200]]
    via_y = fitted.predict(via_t) + [[1.0, -1.0], [0.5, 0.5]]
    modulator = TrajectoryModulator(
        Type2FuzzyRegressor(8, time_alignment="dtw", random_state=0),
        via_inputs=via_t,
        via_outputs=via_y,
    ).fit(X, y, groups=groups)
    assert modulator.estimator_.alignment_reference_ == aligned.reference
    extent = np.ptp(y, axis=0).max()
    np.testing.assert_allclose(modulator.predict(via_t), via_y, atol=1e-6 * extent)
    far = np.abs(T[:, 0] - via_t[:, 0, None]).min(axis=0) > 0.4
    assert np.max(np.abs(modulator.predict(T[far]) - fitted.predict(T[far]))) < (
        0.1 * extent
    )


def test_superposition_of_aligned_candidates_meets_their_keypoints(
    retimed, aligned, fitted
):
    X, y, groups = retimed
    T = _axis(aligned)
    early, late = T[[40]], T[[250]]

    def candidate(t, shift):
        return TrajectoryModulator(
            Type2FuzzyRegressor(8, time_alignment="dtw", random_state=0),
            via_inputs=t,
            via_outputs=fitted.predict(t) + shift,
        )

    superposition = TrajectorySuperposition(
        [("early", candidate(early, 1.0)), ("late", candidate(late, -1.0))]
    ).fit(X, y, groups=groups)
    extent = np.ptp(y, axis=0).max()
    np.testing.assert_allclose(
        superposition.predict(np.r_[early, late]),
        np.r_[fitted.predict(early) + 1.0, fitted.predict(late) - 1.0],
        atol=1e-6 * extent,
    )


def _crossing_demos():
    """Three re-timed straight-ish strokes through a disk at the origin."""
    rng = np.random.default_rng(0)
    lengths = [90, 130, 170]
    ys = []
    for n, offset in zip(lengths, (-0.02, 0.0, 0.02), strict=True):
        u = np.linspace(0.0, 1.0, n)
        p = u + 0.15 * np.sin(np.pi * u) * rng.choice([-1, 1])
        ys.append(np.c_[4 * p - 2, 0.3 * np.sin(np.pi * p) + offset])
    X = np.concatenate([np.arange(n) * 0.01 for n in lengths])[:, None]
    return X, np.concatenate(ys), np.repeat([0, 1, 2], lengths)


def test_fmpec_regulates_the_aligned_model_given_the_reference_axis():
    X, y, groups = _crossing_demos()
    aligned = align_demonstrations(X, y, groups)
    T = aligned.X[aligned.groups == aligned.reference]
    fmpec = FMPEC(
        Type2FuzzyRegressor(6, time_alignment="dtw", random_state=0),
        EnvironmentClassifier(10, random_state=0),
        cloud=0.5 * make_point_cloud("disk", 1000, random_state=0),
        origin=[0.0, 1.5],
        evaluation_inputs=T,
    ).fit(X, y, groups=groups)
    assert fmpec.original_estimator_.alignment_reference_ == aligned.reference
    assert fmpec.converged_
    assert fmpec.environment_.score_samples(fmpec.predict(T)).min() >= 1.0


def test_fmpec_checks_the_reference_axis_by_default():
    X, y, groups = _crossing_demos()
    fmpec = FMPEC(
        Type2FuzzyRegressor(6, time_alignment="dtw", random_state=0),
        EnvironmentClassifier(10, random_state=0),
        cloud=0.5 * make_point_cloud("disk", 1000, random_state=0),
        origin=[0.0, 1.5],
    ).fit(X, y, groups=groups)
    reference = fmpec.original_estimator_.alignment_reference_
    np.testing.assert_array_equal(fmpec.evaluation_inputs_, X[groups == reference])
    assert fmpec.converged_
    path = fmpec.predict(fmpec.evaluation_inputs_)
    assert fmpec.environment_.score_samples(path).min() >= 1.0
