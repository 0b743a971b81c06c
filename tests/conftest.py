"""Test-session settings, and where the tests find the real data sets."""

import os
from pathlib import Path

import pytest
from threadpoolctl import threadpool_limits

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
    """The folder of the real data sets, as the README says, or None.

    ``$T2FMP_DATA_DIR`` when set (an error if it names no folder: a typo must not
    turn the real-data tests into skips), else ``../shared/data`` beside the
    repository when it exists.
    """
    value = os.environ.get("T2FMP_DATA_DIR")
    if value:
        folder = Path(value).expanduser()
        if not folder.is_dir():
            raise pytest.UsageError(f"T2FMP_DATA_DIR={value!r} is not a directory.")
        return folder
    default = REPO_ROOT.parent / "shared" / "data"
    return default if default.is_dir() else None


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
