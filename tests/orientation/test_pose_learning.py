"""Learning and reproducing poses: a T2FMP in a TransformedTargetRegressor."""

import numpy as np
import pytest
import sklearn
from numpy.testing import assert_allclose
from sklearn.compose import TransformedTargetRegressor

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.metrics import mean_orientation_error
from t2fmp_sklearn.orientation import QuaternionTangentSpace, pose_primitive_parts


def pose_primitive(regressor):
    return TransformedTargetRegressor(
        regressor=regressor,
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    )


@pytest.fixture(scope="module")
def demos():
    """8 training and 4 held-out demonstrations, 230° of yaw, random signs."""
    train = make_pose_demos(n_demos=8, random_signs=True, random_state=0)
    held_out = make_pose_demos(n_demos=4, random_signs=True, random_state=1)
    return train, held_out


@pytest.fixture(scope="module")
def fitted(demos):
    (X, Y, groups), _ = demos
    return pose_primitive(Type2FuzzyRegressor(8, random_state=0)).fit(
        X, Y, groups=groups
    )


def test_reproduced_quaternions_are_unit_without_sign_flips(demos, fitted):
    _, (X_test, _, groups_test) = demos
    poses = fitted.predict(X_test)
    assert np.abs(np.linalg.norm(poses[:, 3:], axis=1) - 1.0).max() < 1e-9
    for demo in np.unique(groups_test):
        q = poses[groups_test == demo, 3:]
        # Neighbouring samples a few degrees apart: q·q' = cos(θ/2) > 0.99.
        assert np.sum(q[1:] * q[:-1], axis=1).min() > 0.99


def test_orientation_error_within_2_degrees_and_1_1_of_gmr(demos, fitted):
    (X, Y, groups), (X_test, Y_test, _) = demos
    error = mean_orientation_error(Y_test[:, 3:], fitted.predict(X_test)[:, 3:])
    gmr = pose_primitive(GMRRegressor(8, random_state=0)).fit(X, Y)
    gmr_error = mean_orientation_error(Y_test[:, 3:], gmr.predict(X_test)[:, 3:])
    assert error <= 2.0
    assert error <= 1.1 * gmr_error


def test_positions_equal_a_position_only_fit(demos):
    # Each output model is identified on its own; only the robust demonstration
    # weights, shared by all outputs, couple them (off here).
    (X, Y, groups), (X_test, _, _) = demos
    single = dict(n_clusters=8, robust_threshold=None, random_state=0)
    poses = pose_primitive(Type2FuzzyRegressor(**single)).fit(X, Y, groups=groups)
    positions = Type2FuzzyRegressor(**single).fit(X, Y[:, :3], groups=groups)
    assert_allclose(
        poses.predict(X_test)[:, :3], positions.predict(X_test), rtol=0, atol=1e-9
    )


def test_groups_reach_the_inner_regressor_with_metadata_routing(demos, fitted):
    (X, Y, groups), (X_test, _, _) = demos
    with sklearn.config_context(enable_metadata_routing=True):
        regressor = Type2FuzzyRegressor(8, random_state=0).set_fit_request(
            groups=True
        )
        routed = pose_primitive(regressor).fit(X, Y, groups=groups)
        assert_allclose(routed.predict(X_test), fitted.predict(X_test), atol=1e-12)
    # Without groups the T2FMP aligns nothing (Eq. (8)) and learns other rules.
    ungrouped = pose_primitive(Type2FuzzyRegressor(8, random_state=0)).fit(X, Y)
    assert not np.allclose(ungrouped.predict(X_test), fitted.predict(X_test))


def test_parts_of_a_pose_primitive(fitted):
    rules, transformer = pose_primitive_parts(fitted)
    assert rules is fitted.regressor_.rules_
    assert transformer is fitted.transformer_
    assert pose_primitive_parts(fitted.regressor_) == (fitted.regressor_.rules_, None)
    assert pose_primitive_parts(QuaternionTangentSpace([0, 1, 2, 3])) == (None, None)
