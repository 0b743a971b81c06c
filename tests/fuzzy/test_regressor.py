"""Type2FuzzyRegressor: identification, reduction to type-1, composition, bad input."""

import pickle
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.cluster import fuzzy_memberships, squared_norm_distances
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import demonstration_alignment, type2_weights
from t2fmp_sklearn.fuzzy._model import global_design
from t2fmp_sklearn.metrics import get_scorer, trajectory_error


@pytest.fixture(scope="module")
def letter():
    return make_letter_demos("A", n_demos=6, random_state=0)


def _t(n=200):
    return np.linspace(0, 2, n, endpoint=False)[:, None]


def test_type1_reduction_is_an_ordinary_ts_model(letter):
    """Δμ = 0 and no output spread: the type-1 TS model with local WLS consequents."""
    X, y, groups = letter
    model = Type2FuzzyRegressor(
        6,
        membership_spread=0.0,
        output_spread=False,
        consequent="local",
        antecedent="paper",
        softening=0.0,
        random_state=0,
    ).fit(X, y, groups=groups)
    T = _t()
    prediction = model.predict(T)
    for r, m in enumerate(model.models_):
        np.testing.assert_allclose(m.lower_coef, m.upper_coef)
        mu = fuzzy_memberships(
            squared_norm_distances(T, m.centers[:, :1], m.input_norms), 2.0
        )
        type1 = np.sum(mu * (np.c_[np.ones(len(T)), T] @ m.lower_coef.T), axis=1)
        np.testing.assert_allclose(prediction[:, r], type1, rtol=1e-10, atol=1e-10)


def test_local_consequents_are_eq12_on_the_spread_data(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(
        5, consequent="local", antecedent="paper", random_state=1
    ).fit(X, y, groups=groups)
    m = model.models_[0]
    data = np.c_[X, y[:, 0]]
    mu = fuzzy_memberships(
        squared_norm_distances(data, m.centers, m.norm_matrices), 2.0
    )
    spread = mu @ np.sqrt(m.covariances[:, -1, -1])
    S = np.c_[np.ones(len(X)), X]
    for l in range(m.n_rules):
        w = np.sqrt(mu[:, l])
        lo = np.linalg.lstsq(S * w[:, None], (y[:, 0] - spread) * w, rcond=None)[0]
        up = np.linalg.lstsq(S * w[:, None], (y[:, 0] + spread) * w, rcond=None)[0]
        np.testing.assert_allclose(m.lower_coef[l], lo, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(m.upper_coef[l], up, rtol=1e-6, atol=1e-8)


def test_auto_membership_spread_is_eq8_of_the_demonstrations(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(5, random_state=0).fit(X, y, groups=groups)
    for r, m in enumerate(model.models_):
        data = np.c_[X, y[:, r]]
        mu = fuzzy_memberships(
            squared_norm_distances(data, m.centers, m.norm_matrices), 2.0
        ).reshape(6, 200, -1)
        expected = np.mean((mu.max(axis=0) - mu.min(axis=0)) / 2, axis=0)
        np.testing.assert_allclose(m.membership_spread, expected, atol=1e-8)
    assert np.all(model.membership_spread_ > 0)


def test_lower_never_exceeds_upper(letter):
    X, y, groups = letter
    for consequent in ("local", "global"):
        model = Type2FuzzyRegressor(6, consequent=consequent, random_state=0)
        model.fit(X, y, groups=groups)
        T = _t(400)
        for m in model.models_:
            memberships, lower_w, upper_w = type2_weights(m, T)
            assert np.all(lower_w >= 0) and np.all(upper_w >= 0)
            # The local output interval is ordered at each rule's own region.
            centre = np.c_[np.ones(m.n_rules), m.centers[:, :1]]
            assert np.all(np.sum(centre * (m.upper_coef - m.lower_coef), axis=1) > 0)


def test_global_consequents_minimise_the_training_error(letter):
    X, y, groups = letter
    kwargs = dict(n_clusters=6, random_state=0)
    local = Type2FuzzyRegressor(consequent="local", **kwargs).fit(X, y, groups=groups)
    glob = Type2FuzzyRegressor(consequent="global", **kwargs).fit(X, y, groups=groups)
    for r in range(2):
        sse_local = np.sum((local.predict(X)[:, r] - y[:, r]) ** 2)
        sse_global = np.sum((glob.predict(X)[:, r] - y[:, r]) ** 2)
        assert sse_global < sse_local
        # Normal equations: the residual is orthogonal to the design.
        m = glob.models_[r]
        _, lw, uw = type2_weights(m, X)
        lo_t, up_t = global_design(np.c_[np.ones(len(X)), X], lw, uw)
        residual = y[:, r] - glob.predict(X)[:, r]
        gradient = (lo_t + up_t) @ residual
        assert np.max(np.abs(gradient)) < 1e-6 * np.abs(y[:, r]).sum()


def test_without_groups_identical_inputs_are_aligned(letter):
    X, y, groups = letter
    np.testing.assert_array_equal(
        demonstration_alignment(X, None), demonstration_alignment(X, groups)
    )
    a = Type2FuzzyRegressor(5, random_state=0).fit(X, y, groups=groups)
    b = Type2FuzzyRegressor(5, random_state=0).fit(X, y)
    np.testing.assert_allclose(a.membership_spread_, b.membership_spread_)
    jitter = X + np.random.default_rng(0).normal(0, 1e-6, X.shape)
    with pytest.warns(UserWarning, match="no input repeats"):
        c = Type2FuzzyRegressor(5, random_state=0).fit(jitter, y)
    assert np.all(c.membership_spread_ == 0)


@pytest.mark.parametrize("n_inputs", [2, 4])
def test_multidimensional_inputs(n_inputs):
    rng = np.random.default_rng(n_inputs)
    X = rng.uniform(-1, 1, (300, n_inputs))
    y = np.c_[np.sin(2 * X[:, 0]) + X[:, 1], X[:, 0] * X[:, 1]]
    model = Type2FuzzyRegressor(6, membership_spread=0.05, random_state=0).fit(X, y)
    prediction, std = model.predict(X, return_std=True)
    assert prediction.shape == y.shape == std.shape
    assert np.mean((prediction - y) ** 2) < 0.2 * np.var(y, axis=0).sum()


def test_one_dimensional_target_gives_one_dimensional_predictions(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(4, random_state=0).fit(X, y[:, 0], groups=groups)
    mean, std = model.predict(X[:10], return_std=True)
    assert mean.shape == std.shape == (10,)
    assert model.n_outputs_ == 1


def _finite_fit(X, y, groups=None, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        model = Type2FuzzyRegressor(4, random_state=0, **kwargs).fit(
            X, y, groups=groups
        )
        prediction, std = model.predict(_t(), return_std=True)
    assert np.all(np.isfinite(prediction)) and np.all(np.isfinite(std))
    return model


@pytest.mark.filterwarnings("ignore:membership_spread='auto' without groups")
@pytest.mark.parametrize("consequent", ["local", "global"])
def test_degenerate_demonstrations_give_finite_predictions(consequent):
    t = _t()
    line = np.c_[t[:, 0], 2 * t[:, 0]]
    _finite_fit(
        np.tile(t, (3, 1)),
        np.tile(line, (3, 1)),
        np.repeat([0, 1, 2], 200),
        consequent=consequent,
    )  # a straight line, three identical demos
    _finite_fit(t, np.full((200, 2), 3.0), consequent=consequent)  # constant output
    X, y, _ = make_letter_demos("B", n_demos=1, random_state=0)
    _finite_fit(X, y, np.zeros(200), consequent=consequent)  # one demonstration
    twice = _finite_fit(
        np.tile(X, (2, 1)),
        np.tile(y, (2, 1)),
        np.repeat([0, 1], 200),
        consequent=consequent,
    )  # two identical demonstrations
    assert np.all(twice.membership_spread_ == 0)  # no variation to learn


def test_bad_input_raises(letter):
    X, y, groups = letter
    bad = y.copy()
    bad[5, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        Type2FuzzyRegressor(4).fit(X, bad, groups=groups)
    with pytest.raises(ValueError, match="infinity|inf"):
        Type2FuzzyRegressor(4).fit(np.where(X > 1, np.inf, X), y, groups=groups)
    with pytest.raises(ValueError, match=r"lengths \[150, 200\]"):
        keep = ~((groups == 2) & (X[:, 0] > 1.49))
        Type2FuzzyRegressor(4).fit(X[keep], y[keep], groups=groups[keep])
    with pytest.raises(ValueError, match="groups must have shape"):
        Type2FuzzyRegressor(4).fit(X, y, groups=groups[:-1])
    with pytest.raises(ValueError, match="n_clusters=5000"):
        Type2FuzzyRegressor(5000).fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="membership_spread"):
        Type2FuzzyRegressor(4, membership_spread=2.0).fit(X, y)
    fitted = Type2FuzzyRegressor(4, random_state=0).fit(X, y, groups=groups)
    with pytest.raises(ValueError, match="features"):
        fitted.predict(np.c_[X, X])


def test_pipeline_grid_search_and_leave_one_demo_out(letter):
    X, y, groups = letter
    pipe = make_pipeline(StandardScaler(), Type2FuzzyRegressor(random_state=0))
    search = GridSearchCV(
        pipe,
        {
            "type2fuzzyregressor__n_clusters": [3, 8],
            "type2fuzzyregressor__fuzzifier": [1.5, 2.0],
        },
        cv=LeaveOneGroupOut(),
        scoring=get_scorer("neg_trajectory_error"),
    ).fit(X, y, groups=groups)
    assert search.best_params_["type2fuzzyregressor__n_clusters"] == 8
    # The score of the best fold set is minus the mean held-out Et.
    best = clone(pipe).set_params(**search.best_params_)
    errors = []
    for train, test in LeaveOneGroupOut().split(X, y, groups):
        best.fit(X[train], y[train])
        errors.append(trajectory_error(y[test], best.predict(X[test])))
    assert search.best_score_ == pytest.approx(-np.mean(errors), rel=1e-9)


def test_pickle_clone_and_feature_names(letter):
    pd = pytest.importorskip("pandas")
    X, y, groups = letter
    frame = pd.DataFrame({"time": X[:, 0]})
    model = Type2FuzzyRegressor(4, random_state=0).fit(frame, y, groups=groups)
    assert list(model.feature_names_in_) == ["time"]
    restored = pickle.loads(pickle.dumps(model))
    np.testing.assert_array_equal(restored.predict(frame), model.predict(frame))
    assert clone(model).get_params() == model.get_params()
    assert not hasattr(clone(model), "models_")
