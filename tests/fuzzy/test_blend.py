"""The blend kernel: one computation of the reproduction and its derivatives."""

import numpy as np
import pytest

from t2fmp_sklearn import GKClustering, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import ModelStack, RuleSet, blend, interval_weights
from t2fmp_sklearn.fuzzy._blend import _staged


def _fit(n_inputs=1, fuzzifier=2.0, n_clusters=6, **params):
    if n_inputs == 1:
        X, y, groups = make_letter_demos("G", n_demos=5, random_state=0)
    else:
        rng = np.random.default_rng(0)
        X = rng.uniform(-1, 1, (300, n_inputs))
        y = np.c_[np.sin(2 * X[:, 0]) + X[:, 1] ** 2, X.prod(axis=1)]
        groups = None
        params.setdefault("membership_spread", 0.05)
    clusterer = GKClustering(fuzzifier=fuzzifier, tol=1e-2)
    model = Type2FuzzyRegressor(
        n_clusters, clusterer=clusterer, random_state=0, **params
    ).fit(X, y, groups=groups)
    return model, X


def _queries(X, n=41):
    rng = np.random.default_rng(3)
    low, high = X.min(axis=0), X.max(axis=0)
    return low + (high - low) * rng.uniform(-0.1, 1.1, (n, X.shape[1]))


@pytest.mark.parametrize(
    "n_inputs, fuzzifier", [(1, 2.0), (1, 3.0), (1, 1.6), (2, 2.0), (3, 2.5)]
)
@pytest.mark.parametrize("order", [0, 1, 2])
def test_packed_path_equals_the_staged_one(n_inputs, fuzzifier, order):
    model, X = _fit(n_inputs, fuzzifier)
    stack = model.rules_.stack
    assert stack.packed.size == stack.shape[0]  # the defaults take the packed path
    Z = model.rules_.standardise(_queries(X))
    packed = blend(stack, Z, order)
    staged, _ = _staged(stack, Z, order)
    for a, b in zip(packed, staged, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())


@pytest.mark.parametrize("n_inputs", [1, 2])
def test_one_sample_path_equals_the_block_path(n_inputs):
    model, X = _fit(n_inputs)
    stack = model.rules_.stack
    assert stack.packed_blend.row() is not None
    Z = model.rules_.standardise(_queries(X, 9))
    whole = blend(stack, Z, 2)
    for i in range(len(Z)):
        single = blend(stack, Z[i : i + 1], 2)
        for a, b in zip(single, whole, strict=True):
            np.testing.assert_allclose(a[0], b[i], rtol=1e-12, atol=1e-12)


def test_mixed_stacks_reproduce_each_model_as_alone():
    packed, X = _fit(1, 2.0)
    clip, _ = _fit(1, 2.0, interval="clip")
    other, _ = _fit(1, 3.0, n_clusters=4)
    rules = RuleSet.concatenate([packed.rules_, clip.rules_, other.rules_])
    stack = rules.stack
    assert stack.packed.tolist() == [0, 1] and stack.staged.tolist() == [2, 3, 4, 5]
    t = _queries(X)
    together = rules.predict_derivatives(t, 2)
    alone = [m.rules_.predict_derivatives(t, 2) for m in (packed, clip, other)]
    for i in range(3):
        expected = np.concatenate([a[i] for a in alone], axis=1)
        np.testing.assert_allclose(together[i], expected, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("n_inputs", [1, 2])
def test_derivatives_equal_finite_differences(n_inputs):
    model, X = _fit(n_inputs)
    t = _queries(X, 7)
    y, dy, d2y = model.predict_derivatives(t, 2)
    h = 1e-5 * np.ptp(X, axis=0)
    for i in range(n_inputs):
        step = np.zeros(n_inputs)
        step[i] = h[i]
        up, down = model.predict(t + step), model.predict(t - step)
        np.testing.assert_allclose(dy[:, :, i], (up - down) / (2 * h[i]), rtol=1e-5,
                                   atol=1e-6 * np.abs(dy).max())
        d_up = model.predict_derivatives(t + step, 1)[1]
        d_down = model.predict_derivatives(t - step, 1)[1]
        np.testing.assert_allclose(d2y[:, :, :, i], (d_up - d_down) / (2 * h[i]),
                                   rtol=1e-4, atol=1e-5 * np.abs(d2y).max())


def test_interval_weights_sum_to_one_with_their_derivatives():
    model, X = _fit(2)
    stack = model.rules_.stack
    Z = model.rules_.standardise(_queries(X))
    for staged in (False, True):
        mu, w, gw, _ = interval_weights(stack, Z, 1, staged=staged)
        np.testing.assert_allclose(mu.sum(axis=1), 1.0)
        np.testing.assert_allclose(w.sum(axis=2), 1.0)
        np.testing.assert_allclose(gw.sum(axis=2), 0.0, atol=1e-12)
    fast = interval_weights(stack, Z, 1)
    slow = interval_weights(stack, Z, 1, staged=True)
    for a, b in zip(fast[:3], slow[:3], strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-13)


def test_far_inputs_stay_finite():
    model, X = _fit(1)
    far = np.array([[1e6], [-1e6]])
    values = model.rules_.predict_derivatives(far, 2)
    assert all(np.all(np.isfinite(v)) for v in values)
    # The packed stack is rebuilt from the models alone, on the same path.
    assert ModelStack(model.rules_.standard_models()).packed.size == 2


@pytest.mark.parametrize("interval", ["proportional", "smooth-clip", "clip"])
@pytest.mark.parametrize("n_inputs", [1, 2])
def test_weights_and_outputs_reproduce_predict(interval, n_inputs):
    model, X = _fit(n_inputs, interval=interval)
    Xq = _queries(X)
    mu, w, y = model.rules_.weights_and_outputs(Xq)
    expected = model.predict(Xq).reshape(len(Xq), -1)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(y, expected, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(w.sum(axis=2), 1.0, rtol=1e-12)  # each bound
    ref_mu, ref_w, _, _ = model.rules_.interval_weights(Xq)
    np.testing.assert_array_equal(mu, ref_mu)
    np.testing.assert_array_equal(w, ref_w)


def test_new_coefficients_reuse_the_packed_antecedents():
    from t2fmp_sklearn.fuzzy._blend import PackedBlend

    model, X = _fit(1)
    stack = model.rules_.stack
    Z = model.rules_.standardise(_queries(X))
    blend(stack, Z, 2)  # packs the learned stack and its one-input path
    rng = np.random.default_rng(1)
    models = [
        m._replace(
            lower_coef=m.lower_coef + rng.normal(size=m.lower_coef.shape),
            upper_coef=m.upper_coef + rng.normal(size=m.upper_coef.shape),
        )
        for m in stack.models
    ]
    shared = stack.with_coefficients(models)
    fresh = PackedBlend(shared)
    reused = shared.packed_blend
    assert reused.projection is stack.packed_blend.projection  # not packed again
    np.testing.assert_array_equal(reused.gains, fresh.gains)
    for a, b in zip(reused.line(), fresh.line(), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=0.0)
    staged, _ = _staged(shared, Z, 2)
    for a, b in zip(blend(shared, Z, 2), staged, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())


@pytest.mark.parametrize("fuzzifier", [2.0, 1.6])
def test_unnormalised_line_path_falls_back_far_away(fuzzifier):
    # (1 / D)^q underflows for inputs 1e110 rule widths away: the ratios relative
    # to the nearest rule take over, and the result is the staged path's.
    model, X = _fit(1, fuzzifier)
    stack = model.rules_.stack
    Z = np.array([[-1e110], [-3.0], [0.2], [1e60], [1e110]])
    with np.errstate(over="ignore", invalid="ignore"):
        staged, _ = _staged(stack, Z, 0)
    (packed,) = blend(stack, Z, 0)
    assert np.all(np.isfinite(packed))
    # Far out, every rule's local model at the same huge input: compare where the
    # staged path itself stays finite, and the near inputs exactly.
    finite = np.isfinite(staged[0]).all(axis=1)
    assert finite[1:4].all()
    np.testing.assert_allclose(packed[finite], staged[0][finite], rtol=1e-10)


@pytest.mark.parametrize("fuzzifier", [2.0, 1.6])
def test_unnormalised_line_derivatives_fall_back_far_away(fuzzifier):
    # Near and moderately far, the derivatives of the unnormalised path are the
    # staged path's; 1e110 rule widths away (where (1 / D)^q nears underflow and
    # the ratios of Eq. (5) take over) the values still are, and every derivative
    # is finite (their digits there are lost to cancellation on any path).
    model, X = _fit(1, fuzzifier)
    stack = model.rules_.stack
    Z = np.array([[-3.0], [0.2], [1e3], [-1e110], [1e110]])
    with np.errstate(over="ignore", invalid="ignore"):
        staged, _ = _staged(stack, Z, 2)
    packed = blend(stack, Z, 2)
    assert all(np.all(np.isfinite(a)) for a in packed)
    for a, b in zip(packed, staged, strict=True):
        scale = np.abs(b[:3]).max()
        np.testing.assert_allclose(a[:3], b[:3], rtol=1e-9, atol=1e-12 * scale)
    finite = np.isfinite(staged[0]).all(axis=1)
    np.testing.assert_allclose(packed[0][finite], staged[0][finite], rtol=1e-10)
