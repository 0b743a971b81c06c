"""A parameter search on a Dask cluster gives the search of the default backend."""

import joblib
import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, GroupKFold

from t2fmp_sklearn import GKClustering, Type2FuzzyRegressor

#: The columns of ``cv_results_`` that are timings, not results.
TIMINGS = {"mean_fit_time", "std_fit_time", "mean_score_time", "std_score_time"}


def _search(X, y, groups):
    search = GridSearchCV(
        Type2FuzzyRegressor(clusterer=GKClustering(), random_state=0),
        {"n_clusters": [4, 6, 8], "clusterer__tol": [1e-3, 1e-6]},
        cv=GroupKFold(n_splits=3),
        n_jobs=-1,
    )
    return search.fit(X, y, groups=groups)


@pytest.mark.slow
def test_grid_search_on_a_local_dask_cluster_matches_the_default_backend(letter):
    distributed = pytest.importorskip(
        "distributed",
        reason="distributed is not installed: pip install 't2fmp-sklearn[distributed]'",
    )
    X, y, groups = letter
    reference = _search(X, y, groups).cv_results_
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
        joblib.parallel_config(backend="dask"),
    ):
        with distributed.get_task_stream(client) as stream:
            results = _search(X, y, groups).cv_results_
    # The 6 candidates x 3 folds (and the refit) ran as tasks of the workers.
    assert len(stream.data) >= 18
    assert set(results) == set(reference)
    for key in set(reference) - TIMINGS:
        if key == "params":
            assert results[key] == reference[key]
        elif np.asarray(reference[key]).dtype.kind == "f":
            np.testing.assert_array_equal(results[key], reference[key], err_msg=key)
        else:
            assert list(results[key]) == list(reference[key]), key
