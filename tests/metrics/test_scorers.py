"""Tests of the trajectory scorers inside scikit-learn model selection."""

import numpy as np
import pytest
import sklearn
from sklearn.base import clone
from sklearn.metrics import make_scorer
from sklearn.model_selection import (
    GridSearchCV,
    GroupKFold,
    LeaveOneGroupOut,
    cross_val_score,
    cross_validate,
)
from sklearn.neighbors import KNeighborsRegressor

from t2fmp_sklearn.metrics import (
    get_scorer,
    smoothness,
    smoothness_scorer,
    trajectory_error,
    trajectory_error_scorer,
)


def _time_demos(lengths, seed=0):
    """(t, x, y) demonstrations: a noisy, time-warped figure per demo.

    Returns X of shape (n_samples, 1) with the time, Y of shape (n_samples, 2)
    with the positions, and the demonstration label of every row.
    """
    rng = np.random.default_rng(seed)
    X, Y, groups = [], [], []
    for h, n_points in enumerate(lengths):
        t = np.linspace(0.0, 1.0, n_points)
        warped = t ** rng.uniform(0.8, 1.25)
        xy = np.column_stack(
            [np.sin(np.pi * warped), np.cos(2 * np.pi * warped) * warped]
        )
        X.append(t[:, None])
        Y.append(xy + rng.normal(scale=0.02, size=xy.shape))
        groups.append(np.full(n_points, h))
    return np.vstack(X), np.vstack(Y), np.concatenate(groups)


def _by_hand(estimator, X, Y, groups, metric):
    """Per-fold metric of LeaveOneGroupOut, computed without the scorer."""
    values = []
    for train, test in LeaveOneGroupOut().split(X, Y, groups):
        model = clone(estimator).fit(X[train], Y[train])
        values.append(metric(Y[test], model.predict(X[test])))
    return np.array(values)


def test_trajectory_error_scorer_is_minus_et_on_held_out_demo():
    X, Y, groups = _time_demos([30, 30, 30, 30, 30])
    model = KNeighborsRegressor(n_neighbors=4)
    scores = cross_val_score(
        model, X, Y, groups=groups, cv=LeaveOneGroupOut(),
        scoring=trajectory_error_scorer,
    )
    expected = _by_hand(model, X, Y, groups, trajectory_error)
    np.testing.assert_allclose(scores, -expected)
    assert np.all(scores < 0)


def test_smoothness_scorer_is_minus_st_of_prediction():
    X, Y, groups = _time_demos([25, 40, 30])
    model = KNeighborsRegressor(n_neighbors=3)
    scores = cross_val_score(
        model, X, Y, groups=groups, cv=LeaveOneGroupOut(), scoring=smoothness_scorer
    )
    expected = _by_hand(model, X, Y, groups, lambda _, pred: smoothness(pred))
    np.testing.assert_allclose(scores, -expected)


def test_grid_search_minimises_trajectory_error():
    X, Y, groups = _time_demos([30, 30, 30, 30])
    grid = [1, 3, 10, 40]
    search = GridSearchCV(
        KNeighborsRegressor(), {"n_neighbors": grid},
        scoring=get_scorer("neg_trajectory_error"), cv=LeaveOneGroupOut(),
    ).fit(X, Y, groups=groups)
    mean_error = [
        _by_hand(KNeighborsRegressor(n_neighbors=k), X, Y, groups, trajectory_error)
        .mean()
        for k in grid
    ]
    assert search.best_params_ == {"n_neighbors": grid[int(np.argmin(mean_error))]}
    assert search.best_score_ == pytest.approx(-min(mean_error))


def test_scorers_in_cross_validate_by_name():
    X, Y, groups = _time_demos([20, 20, 20])
    results = cross_validate(
        KNeighborsRegressor(n_neighbors=2), X, Y, groups=groups,
        cv=LeaveOneGroupOut(),
        scoring={
            "Et": get_scorer("neg_trajectory_error"),
            "St": get_scorer("neg_smoothness"),
            "r2": get_scorer("r2"),
        },
    )
    assert set(results) >= {"test_Et", "test_St", "test_r2"}
    assert np.all(results["test_Et"] < 0) and np.all(results["test_St"] < 0)


def test_scorer_routes_groups_for_unequal_demos_in_one_fold():
    # With metadata routing, the fold's groups reach trajectory_error, which
    # then averages per demonstration rather than over all rows.
    X, Y, groups = _time_demos([10, 40, 15, 35])
    model = KNeighborsRegressor(n_neighbors=2)
    with sklearn.config_context(enable_metadata_routing=True):
        scorer = make_scorer(trajectory_error, greater_is_better=False)
        scorer = scorer.set_score_request(groups=True)
        results = cross_validate(
            model, X, Y, cv=GroupKFold(n_splits=2), scoring=scorer,
            params={"groups": groups}, return_indices=True,
        )
    for score, train, test in zip(
        results["test_score"], results["indices"]["train"],
        results["indices"]["test"], strict=True,
    ):
        pred = clone(model).fit(X[train], Y[train]).predict(X[test])
        per_demo = trajectory_error(Y[test], pred, groups=groups[test])
        assert score == pytest.approx(-per_demo)
        assert per_demo != pytest.approx(trajectory_error(Y[test], pred))


def test_get_scorer_returns_fresh_copies_and_falls_back_to_sklearn():
    first = get_scorer("neg_trajectory_error")
    assert first is not trajectory_error_scorer
    assert first is not get_scorer("neg_trajectory_error")
    X, Y, _ = _time_demos([15])
    perfect = KNeighborsRegressor(n_neighbors=1).fit(X, Y)
    assert first(perfect, X, Y) == 0.0
    assert get_scorer("neg_mean_squared_error")(perfect, X, Y) == 0.0
    assert get_scorer(None) is None
    assert get_scorer(trajectory_error_scorer) is trajectory_error_scorer
    with pytest.raises(ValueError, match="not a valid scoring value"):
        get_scorer("neg_no_such_metric")


def test_modulation_error_scorer_lives_in_metrics():
    from t2fmp_sklearn import metrics, primitives

    assert primitives.modulation_error_scorer is metrics.modulation_error_scorer
    with pytest.raises(TypeError, match="TrajectoryModulator"):
        metrics.modulation_error_scorer(object(), np.zeros((2, 1)))
