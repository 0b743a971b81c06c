"""The shared fuzzy mathematics against naive per-sample reference loops."""

import numpy as np
import pytest

from t2fmp_sklearn._fuzzy_math import (
    moments_to_covariances,
    quadratic_features,
)
from t2fmp_sklearn.cluster import (
    fuzzy_covariances,
    fuzzy_memberships,
    norm_inducing_matrices,
    regularize_covariances,
    squared_norm_distances,
)


def _random_spd(rng, n_clusters, d):
    B = rng.normal(size=(n_clusters, d, d))
    return B @ B.transpose(0, 2, 1) + 0.1 * np.eye(d)


def _naive_distances(X, centers, A):
    out = np.empty((len(X), len(centers)))
    for k, x in enumerate(X):
        for l, c in enumerate(centers):
            out[k, l] = (x - c) @ A[l] @ (x - c)
    return out


def _naive_memberships(D, m):
    """Eq. (5) literally, with the two special cases for zero distances."""
    n, L = D.shape
    U = np.zeros_like(D)
    for k in range(n):
        zeros = np.flatnonzero(D[k] == 0)
        if zeros.size:
            U[k, zeros] = 1.0 / zeros.size
            continue
        for l in range(L):
            U[k, l] = 1.0 / sum((D[k, l] / D[k, j]) ** (1 / (m - 1)) for j in range(L))
    return U


@pytest.mark.parametrize("d", [1, 2, 3, 5])
def test_squared_norm_distances_match_naive_loop(d):
    rng = np.random.default_rng(d)
    X = rng.normal(size=(40, d)) * 3 + 10
    centers = rng.normal(size=(4, d)) + 10
    A = _random_spd(rng, 4, d)
    np.testing.assert_allclose(
        squared_norm_distances(X, centers, A),
        _naive_distances(X, centers, A),
        rtol=1e-9,
        atol=1e-9,
    )


@pytest.mark.parametrize("m", [1.1, 1.5, 2.0, 3.0, 7.3])
def test_fuzzy_memberships_match_eq5(m):
    rng = np.random.default_rng(0)
    D = rng.random((30, 5)) * 4
    D[3, 2] = 0.0  # one zero distance: crisp membership
    D[7, [1, 4]] = 0.0  # two zero distances: shared
    U = fuzzy_memberships(D, m)
    np.testing.assert_allclose(U, _naive_memberships(D, m), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(U.sum(axis=1), 1.0)
    assert U.min() >= 0.0 and U.max() <= 1.0


def test_fuzzy_memberships_extreme_values_stay_finite():
    D = np.array([[1e-300, 1e300, 1.0], [0.0, 0.0, 0.0], [5e-324, 1e-320, 1e308]])
    for m in (1.0001, 1.01, 2.0, 50.0):
        U = fuzzy_memberships(D, m)
        assert np.all(np.isfinite(U))
        np.testing.assert_allclose(U.sum(axis=1), 1.0)
    # All distances equal (a point equidistant from every centre): uniform memberships.
    np.testing.assert_allclose(fuzzy_memberships(np.ones((2, 4)), 2.0), 0.25)


def test_fuzzy_covariances_match_naive_loop():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(25, 3))
    centers = rng.normal(size=(2, 3))
    W = rng.random((25, 2))
    expected = np.zeros((2, 3, 3))
    for l in range(2):
        for k in range(25):
            diff = X[k] - centers[l]
            expected[l] += W[k, l] * np.outer(diff, diff)
        expected[l] /= W[:, l].sum()
    np.testing.assert_allclose(fuzzy_covariances(X, centers, W), expected, rtol=1e-12)


def test_moments_give_weighted_means_and_eq7_covariances():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(50, 2))
    W = rng.random((3, 50))
    centers, cov, totals = moments_to_covariances(W @ quadratic_features(X).T, 2)
    np.testing.assert_allclose(centers, (W @ X) / W.sum(axis=1)[:, None])
    np.testing.assert_allclose(cov, fuzzy_covariances(X, centers, W.T), atol=1e-12)
    np.testing.assert_allclose(totals, W.sum(axis=1))


def test_regularize_limits_condition_and_repairs_zero_matrices():
    flat = np.array([[[4.0, 2.0], [2.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]]])
    cov, eig, vec = regularize_covariances(flat, max_condition=1e4)
    assert np.all(eig > 0)
    assert np.all(eig[:, -1] / eig[:, 0] <= 1e4 * (1 + 1e-9))
    np.testing.assert_allclose(cov, vec @ (eig[:, :, None] * vec.transpose(0, 2, 1)))
    # A regular matrix is left untouched.
    spd = np.array([[[2.0, 0.5], [0.5, 1.0]]])
    np.testing.assert_allclose(regularize_covariances(spd)[0], spd)


def test_regularize_blend_is_babuska_formula():
    F = np.array([[[3.0, 1.0], [1.0, 2.0]]])
    F0 = np.array([[2.0, 0.0], [0.0, 8.0]])
    cov, _, _ = regularize_covariances(F, reference_covariance=F0, blend=0.25)
    expected = 0.75 * F[0] + 0.25 * np.sqrt(np.linalg.det(F0)) * np.eye(2)
    np.testing.assert_allclose(cov[0], expected)


@pytest.mark.parametrize("volume", [1.0, 2.5])
def test_norm_inducing_matrices_eq6(volume):
    rng = np.random.default_rng(3)
    F = _random_spd(rng, 4, 3)
    eig, vec = np.linalg.eigh(F)
    A = norm_inducing_matrices(eig, vec, volume)
    for l in range(4):
        expected = (volume * np.linalg.det(F[l])) ** (1 / 3) * np.linalg.inv(F[l])
        np.testing.assert_allclose(A[l], expected, rtol=1e-10)
        assert np.linalg.det(A[l]) == pytest.approx(volume)
