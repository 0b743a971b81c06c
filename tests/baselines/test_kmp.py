"""Tests of KMPRegressor, its via-point modulation and kmp_superpose."""

import pickle

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import cholesky
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GridSearchCV, GroupKFold

from t2fmp_sklearn.baselines import GMRRegressor, KMPRegressor, kmp_superpose
from t2fmp_sklearn.baselines._kmp_math import data_scales
from t2fmp_sklearn.baselines._kmp_solver import EditedSystem
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import get_scorer
from t2fmp_sklearn.utils import reference_inputs


@pytest.fixture(scope="module")
def letter():
    """Four demonstrations of G on a 100-point grid (t = 0, 0.02, ..., 1.98)."""
    return make_letter_demos("G", n_demos=4, n_points=100, random_state=0)


@pytest.fixture(scope="module")
def kmp(letter):
    X, y, _ = letter
    return KMPRegressor(n_components=6, random_state=0).fit(X, y)


def _extent(y):
    return float(np.max(np.ptp(y, axis=0)))


def _naive_kmp(kmp, query):
    """KMP mean and covariance with the block matrices built entry by entry."""
    inputs, means = kmp.reference_inputs_, kmp.reference_means_
    covs, n_out = kmp.reference_covariances_, kmp.n_outputs_
    n_ref = inputs.shape[0]

    def kern(a, b):
        return np.exp(-kmp.gamma_ * np.sum((a - b) ** 2))

    K = np.zeros((n_ref * n_out, n_ref * n_out))
    sigma = np.zeros_like(K)
    for i in range(n_ref):
        for j in range(n_ref):
            K[i * n_out : (i + 1) * n_out, j * n_out : (j + 1) * n_out] = kern(
                inputs[i], inputs[j]
            ) * np.eye(n_out)
        sigma[i * n_out : (i + 1) * n_out, i * n_out : (i + 1) * n_out] = covs[i]
    # The means relative to the mean training output, which is added back.
    offset = kmp.output_offset_
    mu = (means - offset).reshape(-1)
    out_means, out_covs = [], []
    for s in query:
        k_star = np.hstack([kern(s, inputs[n]) * np.eye(n_out) for n in range(n_ref)])
        out_means.append(
            offset + k_star @ np.linalg.solve(K + kmp.mean_regularization_ * sigma, mu)
        )
        inner = k_star @ np.linalg.solve(
            K + kmp.covariance_regularization_ * sigma, k_star.T
        )
        scale = n_ref / kmp.covariance_regularization_
        out_covs.append(scale * (np.eye(n_out) - inner))
    return np.array(out_means), np.array(out_covs)


@pytest.mark.parametrize("n_features", [1, 2])
def test_prediction_matches_naive_block_formulas(n_features):
    rng = np.random.RandomState(0)
    X = rng.uniform(0.0, 1.0, (80, n_features))
    y = np.column_stack([np.sin(3 * X.sum(1)), X[:, 0] ** 2])
    kmp = KMPRegressor(n_components=3, n_reference=9, gamma=4.0, random_state=0)
    kmp.fit(X, y)
    query = rng.uniform(-0.2, 1.2, (6, n_features))
    mean, std = kmp.predict(query, return_std=True)
    naive_mean, naive_cov = _naive_kmp(kmp, query)
    assert_allclose(mean, naive_mean, rtol=1e-9, atol=1e-12)
    naive_std = np.sqrt(np.diagonal(naive_cov, axis1=1, axis2=2))
    assert_allclose(std, naive_std, rtol=1e-7, atol=1e-10)
    assert_allclose(kmp.predict_distribution(query)[1], naive_cov, atol=1e-10)


def test_reference_is_the_gmr_of_the_demonstrations(letter, kmp):
    X, y, _ = letter
    assert_allclose(kmp.reference_inputs_, np.unique(X)[:, None])
    gmr = GMRRegressor(n_components=6, random_state=0).fit(X, y)
    assert_allclose(kmp.reference_means_, gmr.predict(kmp.reference_inputs_))
    _, gmr_std = gmr.predict(kmp.reference_inputs_, return_std=True)
    ref_std = np.sqrt(np.diagonal(kmp.reference_covariances_, axis1=1, axis2=2))
    assert_allclose(ref_std, gmr_std)


def test_reference_inputs_options():
    X = np.array([[0.0], [0.5], [0.5], [2.0], [1.0]])
    assert_allclose(reference_inputs(X, None), [[0.0], [0.5], [1.0], [2.0]])
    assert_allclose(reference_inputs(X, 5), np.linspace(0, 2, 5)[:, None])
    rows = np.array([[0, 0], [0, 1], [1, 0], [1, 1], [2, 2]], dtype=float)
    picked = reference_inputs(np.vstack([rows, rows]), 3)
    assert_allclose(picked, rows[[0, 2, 4]])


def test_mean_approaches_reference_as_lambda_vanishes(letter):
    X, y, _ = letter
    errors = []
    for lam in (1e-1, 1e-3, 1e-5, 1e-7):
        kmp = KMPRegressor(
            n_components=6, n_reference=12, mean_regularization=lam, random_state=0
        ).fit(X, y)
        gap = kmp.predict(kmp.reference_inputs_) - kmp.reference_means_
        errors.append(np.max(np.abs(gap)))
    assert np.all(np.diff(errors) < 0)
    assert errors[-1] < 1e-4 * _extent(y)


def test_std_shapes_and_far_field(letter):
    X, y, _ = letter
    flat = KMPRegressor(n_components=4, random_state=0).fit(X, y[:, 0])
    mean, std = flat.predict(X[:10], return_std=True)
    assert mean.shape == (10,) and std.shape == (10,)
    kmp = KMPRegressor(n_components=4, random_state=0).fit(X, y)
    mean, std = kmp.predict(X[:10], return_std=True)
    assert mean.shape == (10, 2) and std.shape == (10, 2)
    assert np.all(std > 0)
    # Far from the reference inputs the kernel vanishes: the mean training
    # output, the largest variance N / λ_c.
    mean, std = kmp.predict([[50.0]], return_std=True)
    n_ref = kmp.reference_inputs_.shape[0]
    assert_allclose(mean[0], np.mean(y, axis=0), atol=1e-12)
    assert_allclose(std, np.sqrt(n_ref / kmp.covariance_regularization_))


@pytest.mark.parametrize("removed", [[], [0, 1], [3, 4], [10, 11], [11], [0, 5, 6, 11]])
@pytest.mark.parametrize("n_appended", [0, 3])
def test_edited_system_equals_the_factorised_edited_matrix(removed, n_appended):
    rng = np.random.RandomState(len(removed) + n_appended)
    B = rng.standard_normal((12, 12))
    A = B @ B.T + 0.5 * np.eye(12)
    upper = cholesky(A)
    original = upper.copy()
    keep = np.setdiff1d(np.arange(12), removed)
    cross = rng.standard_normal((keep.size, n_appended))
    corner = cross.T @ cross + np.eye(n_appended)
    edited = np.block([[A[np.ix_(keep, keep)], cross], [cross.T, corner]])
    rhs = rng.standard_normal((edited.shape[0], 4))
    system = EditedSystem(upper, keep, cross, corner, rhs)
    expected = np.linalg.solve(edited, rhs)
    assert_allclose(system.solution, expected, atol=1e-10)
    assert_allclose(system.solve(rhs), expected, atol=1e-10)
    quadratic = sum(sign * white.T @ white for sign, white in system.whitened(rhs))
    assert_allclose(quadratic, rhs.T @ expected, atol=1e-9)
    assert_allclose(upper, original, rtol=0, atol=0)


def _refactorised(model):
    """A copy of ``model`` whose factors come from a full factorisation."""
    return model.with_database(
        model.reference_inputs_, model.reference_means_, model.reference_covariances_
    )


def test_modulation_update_equals_full_refit(letter, kmp):
    X, y, _ = letter
    # 0.5 and 1.5 are grid times (replaced), 1.01 falls between (inserted).
    via_t = np.array([[0.5], [1.01], [1.5]])
    via_y = np.array([[0.0, 0.0], [5.0, -2.0], [-3.0, 2.0]])
    once = kmp.modulate(via_t, via_y)
    # Again, replacing a fitted entry (0.1) and an appended one (1.01).
    twice = once.modulate([[0.1], [1.0105]], [[1.0, 1.0], [2.0, 2.0]])
    assert twice.reference_inputs_.shape == once.reference_inputs_.shape
    for model in (once, twice):
        full = _refactorised(model)
        # The edited system is solved through the fitted factor, not a new one.
        assert model.mean_cholesky_ is kmp.mean_cholesky_
        assert_allclose(model.dual_coef_, full.dual_coef_, atol=1e-8 * _extent(y))
        mean, std = model.predict(X[:100], return_std=True)
        full_mean, full_std = full.predict(X[:100], return_std=True)
        assert_allclose(mean, full_mean, atol=1e-8 * _extent(y))
        assert_allclose(std, full_std, rtol=1e-6, atol=1e-8)


def test_update_rule_replaces_near_entries_and_inserts_others(kmp):
    n_ref = kmp.reference_inputs_.shape[0]
    on_grid = kmp.modulate([[0.5]], [[0.0, 0.0]])
    assert on_grid.reference_inputs_.shape[0] == n_ref
    assert np.sum(np.isclose(on_grid.reference_inputs_[:, 0], 0.5)) == 1
    between = kmp.modulate([[0.51]], [[0.0, 0.0]])
    assert between.reference_inputs_.shape[0] == n_ref + 1
    # A wider threshold makes the same via-point replace its neighbour.
    assert kmp.via_replace_distance_ < 0.01  # "scale": under the grid step
    wide = clone(kmp).set_params(via_replace_distance=0.011)
    wide.fit(*make_letter_demos("G", n_demos=4, n_points=100, random_state=0)[:2])
    assert wide.modulate([[0.51]], [[0.0, 0.0]]).reference_inputs_.shape[0] == n_ref


@pytest.mark.parametrize("via_time", [[0.5], [1.01]])
def test_modulation_passes_through_via_points(letter, kmp, via_time):
    _, y, _ = letter
    via_t = np.array([via_time, [1.5]])
    via_y = np.array([[2.0, -4.0], [-6.0, 3.0]])
    tight = kmp.modulate(via_t, via_y, via_covariance=1e-10)
    assert np.max(np.abs(tight.predict(via_t) - via_y)) <= 1e-6 * _extent(y)
    default = kmp.modulate(via_t, via_y)
    assert np.max(np.abs(default.predict(via_t) - via_y)) <= 1e-3 * _extent(y)


def test_nan_outputs_are_left_free(letter, kmp):
    X, y, _ = letter
    via_t = np.array([[0.5], [1.2]])
    via_y = np.array([[2.0, np.nan], [np.nan, -4.0]])
    free = kmp.modulate(via_t, via_y, via_covariance=1e-10)
    trajectory = free.predict(X[:100])
    assert np.all(np.isfinite(trajectory))
    assert_allclose(free.predict(via_t)[[0, 1], [0, 1]], [2.0, -4.0], atol=1e-5)
    # A free output carries no information: any value with a huge variance in
    # its place gives the same trajectory.
    for filler in (-1e3, 1e3):
        cov = np.array([np.diag([1e-10, 1e14]), np.diag([1e14, 1e-10])])
        explicit = kmp.modulate(
            via_t, np.where(np.isnan(via_y), filler, via_y), via_covariance=cov
        )
        assert_allclose(explicit.predict(X[:100]), trajectory, atol=1e-4 * _extent(y))


def test_original_is_not_changed_by_modulate(letter, kmp):
    X, _, _ = letter
    before = {
        name: np.copy(getattr(kmp, name))
        for name in (
            "reference_inputs_",
            "reference_means_",
            "reference_covariances_",
            "mean_cholesky_",
            "covariance_cholesky_",
            "dual_coef_",
        )
    }
    prediction = kmp.predict(X[:100])
    modulated = kmp.modulate([[0.5], [1.01]], [[0.0, 0.0], [1.0, np.nan]])
    assert modulated is not kmp
    for name, value in before.items():
        assert_allclose(getattr(kmp, name), value, rtol=0, atol=0)
    assert_allclose(kmp.predict(X[:100]), prediction, rtol=0, atol=0)
    assert modulated.get_params() == kmp.get_params()


def test_single_output_modulation_accepts_1d_via_outputs(letter):
    X, y, _ = letter
    flat = KMPRegressor(n_components=4, random_state=0).fit(X, y[:, 1])
    modulated = flat.modulate([[0.3], [1.7]], [1.0, -1.0], via_covariance=1e-10)
    assert_allclose(modulated.predict([[0.3], [1.7]]), [1.0, -1.0], atol=1e-5)


def test_bad_input_raises_clear_errors(letter, kmp):
    X, y, _ = letter
    with pytest.raises(NotFittedError):
        KMPRegressor().modulate([[0.5]], [[0.0, 0.0]])
    with pytest.raises(NotFittedError):
        KMPRegressor().predict(X)
    bad = X.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        KMPRegressor(n_components=2).fit(bad, y)
    with pytest.raises(ValueError, match="features"):
        kmp.predict(np.hstack([X, X]))
    with pytest.raises(ValueError, match=r"via_inputs must have shape \(n_points, 1\)"):
        kmp.modulate([[0.5, 1.0]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match=r"via_outputs must have shape \(1, 2\)"):
        kmp.modulate([[0.5]], [[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="NaN"):
        kmp.modulate([[np.nan]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match="infinity"):
        kmp.modulate([[0.5]], [[np.inf, 0.0]])
    with pytest.raises(ValueError, match="no desired output"):
        kmp.modulate([[0.5]], [[np.nan, np.nan]])
    with pytest.raises(ValueError, match="positive definite"):
        kmp.modulate([[0.5]], [[0.0, 0.0]], via_covariance=-np.eye(2))
    with pytest.raises(ValueError, match="positive"):
        kmp.modulate([[0.5]], [[0.0, 0.0]], via_covariance=0.0)
    with pytest.raises(ValueError, match="of each other"):
        kmp.modulate([[0.5], [0.5001]], [[0.0, 0.0], [1.0, 1.0]])


def _two_references(letter):
    X, y, _ = letter
    low = KMPRegressor(n_components=6, random_state=0).fit(X, y)
    high = KMPRegressor(n_components=6, random_state=0).fit(X, y + [8.0, -6.0])
    return low, high


def _first_half(X):
    """Priority 1 before t = 0.9, 0 after t = 1.1, linear in between."""
    first = np.clip((1.1 - X[:, 0]) / 0.2, 0.0, 1.0)
    return np.column_stack([first, 1.0 - first])


def test_superposition_follows_the_prioritised_reference(letter):
    X, _, _ = letter
    low, high = _two_references(letter)
    grid = X[:100]
    fused = kmp_superpose([low, high], _first_half, grid)
    prediction = fused.predict(grid)
    to_low = np.linalg.norm(prediction - low.predict(grid), axis=1)
    to_high = np.linalg.norm(prediction - high.predict(grid), axis=1)
    # Away from the trajectory ends and the switch at t = 1, the fused KMP is
    # far closer to the prioritised reference; not equal to it, as its refit
    # (λ = 1, the KMP variances as Σ) smooths and shrinks towards its zero prior.
    early = (grid[:, 0] > 0.15) & (grid[:, 0] < 0.75)
    late = (grid[:, 0] > 1.25) & (grid[:, 0] < 1.85)
    assert np.all(to_low[early] < 0.15 * to_high[early])
    assert np.all(to_high[late] < 0.15 * to_low[late])
    # A callable and its values give the same result.
    from_values = kmp_superpose([low, high], _first_half(grid), grid)
    assert_allclose(from_values.predict(grid), prediction)
    assert fused.reference_model_ is None
    assert np.all(np.isfinite(fused.modulate([[1.0]], [[0.0, 0.0]]).predict(grid)))


def test_superposition_fuses_gaussians_with_scaled_precisions(letter):
    X, _, _ = letter
    low, high = _two_references(letter)
    grid = X[:100]
    fused = kmp_superpose([low, high], _first_half, grid)
    gammas = _first_half(grid)
    (mean_a, cov_a), (mean_b, cov_b) = (
        est.predict_distribution(grid) for est in (low, high)
    )
    for n in range(grid.shape[0]):
        # (Σ_u / γ_u)^-1 written out, skipping zero priorities.
        terms = [
            (np.linalg.inv(cov / g), mean)
            for g, cov, mean in (
                (gammas[n, 0], cov_a[n], mean_a[n]),
                (gammas[n, 1], cov_b[n], mean_b[n]),
            )
            if g > 0
        ]
        precision = sum(p for p, _ in terms)
        expected_cov = np.linalg.inv(precision)
        expected_mean = expected_cov @ sum(p @ m for p, m in terms)
        assert_allclose(fused.reference_means_[n], expected_mean, atol=1e-8)
        assert_allclose(fused.reference_covariances_[n], expected_cov, atol=1e-10)


def test_superposition_validates_its_arguments(letter):
    X, _, _ = letter
    low, high = _two_references(letter)
    grid = X[:100]
    with pytest.raises(ValueError, match="at least one"):
        kmp_superpose([], _first_half, grid)
    with pytest.raises(TypeError, match="KMPRegressor"):
        kmp_superpose([low, GMRRegressor()], _first_half, grid)
    with pytest.raises(ValueError, match="sum to 1"):
        kmp_superpose([low, high], np.full((100, 2), 0.4), grid)
    with pytest.raises(ValueError, match="non-negative"):
        kmp_superpose([low, high], np.tile([1.5, -0.5], (100, 1)), grid)
    with pytest.raises(ValueError, match=r"shape \(100, 2\)"):
        kmp_superpose([low, high], np.ones((100, 1)), grid)


def test_pickle_and_clone(letter, kmp):
    X, _, _ = letter
    restored = pickle.loads(pickle.dumps(kmp))
    assert_allclose(restored.predict(X[:50]), kmp.predict(X[:50]))
    modulated = restored.modulate([[0.5]], [[0.0, 0.0]])
    assert_allclose(
        modulated.predict(X[:50]), kmp.modulate([[0.5]], [[0.0, 0.0]]).predict(X[:50])
    )
    fresh = clone(kmp)
    assert not hasattr(fresh, "dual_coef_")


def test_grid_search_over_demonstrations():
    X, y, groups = make_letter_demos("G", n_demos=4, n_points=50, random_state=0)
    search = GridSearchCV(
        KMPRegressor(n_components=5, random_state=0),
        {"mean_regularization": [0.1, 1.0]},
        cv=GroupKFold(n_splits=2),
        scoring=get_scorer("neg_trajectory_error"),
    ).fit(X, y, groups=groups)
    assert search.best_params_["mean_regularization"] in (0.1, 1.0)
    assert np.all(np.isfinite(search.cv_results_["mean_test_score"]))
    assert search.best_score_ < 0


def test_scale_settings_make_kmp_unit_free(letter):
    X, y, groups = letter
    query = X[:100]
    base = KMPRegressor(n_components=6, random_state=0).fit(X, y)
    scaled = KMPRegressor(n_components=6, random_state=0).fit(5.0 * X, 100.0 * y)
    assert_allclose(scaled.gamma_, base.gamma_ / 25.0)
    assert_allclose(scaled.mean_regularization_, base.mean_regularization_ / 1e4)
    assert_allclose(scaled.via_covariance_, base.via_covariance_ * 1e4)
    # The same units for inputs and outputs leave the GMR reference as it is
    # (without its absolute reg_covar): the KMP scales with them.
    exact = GMRRegressor(reg_covar=0.0)
    base = KMPRegressor(n_components=6, reference=exact, random_state=0).fit(X, y)
    both = KMPRegressor(n_components=6, reference=exact, random_state=0)
    both.fit(100.0 * X, 100.0 * y)
    assert_allclose(
        both.predict(100.0 * query) / 100.0, base.predict(query), atol=1e-9 * _extent(y)
    )
    # Fixed settings are used as given (the KMP authors' letter settings).
    authors = KMPRegressor(
        n_components=6, gamma=6.0, mean_regularization=1.0, random_state=0
    ).fit(X, y)
    assert authors.gamma_ == 6.0 and authors.mean_regularization_ == 1.0


def test_scales_of_time_grids_and_constant_data():
    t = np.linspace(0.0, 2.0, 201)[:, None]
    input_scale, output_scale = data_scales(t, np.hstack([t, 3 * t]))
    assert_allclose(input_scale, np.var(t))
    assert_allclose(output_scale, 5 * np.var(t))
    flat_in, flat_out = data_scales(np.full((5, 1), 2.0), np.zeros((5, 2)))
    # Constant data: a spread of 1e-12 of their magnitude; all zero: 1.
    assert_allclose(flat_in, (1e-12 * 2.0) ** 2)
    assert flat_out == 1.0
    tiny_in, _ = data_scales(np.full((5, 1), 2e-30), np.ones((5, 1)))
    assert_allclose(tiny_in, (1e-12 * 2e-30) ** 2)


def test_reference_configuration_is_a_sub_estimator(letter):
    X, y, _ = letter
    kmp = KMPRegressor(
        n_components=3, reference=GMRRegressor(7, reg_covar=1e-3), random_state=0
    ).fit(X, y)
    assert kmp.reference_model_.n_components == 3
    assert kmp.reference_model_.reg_covar == 1e-3
    assert kmp.reference.n_components == 7  # the parameter itself is unchanged
    assert "reference__reg_covar" in kmp.get_params()


@pytest.mark.parametrize("offset", [1e3, 1e6])
def test_offset_outputs_change_only_the_offset(letter, offset):
    X, y, _ = letter
    query = X[:100]
    base = KMPRegressor(n_components=6, random_state=0).fit(X, y).predict(query)
    shifted = KMPRegressor(n_components=6, random_state=0).fit(X, y + offset)
    mean, std = shifted.predict(query, return_std=True)
    assert np.max(np.abs(mean - offset - base)) < 0.01 * _extent(y)
    assert np.all(np.isfinite(std))


def test_offset_inputs_change_nothing(letter):
    X, y, _ = letter
    query = X[:100]
    base = KMPRegressor(n_components=6, random_state=0).fit(X, y)
    moved = KMPRegressor(n_components=6, random_state=0).fit(X + 1e6, y)
    assert np.max(
        np.abs(moved.predict(query + 1e6) - base.predict(query))
    ) < 0.01 * _extent(y)
    gradient = moved.predict_derivatives(query + 1e6, order=1)[1]
    assert_allclose(
        gradient,
        base.predict_derivatives(query, order=1)[1],
        rtol=1e-3,
        atol=1e-3 * np.max(np.abs(gradient)),
    )


def test_constant_outputs_are_reproduced(letter):
    X, _, _ = letter
    kmp = KMPRegressor(n_components=6, random_state=0).fit(X, np.full(X.shape[0], 3.0))
    mean, std = kmp.predict(X[:100], return_std=True)
    assert_allclose(mean, 3.0, atol=1e-9)
    assert np.all(np.isfinite(std))


def test_spread_does_not_depend_on_the_reference_density(letter):
    X, y, _ = letter
    query = X[:100]
    spreads = [
        KMPRegressor(n_components=6, n_reference=n, random_state=0)
        .fit(X, y)
        .predict(query, return_std=True)[1]
        for n in (100, 1000)
    ]
    ratio = np.median(spreads[1]) / np.median(spreads[0])
    assert abs(ratio - 1.0) <= 0.15


def test_huge_database_is_refused_before_allocation():
    import tracemalloc

    t = np.linspace(0.0, 10.0, 100_000)[:, None]
    y = np.column_stack([np.sin(t[:, 0]), np.cos(t[:, 0])])
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match="n_reference"):
            KMPRegressor(n_components=3, random_state=0).fit(t, y)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200 * 2**20
    with pytest.raises(ValueError, match="at most 8000 rows"):
        KMPRegressor(n_components=3, n_reference=100_000, random_state=0).fit(t, y)
    # A bounded database of the same data fits.
    kmp = KMPRegressor(n_components=3, n_reference=200, random_state=0).fit(t, y)
    assert kmp.reference_inputs_.shape == (200, 1)


def test_modulation_beyond_the_system_limit_is_refused(letter, kmp, monkeypatch):
    from t2fmp_sklearn.baselines import _kmp_math

    monkeypatch.setattr(_kmp_math, "MAX_SYSTEM_SIZE", 2 * 100 + 2 * 5)
    times = np.linspace(0.011, 1.971, 10)[:, None]  # off the grid: appended
    with pytest.raises(ValueError, match="at most 210 rows"):
        kmp.modulate(times, kmp.predict(times))
    assert kmp.modulate(times[:5], kmp.predict(times[:5])).dual_coef_.shape == (105, 2)


@pytest.mark.parametrize("factor", [1e300, 1e-300])
def test_data_scales_beyond_the_float_range_are_refused(letter, factor):
    X, y, _ = letter
    with pytest.raises(ValueError, match="y leaves the float range"):
        KMPRegressor(n_components=3, random_state=0).fit(X, y * factor)


def test_a_via_point_may_replace_the_only_reference_entry(letter):
    X, y, _ = letter
    kmp = KMPRegressor(n_components=3, random_state=0).fit(np.zeros_like(X), y)
    assert kmp.reference_inputs_.shape == (1, 1)
    via = kmp.modulate([[0.0]], [[1.0, -2.0]], via_covariance=1e-10)
    assert via.reference_inputs_.shape == (1, 1)
    assert_allclose(via.predict([[0.0]]), [[1.0, -2.0]], atol=1e-6)
