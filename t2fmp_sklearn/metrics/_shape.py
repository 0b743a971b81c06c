"""Shape error: how far a path is from another as point sets, whatever the timing."""

import numpy as np
from scipy.spatial import cKDTree

from ._trajectory import _check_trajectory


def shape_error(path, reference):
    """Symmetric mean nearest distance between two paths.

    ``(1/2) [(1/N) Σ_n min_m ‖p_n − q_m‖ + (1/M) Σ_m min_n ‖p_n − q_m‖]``: the
    mean distance from each point of one path to the other path, both ways.
    Unlike Et it ignores the timing: a path traced at another speed has the
    same shape error, so it measures what time alignment is for (the mean
    demonstrated path is written as ``reference``).

    Parameters
    ----------
    path : array-like of shape (N, n_outputs) or (N,)
        The learnt path.
    reference : array-like of shape (M, n_outputs) or (M,)
        The path to compare with (e.g. the mean of the demonstrations).

    Returns
    -------
    error : float
        In the units of the outputs; 0 when the two point sets coincide.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.metrics import shape_error
    >>> line = np.c_[np.linspace(0, 1, 5), np.zeros(5)]
    >>> shape_error(line, line[::-1])
    0.0
    >>> shape_error(line, line + [0.0, 0.5])
    0.5
    """
    path, _ = _check_trajectory(path, "path")
    reference, _ = _check_trajectory(reference, "reference")
    if path.shape[1] != reference.shape[1]:
        raise ValueError(
            f"path and reference must have the same number of outputs, got "
            f"{path.shape[1]} and {reference.shape[1]}."
        )
    forward = cKDTree(reference).query(path)[0]
    backward = cKDTree(path).query(reference)[0]
    return float((np.mean(forward) + np.mean(backward)) / 2.0)
