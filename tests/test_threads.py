"""BLAS thread limits: a context around the work, never left changed, and fits in
threads equal to fits in sequence, bit for bit."""

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.environment import EnvironmentClassifier
from t2fmp_sklearn.fuzzy import OutputBounds, SlopeBounds
from t2fmp_sklearn.utils import single_blas_thread


def _blas_threads(limited_only=False):
    """Thread count of every loaded BLAS library, by file (or of those NumPy and
    SciPy use, which the limit covers; a solver may bring its own)."""
    counts = {
        info["filepath"]: info["num_threads"]
        for info in threadpool_info()
        if info["user_api"] == "blas"
    }
    if limited_only:
        return {path: counts[path] for path in counts if "scipy_openblas" in path}
    return counts


@pytest.fixture
def two_blas_threads():
    """BLAS at two threads for the test (the session runs at one), or a skip."""
    import cvxpy  # noqa: F401  (its libraries are loaded before counts are read)

    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        if max(before.values()) < 2:
            pytest.skip("the BLAS of this machine runs a single thread")
        yield before


# A enters, B enters, A leaves (and its thread ends), B leaves: the order in which
# a limit that records and restores the count on its own leaves one BLAS thread
# behind. Run in a fresh interpreter whose main thread never set a limit, as in a
# program that fits in worker threads.
_INTERLEAVED = """
import json, threading
import numpy  # loads the BLAS: the package's imports are lazy
from threadpoolctl import threadpool_info
from t2fmp_sklearn.utils import single_blas_thread

def counts():
    return sorted(
        (i["filepath"], i["num_threads"]) for i in threadpool_info()
        if i["user_api"] == "blas"
    )

start = counts()
a_in, b_in, a_out, b_may_leave = (threading.Event() for _ in range(4))
inside = []

def first():
    with single_blas_thread():
        a_in.set()
        b_in.wait(10)
        inside.append(counts())
    a_out.set()

def second():
    a_in.wait(10)
    with single_blas_thread():
        b_in.set()
        b_may_leave.wait(10)

a, b = threading.Thread(target=first), threading.Thread(target=second)
a.start(); b.start()
a_out.wait(10); a.join(10)
b_may_leave.set(); b.join(10)
print(json.dumps({"start": start, "inside": inside[0], "after": counts()}))
"""


@pytest.mark.slow  # a fresh interpreter
def test_interleaved_limits_restore_the_thread_count():
    env = {
        key: value
        for key, value in os.environ.items()
        if key not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
    }
    run = subprocess.run(
        [sys.executable, "-c", _INTERLEAVED],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    if max(n for _, n in result["start"]) < 2:
        pytest.skip("the BLAS of this machine runs a single thread")
    assert {n for _, n in result["inside"]} == {1}
    assert result["after"] == result["start"]


def test_nested_limits_are_lifted_by_the_outermost_block(two_blas_threads):
    with single_blas_thread():
        with single_blas_thread():
            assert set(_blas_threads(limited_only=True).values()) == {1}
        assert set(_blas_threads(limited_only=True).values()) == {1}
    assert _blas_threads() == two_blas_threads


def _constrained_fit(seed):
    X, y, groups = make_letter_demos("G", n_demos=4, n_points=100, random_state=0)
    constraints = [OutputBounds(-8.0, 8.0, output=0), SlopeBounds(-40, 40, output=1)]
    model = Type2FuzzyRegressor(6, constraints=constraints, random_state=seed)
    return model.fit(X, y, groups=groups).predict(X[:100])


def test_threaded_constrained_fits_equal_sequential_ones(two_blas_threads):
    sequential = [_constrained_fit(seed) for seed in range(4)]
    again = [_constrained_fit(seed) for seed in range(4)]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(_constrained_fit, range(4)))
    assert _blas_threads() == two_blas_threads
    for a, b, c in zip(sequential, again, threaded, strict=True):
        np.testing.assert_array_equal(a, b)  # the solver keeps no state
        np.testing.assert_array_equal(a, c)


def test_threaded_environment_fits_leave_the_thread_count(two_blas_threads):
    cloud = make_point_cloud("ring", 1500, random_state=0)

    def fit(seed):
        return EnvironmentClassifier(6, random_state=seed).fit(cloud).eta2_

    sequential = [fit(seed) for seed in range(4)]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(fit, range(4)))
    assert _blas_threads() == two_blas_threads
    assert threaded == sequential


def test_an_already_single_threaded_blas_is_left_alone():
    # The user's own limit (or OMP_NUM_THREADS=1) stands: the block neither
    # changes it nor restores anything on its way out.
    before = _blas_threads(limited_only=True)
    with threadpool_limits(limits=1, user_api="blas"):
        one = _blas_threads(limited_only=True)
        with single_blas_thread():
            assert _blas_threads(limited_only=True) == one
        assert _blas_threads(limited_only=True) == one
    assert _blas_threads(limited_only=True) == before
