"""QuaternionTangentSpace: the double cover, unit round trips, layout, conventions."""

import pickle
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.spatial.transform import Rotation
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.metrics import geodesic_angle
from t2fmp_sklearn.orientation import QuaternionTangentSpace


@pytest.fixture(scope="module")
def poses():
    _, Y, _ = make_pose_demos(n_demos=3, n_points=60, random_state=0)
    return Y


def test_double_cover_gives_the_same_tangent(poses):
    flipped = poses.copy()
    signs = np.random.default_rng(0).choice([-1.0, 1.0], size=len(poses))
    flipped[:, 3:] *= signs[:, None]
    tangent = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    assert_allclose(tangent.transform(flipped), tangent.transform(poses), atol=1e-12)
    # The reference does not depend on the signs either.
    other = QuaternionTangentSpace([3, 4, 5, 6]).fit(flipped)
    assert geodesic_angle(
        tangent.reference_.as_quat()[None], other.reference_.as_quat()[None]
    )[0] < 1e-12


def test_round_trip_unit_same_orientation_and_positions(poses):
    tangent = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    back = tangent.inverse_transform(tangent.transform(poses))
    assert_allclose(np.linalg.norm(back[:, 3:], axis=1), 1.0, atol=1e-12)
    assert geodesic_angle(poses[:, 3:], back[:, 3:]).max() < 1e-9
    assert_array_equal(back[:, :3], poses[:, :3])


def test_the_tangent_takes_the_place_of_the_first_quaternion_column(poses):
    # Scalar first, quaternion in front of the positions.
    table = np.column_stack([poses[:, 6], poses[:, 3:6], poses[:, :3]])
    tangent = QuaternionTangentSpace([0, 1, 2, 3], scalar_first=True).fit(table)
    reference = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    Xt = tangent.transform(table)
    assert_allclose(Xt[:, :3], reference.transform(poses)[:, 3:], atol=1e-12)
    assert_array_equal(Xt[:, 3:], poses[:, :3])
    names = tangent.get_feature_names_out(["w", "qx", "qy", "qz", "x", "y", "z"])
    assert names.tolist() == ["rotvec_x", "rotvec_y", "rotvec_z", "x", "y", "z"]


def test_inverse_sign_is_continuous_along_a_continuous_tangent_path(poses):
    tangent = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    # Through angles past 180°, where a canonical (w >= 0) quaternion would flip.
    s = np.linspace(-1.0, 1.0, 4001)[:, None]
    path = np.column_stack([np.zeros((len(s), 3)), 3.5 * s * [0.2, 0.3, 0.93]])
    quaternions = tangent.inverse_transform(path)[:, 3:]
    assert np.min(np.sum(quaternions[1:] * quaternions[:-1], axis=1)) > 0.99


def test_fit_warns_when_the_orientations_stray_far_from_the_reference():
    _, Y, _ = make_pose_demos(n_demos=2, n_points=50, yaw=340.0, random_state=0)
    with pytest.warns(UserWarning, match="tangent chart"):
        QuaternionTangentSpace([3, 4, 5, 6]).fit(Y)
    _, Y, _ = make_pose_demos(n_demos=2, n_points=50, yaw=230.0, random_state=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fitted = QuaternionTangentSpace([3, 4, 5, 6]).fit(Y)
    assert 110.0 < fitted.max_angle_ < 125.0


def test_degenerate_quaternions_give_finite_output():
    table = np.array(
        [[0.0, 0.0, 0.0, 0.0], [1e-300, 0.0, 0.0, 0.0], [1e300, 1e300, 0.0, 0.0]]
    )
    # The zero and the huge rows lie 180° from the mean: the chart warns of it.
    with pytest.warns(UserWarning, match="180.0° from the mean rotation"):
        tangent = QuaternionTangentSpace([0, 1, 2, 3]).fit(table)
    Xt = tangent.transform(table)
    assert np.all(np.isfinite(Xt))
    back = tangent.inverse_transform(np.array([[1e300, -1e300, 0.0], [0.0, 0, 0]]))
    assert np.all(np.isfinite(back))
    assert_allclose(np.linalg.norm(back, axis=1), 1.0)


def test_partial_transform_keeps_free_coordinates_free(poses):
    tangent = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    via = poses[:2].copy()
    via[0, 1] = np.nan  # a free position
    via[1, 3:] = np.nan  # a free orientation
    Xt = tangent.transform_partial(via)
    assert np.isnan(Xt[0, 1]) and np.all(np.isfinite(Xt[0, 3:]))
    assert_allclose(Xt[0, 3:], tangent.transform(poses[:1])[0, 3:])
    assert np.all(np.isnan(Xt[1, 3:])) and np.all(np.isfinite(Xt[1, :3]))
    via[1, 3] = 0.5  # partly given: no orientation
    with pytest.raises(ValueError, match="whole or not at all"):
        tangent.transform_partial(via)


@pytest.mark.parametrize(
    "columns", [[0, 1, 2], [3, 4, 5, 7], [3, 3, 4, 5], [3.0, 4.0, 5.0, 6.0]]
)
def test_bad_quaternion_columns_name_the_parameter(poses, columns):
    with pytest.raises(ValueError, match="quaternion_columns"):
        QuaternionTangentSpace(columns).fit(poses)


def test_estimator_conventions_on_pose_tables(poses):
    """What the generic checks test on 3 columns, here on 7."""
    tangent = QuaternionTangentSpace([3, 4, 5, 6])
    with pytest.raises(NotFittedError):
        tangent.transform(poses)
    assert tangent.fit(poses) is tangent
    Xt = tangent.transform(poses)
    assert_allclose(clone(tangent).fit(poses).transform(poses), Xt)  # idempotent
    assert_allclose(pickle.loads(pickle.dumps(tangent)).transform(poses), Xt)
    order = np.random.default_rng(1).permutation(len(poses))
    assert_allclose(tangent.transform(poses[order]), Xt[order])  # row-wise
    assert_allclose(tangent.transform(poses[:7]), Xt[:7])
    assert tangent.fit_transform(np.asfortranarray(poses)).shape == (len(poses), 6)
    assert tangent.n_features_in_ == 7 and tangent.n_features_out_ == 6
    with pytest.raises(ValueError, match="features"):
        tangent.transform(poses[:, :6])
    bad = poses.copy()
    bad[0, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        tangent.transform(bad)
    with pytest.raises(ValueError, match="columns"):
        tangent.inverse_transform(Xt[:, :5])
    assert tangent.get_params() == clone(tangent).get_params()


def test_reference_is_the_mean_rotation(poses):
    tangent = QuaternionTangentSpace([3, 4, 5, 6]).fit(poses)
    mean = Rotation.from_quat(poses[:, 3:]).mean()
    assert (tangent.reference_.inv() * mean).magnitude() < 1e-12
