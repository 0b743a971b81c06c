"""Test-session settings, and where the tests find the real data sets."""

from pathlib import Path

import pytest
from threadpoolctl import threadpool_limits

from t2fmp_sklearn.datasets import data_dir

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True, scope="session")
def _single_threaded_native_code():
    """One BLAS/OpenMP thread: the tests fit many small models, for which thread
    start-up and synchronisation (scikit-learn's KMeans inside GaussianMixture,
    OpenBLAS products) cost more than they save, and far more when the machine is
    shared."""
    with threadpool_limits(limits=1):
        yield


def shared_data_dir():
    """The folder of the real data sets (:func:`t2fmp_sklearn.datasets.data_dir`),
    or None; a ``T2FMP_DATA_DIR`` that names no folder is a usage error, so that a
    typo does not turn the real-data tests into skips."""
    try:
        return data_dir()
    except NotADirectoryError as exc:
        raise pytest.UsageError(str(exc)) from exc


@pytest.fixture(scope="session")
def data_file():
    """``data_file("2Dletters/G.mat")``: a file of the real data sets, or a skip
    that says where it was looked for."""

    def find(relative):
        folder = shared_data_dir()
        if folder is None:
            pytest.skip(
                "real data sets not found: set T2FMP_DATA_DIR or place them in "
                f"{REPO_ROOT.parent / 'shared' / 'data'}"
            )
        path = folder / relative
        if not path.exists():
            pytest.skip(f"{relative} is not in the data folder {folder}")
        return path

    return find
