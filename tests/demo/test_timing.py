"""The demo's times are taken with one BLAS thread, and the limit is lifted after."""

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from t2fmp_sklearn.demo._context import median_time, timed


def blas_threads():
    """The thread counts of the loaded BLAS libraries."""
    return {
        info["num_threads"] for info in threadpool_info() if info["user_api"] == "blas"
    }


@pytest.fixture
def two_blas_threads():
    with threadpool_limits(limits=2, user_api="blas"):
        if blas_threads() != {2}:
            pytest.skip("this BLAS does not run two threads here")
        yield


def test_timed_runs_with_one_blas_thread_and_restores_the_count(two_blas_threads):
    seen, seconds = timed(blas_threads)
    assert seen == {1}
    assert seconds >= 0.0
    assert blas_threads() == {2}


def test_median_time_runs_every_call_with_one_blas_thread(two_blas_threads):
    calls = []
    seconds = median_time(lambda: calls.append(blas_threads()), repeat=5)
    assert calls == [{1}] * 6  # one untimed call, then the timed ones
    assert np.isfinite(seconds) and seconds >= 0.0
    assert blas_threads() == {2}
