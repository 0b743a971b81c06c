"""Dynamic time warping by dtaidistance, imported when first needed.

dtaidistance (C implementation, NumPy as its only dependency) is the optional
``alignment`` extra. Measured against tslearn on re-timed letters
(``benchmarks/results/alignment_libraries.md``): the same warping paths and the
same barycenters, faster, and no just-in-time compilation when a process first
aligns.
"""

import importlib

import numpy as np

#: The distribution that provides the DTW, as ``pip`` names it.
DTW_LIBRARY = "dtaidistance"


def _dtaidistance():
    """The modules of dtaidistance used here, or an ImportError that names it."""
    try:
        return (
            importlib.import_module("dtaidistance.dtw"),
            importlib.import_module("dtaidistance.dtw_ndim"),
            importlib.import_module("dtaidistance.dtw_barycenter"),
        )
    except ImportError as exc:
        raise ImportError(
            f"Aligning demonstrations in time needs {DTW_LIBRARY!r}: install it with "
            f"`pip install {DTW_LIBRARY}` or `pip install t2fmp-sklearn[alignment]`."
        ) from exc


def warping_path(reference, series):
    """The optimal DTW path between two multivariate series.

    Parameters
    ----------
    reference : ndarray of shape (n_reference, n_features)
    series : ndarray of shape (n_series, n_features)

    Returns
    -------
    path : ndarray of shape (n_pairs, 2) of int
        Pairs ``(i, j)`` of matched samples, from ``(0, 0)`` to
        ``(n_reference - 1, n_series - 1)``, both indices non-decreasing.
    """
    dtw, dtw_ndim, _ = _dtaidistance()
    _, cumulative = dtw_ndim.warping_paths_fast(
        np.ascontiguousarray(reference, dtype=np.float64),
        np.ascontiguousarray(series, dtype=np.float64),
    )
    return np.asarray(dtw.best_path(cumulative), dtype=int)


def distance_matrix(series):
    """DTW distances between every pair of series.

    Parameters
    ----------
    series : list of ndarray of shape (n_h, n_features)

    Returns
    -------
    distances : ndarray of shape (n_series, n_series)
        Symmetric, zero on the diagonal.
    """
    _, dtw_ndim, _ = _dtaidistance()
    contiguous = [np.ascontiguousarray(s, dtype=np.float64) for s in series]
    # One thread: the machine's cores are the caller's to share.
    distances = dtw_ndim.distance_matrix_fast(contiguous, parallel=False)
    return np.where(np.isfinite(distances), distances, 0.0)


def barycenter(series, initial, *, max_iter=30, tol=1e-5):
    """DTW barycenter averaging (DBA) of series, started from one of them.

    Parameters
    ----------
    series : list of ndarray of shape (n_h, n_features)
    initial : ndarray of shape (n_reference, n_features)
        The starting average; the barycenter has its length.
    max_iter : int, default=30
    tol : float, default=1e-5
        Stop when the average changes less than this.

    Returns
    -------
    average : ndarray of shape (n_reference, n_features)
    """
    _, _, dtw_barycenter = _dtaidistance()
    contiguous = [np.ascontiguousarray(s, dtype=np.float64) for s in series]
    average = dtw_barycenter.dba_loop(
        contiguous,
        c=np.ascontiguousarray(initial, dtype=np.float64),
        max_it=max_iter,
        thr=tol,
        use_c=True,
    )
    return np.asarray(average, dtype=np.float64)
