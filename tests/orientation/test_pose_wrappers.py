"""The wrappers around a pose primitive: via-poses, superposition, FMPEC."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation
from sklearn.compose import TransformedTargetRegressor

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_point_cloud, make_pose_demos
from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier
from t2fmp_sklearn.metrics import angular_velocity, geodesic_angle
from t2fmp_sklearn.orientation import QuaternionTangentSpace
from t2fmp_sklearn.primitives import TrajectoryModulator, TrajectorySuperposition


def pose_primitive(n_clusters=8):
    return TransformedTargetRegressor(
        regressor=Type2FuzzyRegressor(n_clusters, random_state=0),
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    )


def yaw(degrees):
    """A quaternion of the plane's tool frame turned by ``degrees``."""
    plane = Rotation.from_euler("xy", [30.0, -20.0], degrees=True)
    return (plane * Rotation.from_euler("z", degrees, degrees=True)).as_quat()


@pytest.fixture(scope="module")
def demos():
    return make_pose_demos(n_demos=6, random_signs=True, random_state=0)


VIA_INPUTS = np.array([[0.5], [1.2], [1.6]])
VIA_POSES = np.array(
    [
        [2.0, -3.0, np.nan, *yaw(-60.0)],  # z free
        [np.nan, np.nan, np.nan, *(-yaw(40.0))],  # orientation only, other sign
        [0.0, 1.0, 6.0, *[np.nan] * 4],  # position only
    ]
)


@pytest.fixture(scope="module")
def modulated(demos):
    X, Y, groups = demos
    return TrajectoryModulator(
        pose_primitive(), via_inputs=VIA_INPUTS, via_outputs=VIA_POSES
    ).fit(X, Y, groups=groups)


def _meets(poses, via_poses, extent):
    """Largest position gap / extent and largest angle at the fixed coordinates."""
    fixed = ~np.isnan(via_poses)
    gap = np.abs(np.where(fixed, poses - np.nan_to_num(via_poses), 0.0))[:, :3]
    rows = fixed[:, 3]
    angle = geodesic_angle(poses[rows, 3:], via_poses[rows, 3:])
    return gap.max() / extent, angle.max()


def test_via_poses_are_met(demos, modulated):
    _, Y, _ = demos
    poses = modulated.predict(VIA_INPUTS)
    position_gap, angle = _meets(poses, VIA_POSES, np.ptp(Y[:, :3]))
    assert position_gap < 1e-6 and angle < 1e-6
    assert_allclose(np.linalg.norm(poses[:, 3:], axis=1), 1.0, atol=1e-12)
    # Free coordinates keep (about) the learnt trajectory.
    learnt = modulated.estimator_.predict(VIA_INPUTS)
    assert geodesic_angle(poses[2:, 3:], learnt[2:, 3:])[0] < np.radians(10.0)


def test_modulate_without_refit_meets_new_via_poses(demos, modulated):
    _, Y, _ = demos
    new = modulated.modulate([[1.0]], [[1.0, 1.0, 1.0, *yaw(10.0)]])
    gap, angle = _meets(
        new.predict([[1.0]]), np.array([[1.0, 1.0, 1.0, *yaw(10.0)]]), np.ptp(Y)
    )
    assert gap < 1e-6 and angle < 1e-6
    assert new.via_outputs_.shape == (1, 7)


def _angular_steps(predict, n_points):
    t = np.linspace(0.05, 1.95, n_points)
    omega = angular_velocity(t, predict(t[:, None])[:, 3:])
    return np.abs(np.diff(omega, axis=0)).max()


def test_angular_velocity_is_continuous_around_the_via_poses(modulated):
    coarse = _angular_steps(modulated.predict, 500)
    fine = _angular_steps(modulated.predict, 2000)
    assert fine < coarse / 3.0  # about 4x smaller on a 4x finer grid


def test_superposition_of_pose_candidates_meets_every_keypoint(demos):
    X, Y, groups = demos
    first = TrajectoryModulator(
        pose_primitive(), via_inputs=VIA_INPUTS[:1], via_outputs=VIA_POSES[:1]
    )
    second = TrajectoryModulator(
        pose_primitive(), via_inputs=VIA_INPUTS[1:2], via_outputs=VIA_POSES[1:2]
    )
    superposition = TrajectorySuperposition(
        [("first", first), ("second", second)]
    ).fit(X, Y, groups=groups)
    poses = superposition.predict(VIA_INPUTS[:2])
    gap, angle = _meets(poses, VIA_POSES[:2], np.ptp(Y[:, :3]))
    assert gap < 1e-6 and angle < 1e-6
    t = np.linspace(0.0, 2.0, 801)[:, None]
    path = superposition.predict(t)[:, 3:]
    assert np.abs(np.linalg.norm(path, axis=1) - 1.0).max() < 1e-9
    assert np.sum(path[1:] * path[:-1], axis=1).min() > 0.99
    assert _angular_steps(superposition.predict, 2000) < _angular_steps(
        superposition.predict, 500
    ) / 3.0


def test_superposition_rejects_pose_and_position_candidates_mixed(demos):
    X, Y, groups = demos
    mixed = TrajectorySuperposition(
        [("pose", pose_primitive()), ("plain", Type2FuzzyRegressor(4, random_state=0))]
    )
    with pytest.raises(ValueError, match="through a transformer"):
        mixed.fit(X, Y, groups=groups)


def test_fmpec_regulates_positions_and_keeps_the_orientations():
    X, Y, groups = make_pose_demos(n_demos=4, n_points=120, random_state=0)
    positions = Type2FuzzyRegressor(6, random_state=0).fit(X, Y[:, :3], groups=groups)
    # A ball on the learnt path, half-way.
    centre = positions.predict([[1.0]])[0]
    cloud = centre + 1.5 * make_point_cloud("sphere", 800, random_state=0)
    environment = EnvironmentClassifier(n_clusters=4, random_state=0)
    kwargs = dict(environment=environment, cloud=cloud, max_iter=8)
    pose_fmpec = FMPEC(pose_primitive(6), **kwargs).fit(X, Y, groups=groups)
    position_fmpec = FMPEC(Type2FuzzyRegressor(6, random_state=0), **kwargs).fit(
        X, Y[:, :3], groups=groups
    )
    t = np.linspace(0.0, 2.0, 301)[:, None]
    poses = pose_fmpec.predict(t)
    assert position_fmpec.converged_ and pose_fmpec.converged_
    assert not np.allclose(poses[:, :3], positions.predict(t))  # it moved
    assert_allclose(poses[:, :3], position_fmpec.predict(t), atol=1e-9)
    learnt = pose_primitive(6).fit(X, Y, groups=groups).predict(t)
    assert geodesic_angle(poses[:, 3:], learnt[:, 3:]).max() < 1e-9
