"""How well a band around a trajectory describes held-out demonstrations.

A band ``ŷ ± zσ`` of a predictive standard deviation ``σ`` means what it says when
held-out demonstrations fall inside it at the Gaussian rate of ``z`` (80 % at
``z = 1.28``, 95 % at ``z = 1.96``): :func:`band_coverage`. Coverage alone rewards
wide bands; the interval (Winkler) score of :func:`winkler_score` charges the width
of the band and ``2/α`` times every miss, so that a sharper band that still covers
scores lower.

References
----------
.. [1] R. L. Winkler, "A decision-theoretic approach to interval estimation",
   Journal of the American Statistical Association 67, 1972.
.. [2] T. Gneiting, A. E. Raftery, "Strictly proper scoring rules, prediction and
   estimation", Journal of the American Statistical Association 102, 2007
   (the interval score, section 6.2).
"""

from statistics import NormalDist

import numpy as np


def _check_band(y_true, y_pred, std):
    """The three arrays as float64 of one shape, finite, ``std >= 0``."""
    arrays = [np.asarray(a, dtype=np.float64) for a in (y_true, y_pred, std)]
    if not arrays[0].shape == arrays[1].shape == arrays[2].shape:
        raise ValueError(
            "y_true, y_pred and std must have the same shape, got "
            f"{[a.shape for a in arrays]}."
        )
    if arrays[0].size == 0:
        raise ValueError("y_true is empty.")
    if not all(np.isfinite(a).all() for a in arrays):
        raise ValueError("y_true, y_pred and std must be finite.")
    if np.any(arrays[2] < 0.0):
        raise ValueError("std must be non-negative.")
    return arrays


def _half_width(level):
    """``z`` of a central Gaussian interval holding ``level``."""
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level!r}.")
    return NormalDist().inv_cdf(0.5 + level / 2.0)


def band_coverage(y_true, y_pred, std, *, level=0.95):
    """Fraction of values within the central Gaussian band of ``level``.

    ``mean(|y_true - y_pred| <= z σ)`` over every sample and output, with ``z`` the
    half-width of the Gaussian interval holding ``level`` (1.96 for 0.95, 1.28 for
    0.8). A calibrated band covers held-out demonstrations at about ``level``.

    Parameters
    ----------
    y_true : array-like of shape (n_samples,) or (n_samples, n_outputs)
        Held-out values (a demonstration not used in the fit).
    y_pred : array-like of the same shape
        The predicted mean.
    std : array-like of the same shape
        The predicted standard deviation (``predict(X, return_std=True)``).
    level : float, default=0.95
        The nominal coverage, in (0, 1).

    Returns
    -------
    coverage : float
        In [0, 1].

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import band_coverage
    >>> band_coverage([0.0, 1.0, 3.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    0.666...
    """
    y_true, y_pred, std = _check_band(y_true, y_pred, std)
    return float(np.mean(np.abs(y_true - y_pred) <= _half_width(level) * std))


def winkler_score(y_true, y_pred, std, *, level=0.95):
    """Mean interval (Winkler) score of the central Gaussian band of ``level``.

    For the band ``[l, u] = y_pred ∓ z σ`` and ``α = 1 - level``: ``(u - l) +
    (2/α) (l - y)`` below it, ``(u - l) + (2/α) (y - u)`` above it, ``u - l``
    inside; averaged over every sample and output. Lower is better: the score is
    proper (minimised in expectation by the true ``α/2`` and ``1 - α/2`` quantiles),
    so that a band wider than needed and a band that misses both cost.

    Parameters
    ----------
    y_true : array-like of shape (n_samples,) or (n_samples, n_outputs)
    y_pred : array-like of the same shape
    std : array-like of the same shape
    level : float, default=0.95

    Returns
    -------
    score : float
        In the units of ``y``.

    Examples
    --------
    >>> from t2fmp_sklearn.metrics import winkler_score
    >>> round(winkler_score([0.0, 3.0], [0.0, 0.0], [1.0, 1.0]), 3)
    24.721
    """
    y_true, y_pred, std = _check_band(y_true, y_pred, std)
    half = _half_width(level) * std
    miss = np.maximum(np.abs(y_true - y_pred) - half, 0.0)
    return float(np.mean(2.0 * half + (2.0 / (1.0 - level)) * miss))
