"""make_pose_demos, load_pose_table and the orientation metrics."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.spatial.transform import Rotation

from t2fmp_sklearn.datasets import (
    POSE_COLUMNS,
    load_pose_table,
    make_letter_demos,
    make_pose_demos,
)
from t2fmp_sklearn.metrics import (
    angular_velocity,
    geodesic_angle,
    mean_orientation_error,
)


def test_pose_demos_are_unit_and_turn_by_the_yaw():
    X, Y, groups = make_pose_demos(
        n_demos=2, n_points=100, orientation_variation=0.0, orientation_noise=0.0,
        random_state=0,
    )
    assert Y.shape == (200, 7) and X.shape == (200, 1)
    assert_allclose(np.linalg.norm(Y[:, 3:], axis=1), 1.0)
    first, last = Y[groups == 0][[0, -1], 3:]
    assert np.degrees(geodesic_angle(first[None], last[None]))[0] == pytest.approx(
        360.0 - 230.0, abs=1e-6
    )  # 230° one way is 130° the other: the geodesic takes the shorter way


def test_pose_positions_lie_in_a_plane_of_the_letter():
    X, Y, groups = make_pose_demos(n_demos=2, random_state=0)
    centred = Y[:, :3] - Y[:, :3].mean(axis=0)
    singular = np.linalg.svd(centred, compute_uv=False)
    assert singular[2] < 1e-9 * singular[0]
    _, planar, _ = make_letter_demos("S", 2, random_state=0)
    assert_allclose(np.linalg.norm(centred, axis=1).sum(), np.linalg.norm(
        planar - planar.mean(axis=0), axis=1).sum())


def test_random_signs_change_signs_not_orientations():
    _, Y, _ = make_pose_demos(n_demos=2, random_state=3)
    _, flipped, _ = make_pose_demos(n_demos=2, random_state=3, random_signs=True)
    assert np.any(np.sum(Y[:, 3:] * flipped[:, 3:], axis=1) < 0)
    assert geodesic_angle(Y[:, 3:], flipped[:, 3:]).max() < 1e-12


def test_pose_table_round_trip_through_csv(tmp_path):
    frame = make_pose_demos(n_demos=2, n_points=30, random_state=0, as_frame=True)
    assert list(frame.columns) == list(POSE_COLUMNS)
    path = tmp_path / "poses.csv"
    frame.to_csv(path, index=False)
    X, Y, groups = load_pose_table(path)
    X0, Y0, groups0 = make_pose_demos(n_demos=2, n_points=30, random_state=0)
    assert_allclose(X, X0)
    assert_allclose(Y, Y0)
    assert_array_equal(groups, groups0)
    with pytest.raises(ValueError, match="qw"):
        load_pose_table(frame.drop(columns="qw"))
    with pytest.raises(ValueError, match="4 columns"):
        load_pose_table(frame, quaternion_columns=("qx", "qy", "qz"))


def test_geodesic_angle_and_mean_error():
    a = Rotation.from_euler("z", [[0.0], [10.0], [20.0]], degrees=True)
    b = Rotation.from_euler("z", [[5.0], [10.0], [-20.0]], degrees=True)
    q_b = -b.as_quat()  # the sign does not matter
    assert_allclose(np.degrees(geodesic_angle(a.as_quat(), q_b)), [5.0, 0.0, 40.0])
    assert mean_orientation_error(a.as_quat(), q_b) == pytest.approx(15.0)
    with pytest.raises(ValueError, match="4 components"):
        geodesic_angle(np.ones((2, 3)), np.ones((2, 3)))


def test_angular_velocity_of_a_constant_turn():
    t = np.linspace(0.0, 2.0, 201)
    rotations = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 1.5]))
    quaternions = rotations.as_quat() * np.where(np.arange(201) % 2, -1.0, 1.0)[:, None]
    assert_allclose(angular_velocity(t, quaternions), [[0.0, 0.0, 1.5]] * 200)
    with pytest.raises(ValueError, match="increasing"):
        angular_velocity(t[::-1], quaternions)
