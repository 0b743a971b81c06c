"""RuleSet, the fitted rules as one value, and Type2FuzzyRegressor.with_rules."""

import pickle

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import OutputBounds, RuleSet, predict_model


@pytest.fixture(scope="module")
def letter():
    return make_letter_demos("G", n_demos=5, random_state=0)


@pytest.fixture(scope="module")
def fitted(letter):
    X, y, groups = letter
    return Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)


def _t(n=300):
    return np.linspace(-0.2, 2.2, n)[:, None]


def test_one_pass_equals_each_model_alone(fitted, letter):
    X, y, groups = letter
    other = Type2FuzzyRegressor(4, random_state=1).fit(X, y, groups=groups)
    # Models of 6 and 4 rules packed together: the padding changes nothing.
    rules = RuleSet.concatenate([fitted.rules_, other.rules_])
    assert rules.n_outputs == 4 and rules.n_inputs == 1
    mean, std = rules.predict(_t(), return_std=True)
    for r, model in enumerate(rules.models):
        alone_mean, alone_std = predict_model(model, _t(), return_std=True)
        np.testing.assert_allclose(mean[:, r], alone_mean, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(std[:, r], alone_std, rtol=1e-12, atol=1e-12)
    memberships = rules.memberships(_t())
    np.testing.assert_array_equal(memberships[2:, 4:], 0.0)
    np.testing.assert_allclose(memberships.sum(axis=1), 1.0)


def _sample_inputs(n_inputs, n=40):
    t = np.linspace(-0.3, 2.3, n)
    return np.column_stack([t, np.sin(3.0 * t)][:n_inputs])


@pytest.mark.parametrize(
    "n_inputs, fuzzifier, padded",
    [(1, 2.0, False), (1, 2.0, True), (1, 3.0, False), (2, 2.0, True)],
)
def test_one_sample_and_blocks_equal_one_pass(letter, n_inputs, fuzzifier, padded):
    from t2fmp_sklearn import GKClustering

    X, y, groups = letter
    X = _sample_inputs(n_inputs, len(X)) if n_inputs > 1 else X
    models = [
        Type2FuzzyRegressor(
            k,
            clusterer=GKClustering(fuzzifier=fuzzifier, tol=1e-2),
            # The second input is not a demonstration's own: no robust weights.
            robust_threshold=None,
            random_state=0,
        ).fit(X, y, groups=groups)
        for k in ((6, 4) if padded else (6,))
    ]
    rules = RuleSet.concatenate([m.rules_ for m in models])
    assert rules.stack.packed_blend.row() is not None  # the one-sample path applies
    queries = _sample_inputs(n_inputs)
    whole = rules.predict(queries)
    # One sample at a time (a control loop): the flat one-sample path.
    rows = np.vstack([rules.predict(queries[i : i + 1]) for i in range(len(queries))])
    extent = np.abs(whole).max()
    np.testing.assert_allclose(rows, whole, rtol=1e-12, atol=1e-12 * extent)
    # Many blocks of a few samples: the same as one block.
    many = _sample_inputs(n_inputs, 700)
    blocked = RuleSet(rules.models, rules.input_units)
    blocked.stack.block_elements = 1
    assert 2 * blocked.stack.block_rows() < len(many)
    np.testing.assert_allclose(blocked.predict(many), rules.predict(many), rtol=1e-13)


def test_new_rule_sets_leave_the_old_one_unchanged(fitted):
    rules = fitted.rules_
    before = rules.predict(_t())
    step = np.r_[1.0, np.zeros(rules.n_inputs)]  # on the intercepts
    shifted = [
        m._replace(lower_coef=m.lower_coef + step, upper_coef=m.upper_coef + step)
        for m in rules.models
    ]
    new = rules.with_coefficients(shifted)
    # A constant added to every local model moves the convex blend of Eq. (18).
    np.testing.assert_allclose(new.predict(_t()), before + 1.0, rtol=1e-12)
    np.testing.assert_array_equal(rules.predict(_t()), before)
    # The antecedents are shared, and give what packing them again gives.
    assert new.stack.projection is rules.stack.projection
    np.testing.assert_array_equal(
        new.predict(_t()), rules.with_models(shifted).predict(_t())
    )
    with pytest.raises(ValueError, match="same rules"):
        rules.with_coefficients(shifted[:1])
    assert rules.with_models(rules.models[1:]).n_outputs == 1


def test_rule_sets_check_their_models(fitted, letter):
    with pytest.raises(TypeError, match="Type2FuzzyModel"):
        RuleSet([])
    with pytest.raises(TypeError, match="Type2FuzzyModel"):
        RuleSet([np.zeros(3)])
    X, y, groups = letter
    two = Type2FuzzyRegressor(3, random_state=0).fit(np.c_[X, X**2], y)
    with pytest.raises(ValueError, match="inputs"):
        RuleSet([fitted.rules_[0], two.rules_[0]])


def test_pickle_leaves_the_packed_arrays_out(fitted):
    rules = fitted.rules_
    expected = rules.predict(_t())
    assert rules._stack is not None  # built by the predictions above
    restored = pickle.loads(pickle.dumps(rules))
    assert restored._stack is None and restored.n_outputs == rules.n_outputs
    np.testing.assert_array_equal(restored.predict(_t()), expected)
    assert "ModelStack" not in str(pickle.dumps(rules))


def test_derivatives_on_standardised_inputs_are_those_in_the_data_units(fitted):
    rules = fitted.rules_
    mean, scale = np.array([1.0]), np.array([0.6])
    plain = RuleSet(rules.models).predict_derivatives(_t(50), order=2)
    units = RuleSet(rules.models, input_units=(mean, scale))
    standard = units.predict_derivatives(_t(50), order=2)
    for a, b in zip(plain, standard, strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())


def test_with_rules_builds_a_new_fitted_regressor(fitted, letter):
    X, y, groups = letter
    rules = fitted.rules_
    scaled = rules.with_models(
        [m._replace(lower_coef=2 * m.lower_coef, upper_coef=2 * m.upper_coef)
         for m in rules.models]
    )
    bounds = [OutputBounds(output=0, lower=-50.0)]
    new = fitted.with_rules(scaled, constraints=bounds)
    assert new is not fitted and new.rules_ is scaled and fitted.rules_ is rules
    assert new.constraints is bounds and fitted.constraints is None  # set_params
    assert new.get_params()["n_clusters"] == fitted.n_clusters
    np.testing.assert_array_equal(new.n_iter_, fitted.n_iter_)
    np.testing.assert_allclose(new.predict(_t()), 2 * fitted.predict(_t()))
    assert new.models_ == list(scaled.models)
    with pytest.raises(AttributeError):
        new.models_ = []
    with pytest.raises(TypeError, match="RuleSet"):
        fitted.with_rules(list(rules.models))
    with pytest.raises(ValueError, match="output model"):
        fitted.with_rules(rules.with_models(rules.models[:1]))
    with pytest.raises(NotFittedError):
        Type2FuzzyRegressor().with_rules(rules)
