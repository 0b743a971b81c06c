"""The clearance of a path is signed: its distance to the obstacle, negative inside."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from t2fmp_sklearn.datasets import make_point_cloud
from t2fmp_sklearn.environment import EnvironmentClassifier
from t2fmp_sklearn.environment._path_metrics import (
    penetration_depth,
    signed_clearance,
)

RADIUS = 0.5


@pytest.fixture(scope="module")
def disk():
    """A disk of radius 0.5 at the origin, its cloud and environment."""
    cloud = RADIUS * make_point_cloud("disk", 600, random_state=0)
    return cloud, EnvironmentClassifier(8, random_state=0).fit(cloud)


def _line(y, n_points=801):
    """A horizontal path from x = -2 to x = 2 at height ``y``."""
    return np.c_[np.linspace(-2.0, 2.0, n_points), np.full(n_points, y)]


def _grid_depths(environment, points, spacing=0.004):
    """Distance of each point to the nearest free node of a fine grid (Γ ≥ 1)."""
    axis = np.arange(-1.5, 1.5 + spacing, spacing)
    nodes = np.stack(np.meshgrid(axis, axis), axis=-1).reshape(-1, 2)
    free = nodes[environment.score_samples(nodes) >= 1.0]
    return cKDTree(free).query(points)[0]


def test_a_path_through_the_obstacle_has_a_negative_clearance(disk):
    cloud, env = disk
    through = _line(0.0)
    assert env.score_samples(through).min() < 1.0  # the path collides
    assert cKDTree(cloud).query(through)[0].min() < 0.01  # unsigned: looks safe
    clearance = signed_clearance(env, through, cloud)
    # Minus the depth of its deepest point, the centre: about the disk's radius
    # (the collision area Γ < 1 is about the disk).
    assert -1.5 * RADIUS < clearance < -0.8 * RADIUS


def test_the_depth_is_the_distance_to_the_free_area(disk):
    _, env = disk
    points = np.array([[0.0, 0.0], [0.2, 0.1], [-0.3, -0.25], [0.05, 0.45]])
    depth = penetration_depth(env, points, reach=3.0)
    expected = _grid_depths(env, points)
    assert np.all(depth > 0)
    # From above (directions searched), close to the grid's nearest free node.
    np.testing.assert_allclose(depth, expected, rtol=0.02, atol=0.006)


def test_a_deeper_crossing_has_a_more_negative_clearance(disk):
    cloud, env = disk
    values = [signed_clearance(env, _line(y), cloud) for y in (0.0, 0.3, 0.45)]
    assert values[0] < values[1] < values[2] < 0.0


def test_a_free_path_keeps_its_distance_to_the_cloud(disk):
    cloud, env = disk
    free = _line(1.2)
    assert env.score_samples(free).min() >= 1.0
    expected = cKDTree(cloud).query(free)[0].min()
    assert signed_clearance(env, free, cloud) == pytest.approx(expected)
    assert expected > 0.5
    np.testing.assert_array_equal(penetration_depth(env, free, reach=3.0), 0.0)
