"""Type2FuzzyRegressor: identification, reduction to type-1, composition, bad input."""

import pickle
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from t2fmp_sklearn import GKClustering, Type2FuzzyRegressor
from t2fmp_sklearn.cluster import fuzzy_memberships, squared_norm_distances
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import (
    PAPER_PARAMETERS,
    OutputBounds,
    demonstration_alignment,
    type2_weights,
)
from t2fmp_sklearn.fuzzy._consequents import global_design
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
        # Weighted by the fit's demonstration weights.
        weight = glob.demonstration_weights_[groups]
        residual = y[:, r] - glob.predict(X)[:, r]
        gradient = (lo_t + up_t) @ (weight * residual)
        assert np.max(np.abs(gradient)) < 1e-6 * np.abs(y[:, r]).sum()


def test_without_groups_identical_inputs_are_aligned(letter):
    X, y, groups = letter
    np.testing.assert_array_equal(
        demonstration_alignment(X, None), demonstration_alignment(X, groups)
    )
    # Eq. (8) over the samples of equal time, on the memberships of the fit itself.
    model = Type2FuzzyRegressor(5, random_state=0).fit(X, y)
    for r, m in enumerate(model.models_):
        mu = fuzzy_memberships(
            squared_norm_distances(np.c_[X, y[:, r]], m.centers, m.norm_matrices), 2.0
        ).reshape(6, 200, -1)
        expected = np.mean((mu.max(axis=0) - mu.min(axis=0)) / 2, axis=0)
        np.testing.assert_allclose(m.membership_spread, expected, atol=1e-8)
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
    t2fmp = Type2FuzzyRegressor(clusterer=GKClustering(tol=1e-2), random_state=0)
    pipe = make_pipeline(StandardScaler(), t2fmp)
    search = GridSearchCV(
        pipe,
        {
            "type2fuzzyregressor__n_clusters": [3, 8],
            "type2fuzzyregressor__clusterer__fuzzifier": [1.5, 2.0],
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


def test_default_clusterer_is_the_stated_one(letter):
    X, y, groups = letter
    default = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    explicit = Type2FuzzyRegressor(
        6, clusterer=GKClustering(tol=1e-2), random_state=0
    ).fit(X, y, groups=groups)
    np.testing.assert_array_equal(default.predict(_t()), explicit.predict(_t()))
    np.testing.assert_array_equal(default.n_iter_, explicit.n_iter_)


def test_clusterer_is_cloned_and_owns_the_clustering_parameters(letter):
    X, y, groups = letter
    clusterer = GKClustering(n_clusters=2, fuzzifier=1.7, tol=1e-3, random_state=5)
    model = Type2FuzzyRegressor(5, clusterer=clusterer, random_state=0)
    model.fit(X, y, groups=groups)
    # n_clusters and random_state are the regressor's; the rest the clusterer's.
    assert all(m.n_rules == 5 and m.fuzzifier == 1.7 for m in model.models_)
    assert clusterer.n_clusters == 2 and not hasattr(clusterer, "cluster_centers_")
    assert model.get_params()["clusterer__tol"] == 1e-3
    with pytest.raises(ValueError, match="tol"):
        Type2FuzzyRegressor(clusterer=GKClustering(tol=-1.0)).fit(X, y)
    with pytest.raises(ValueError, match="clusterer.init"):
        Type2FuzzyRegressor(2, clusterer=GKClustering(init=np.zeros((2, 2)))).fit(X, y)
    with pytest.raises(ValueError, match="clusterer"):
        Type2FuzzyRegressor(clusterer="G-K").fit(X, y)


def test_convergence_warning_names_the_output(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(
        6, clusterer=GKClustering(max_iter=1), random_state=0
    )
    with pytest.warns(ConvergenceWarning) as caught:
        model.fit(X, y, groups=groups)
    named = {
        output
        for output in range(y.shape[1])
        for warning in caught
        if f"output {output} of Type2FuzzyRegressor" in str(warning.message)
    }
    assert named == set(range(y.shape[1]))  # every output, each by its number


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


def _shuffled(letter, seed, across):
    """The letter's rows shuffled within each demonstration (and across them)."""
    X, y, groups = letter
    rng = np.random.default_rng(seed)
    order = np.concatenate(
        [rng.permutation(np.flatnonzero(groups == g)) for g in np.unique(groups)]
    )
    if across:
        order = rng.permutation(order)
    return X[order], y[order], groups[order]


@pytest.mark.parametrize("across", [False, True])
def test_fit_does_not_depend_on_the_row_order(letter, across):
    X, y, groups = letter
    reference = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    for seed in range(3):
        Xs, ys, gs = _shuffled(letter, seed, across)
        model = Type2FuzzyRegressor(6, random_state=0).fit(Xs, ys, groups=gs)
        np.testing.assert_allclose(
            model.membership_spread_, reference.membership_spread_, atol=1e-12
        )
        np.testing.assert_allclose(
            model.predict(_t()), reference.predict(_t()), rtol=0, atol=1e-9
        )


def test_alignment_follows_the_time_within_each_demonstration(letter):
    X, _, groups = letter
    Xs, _, gs = _shuffled(letter, 0, across=True)
    alignment = demonstration_alignment(Xs, gs)
    # The rank of each sample in its demonstration is the rank of its time.
    np.testing.assert_array_equal(alignment, np.round(Xs[:, 0] / 0.01).astype(int))
    np.testing.assert_array_equal(
        demonstration_alignment(X, groups), np.tile(np.arange(200), 6)
    )
    twice = np.r_[X[:199, 0], X[198, 0]][:, None]  # a repeated time stamp
    with pytest.warns(UserWarning, match="repeats a value of its first input"):
        demonstration_alignment(twice, np.zeros(200))


# Time origins of 1e5 s and 1.7e9 s (a Unix time stamp), milli- and kilo-units of
# time and positions, and units far from 1 (where float64 still holds the squares).
UNIT_CHANGES = {
    "t + 1e5": (1.0, 1e5, 1.0, 0.0),
    "t + 1.7e9": (1.0, 1.7e9, 1.0, 0.0),
    "t x 1e-3": (1e-3, 0.0, 1.0, 0.0),
    "t x 1e3": (1e3, 0.0, 1.0, 0.0),
    "y x 1e-3": (1.0, 0.0, 1e-3, 0.0),
    "y x 1e3": (1.0, 0.0, 1e3, 0.0),
    "y + 1e6": (1.0, 0.0, 1.0, 1e6),
    "t, y x 1e3": (1e3, 0.0, 1e3, 0.0),
    "y x 1e-150": (1.0, 0.0, 1e-150, 0.0),
    "t x 1e-150": (1e-150, 0.0, 1.0, 0.0),
    "t, y x 1e150": (1e150, 0.0, 1e150, 0.0),
}


@pytest.mark.parametrize(
    "config",
    [{"consequent": "global"}, {"consequent": "local"}, PAPER_PARAMETERS],
    ids=["global", "local", "paper"],
)
@pytest.mark.parametrize("change", UNIT_CHANGES.values(), ids=UNIT_CHANGES.keys())
def test_reproduction_does_not_depend_on_units_or_origin(letter, change, config):
    X, y, groups = letter
    t_unit, t_origin, y_unit, y_origin = change
    extent = np.ptp(y, axis=0).max()
    params = {**config, "random_state": 0}
    reference = Type2FuzzyRegressor(6, **params).fit(X, y, groups=groups)
    model = Type2FuzzyRegressor(6, **params).fit(
        X * t_unit + t_origin, y * y_unit + y_origin, groups=groups
    )
    T = _t(400)
    mean, std = model.predict(T * t_unit + t_origin, return_std=True)
    expected, expected_std = reference.predict(T, return_std=True)
    assert np.max(np.abs((mean - y_origin) / y_unit - expected)) <= 1e-3 * extent
    np.testing.assert_allclose(std / y_unit, expected_std, rtol=1e-3)
    velocity = model.predict_derivatives(T * t_unit + t_origin, order=1)[1]
    expected_velocity = reference.predict_derivatives(T, order=1)[1]
    np.testing.assert_allclose(
        velocity * t_unit / y_unit,
        expected_velocity,
        atol=1e-3 * np.abs(expected_velocity).max(),
    )


def test_constraints_act_in_the_units_of_the_data(letter):
    X, y, groups = letter
    extent = np.ptp(y, axis=0).max()
    metres = Type2FuzzyRegressor(
        6, constraints=[OutputBounds(-2.0, 2.5, output=0)], random_state=0
    ).fit(X, y, groups=groups)
    millimetres = Type2FuzzyRegressor(
        6, constraints=[OutputBounds(-2000.0, 2500.0, output=0)], random_state=0
    ).fit(X + 1.7e9, 1000 * y, groups=groups)
    T = _t(400)
    in_metres = metres.predict(T)
    assert in_metres[:, 0].min() >= -2.0 - 1e-6 and in_metres[:, 0].max() <= 2.5 + 1e-6
    in_millimetres = millimetres.predict(T + 1.7e9)
    assert np.max(np.abs(in_millimetres / 1000 - in_metres)) <= 1e-5 * extent


@pytest.mark.parametrize(
    ("t_unit", "y_unit", "match"),
    [(1e300, 1.0, r"X column\(s\) \[0\]"), (1.0, 1e300, r"y column\(s\) \[0, 1\]")],
)
def test_units_beyond_float64_raise(letter, t_unit, y_unit, match):
    X, y, groups = letter
    with pytest.raises(ValueError, match=match + " have a spread"):
        Type2FuzzyRegressor(4).fit(X * t_unit, y * y_unit, groups=groups)


def test_inputs_too_far_for_float64_raise(letter):
    X, y, groups = letter
    model = Type2FuzzyRegressor(4, random_state=0).fit(X, y, groups=groups)
    assert np.all(np.isfinite(model.predict([[1e10]])))
    for method in (model.predict, model.predict_derivatives):
        with pytest.raises(ValueError, match="squared distances of Eq. \\(15\\)"):
            method([[1e200]])


def test_unhelpful_inputs_get_messages_that_say_what_is_expected(letter):
    X, y, groups = letter
    words = np.where(y > 0, "up", "down")
    with pytest.raises(ValueError, match="y must hold numbers"):
        Type2FuzzyRegressor(4).fit(X, words, groups=groups)
    with pytest.raises(ValueError, match="y must hold numbers"):
        Type2FuzzyRegressor(4).fit(X, words.astype(object), groups=groups)
    np.testing.assert_array_equal(  # numbers as strings are numbers
        Type2FuzzyRegressor(4, random_state=0).fit(X, y.astype(str), groups).n_iter_,
        Type2FuzzyRegressor(4, random_state=0).fit(X, y, groups).n_iter_,
    )
    weights = np.zeros(len(X))
    weights[:3] = 1.0
    with pytest.raises(ValueError, match="3 positive weight.*n_clusters=4"):
        Type2FuzzyRegressor(4).fit(X, y, groups=groups, sample_weight=weights)
    with pytest.raises(ValueError, match="groups must not contain NaN"):
        Type2FuzzyRegressor(4).fit(X, y, groups=np.where(X[:, 0] > 1, np.nan, 0))
    mixed = np.array([0, "a", 1.5] * (len(X) // 3), dtype=object)
    with pytest.raises(TypeError, match="groups must hold labels of one kind"):
        Type2FuzzyRegressor(4).fit(X, y, groups=mixed)
    with pytest.raises(ValueError, match="y must be an array of numbers of shape"):
        Type2FuzzyRegressor(1).fit(X[:2], [[1.0, 2.0], [3.0]])
    with pytest.raises(TypeError, match="OutputBounds: output must be an int"):
        Type2FuzzyRegressor(4, constraints=[OutputBounds(0, 1, output=1.0)]).fit(
            X, y, groups=groups
        )
