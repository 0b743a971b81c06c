"""Smooth, monotone time warps from DTW paths, and demonstrations read along them.

A DTW path is a staircase: runs of samples of one series matched with one sample
of the other. Read as it is, it repeats samples (flat segments) and skips others
(jumps), so that a demonstration resampled along it has a stepped velocity. The
warp here is the least-squares fit of the path by a clamped cubic B-spline whose
coefficients increase, at least by a minimum slope: a C² and strictly increasing
map from the reference's normalised time to the demonstration's (a B-spline with
increasing coefficients is increasing).

Notation: ``τ`` is the reference's normalised time in [0, 1], ``w(τ)`` the
demonstration's normalised time matched with it.
"""

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline
from scipy.optimize import lsq_linear

#: Lower bound on the warp's slope, as a fraction of its mean slope (1): the
#: demonstration may move 20 times slower than the reference, never stop.
MIN_SLOPE = 0.05

# Points of the table that inverts the mean warp.
_N_FINE = 8193


def _clamped_knots(n_knots, degree=3):
    """Knots of a clamped B-spline on [0, 1] with ``n_knots`` uniform interior knots."""
    interior = np.linspace(0.0, 1.0, n_knots + 2)[1:-1]
    return np.r_[np.zeros(degree + 1), interior, np.ones(degree + 1)]


def monotone_warp(path, n_reference, n_series, n_knots):
    """The smooth, strictly increasing warp that fits a DTW path best.

    ``w(τ) = Σ_k c_k B_k(τ)`` with ``c_0 = 0``, ``c_k = Σ_{j<=k} δ_j``,
    ``δ_j >= MIN_SLOPE / (n_coef - 1)``: the ``δ`` minimise the squared distance of
    the path's pairs ``(i / (n_reference - 1), j / (n_series - 1))`` from the
    curve (bounded least squares), then ``c`` is divided by its last value so
    that ``w(1) = 1``.

    Parameters
    ----------
    path : ndarray of shape (n_pairs, 2) of int
        Matched sample indices ``(i, j)`` (:func:`warping_path`).
    n_reference, n_series : int
        Lengths of the reference and of the warped series.
    n_knots : int
        Interior knots of the spline: its flexibility.

    Returns
    -------
    warp : scipy.interpolate.BSpline
        ``w`` on [0, 1], with ``w(0) = 0``, ``w(1) = 1``, ``w' > 0``, C².
    """
    tau = path[:, 0] / max(n_reference - 1, 1)
    target = path[:, 1] / max(n_series - 1, 1)
    knots = _clamped_knots(n_knots)
    basis = BSpline.design_matrix(tau, knots, 3).toarray()  # (n_pairs, n_coef)
    n_coef = basis.shape[1]
    # c = [0, cumsum(δ)]: the column of δ_j sums the basis functions k >= j.
    design = np.cumsum(basis[:, :0:-1], axis=1)[:, ::-1]
    least = MIN_SLOPE / (n_coef - 1)
    increments = lsq_linear(design, target, bounds=(least, np.inf)).x
    coefficients = np.r_[0.0, np.cumsum(increments)]
    return BSpline(knots, coefficients / coefficients[-1], 3)


def mean_timing(warps, tau):
    """The reference's times at which the demonstrations keep their mean timing.

    With ``m(τ) = (1/H) Σ_h w_h(τ)`` the mean of the warps, the reference sample
    ``τ_i`` is moved to ``m⁻¹(τ_i)``: read along ``w_h ∘ m⁻¹``, the aligned
    demonstrations progress at the mean speed of all of them (their mean warp is
    the identity) rather than at the reference's own speed.

    Parameters
    ----------
    warps : list of scipy.interpolate.BSpline
        ``w_h``, strictly increasing from [0, 1] onto [0, 1].
    tau : ndarray of shape (n_reference,)
        The reference's normalised times.

    Returns
    -------
    tau : ndarray of shape (n_reference,)
        ``m⁻¹(τ)``, strictly increasing, from 0 to 1.
    """
    fine = np.linspace(0.0, 1.0, _N_FINE)
    mean = np.mean([warp(fine) for warp in warps], axis=0)
    # m is strictly increasing and C²: its inverse is read off a fine table.
    return np.interp(tau, mean, fine)


def resample_along(series, positions):
    """A series read at fractional positions by its C² cubic interpolant.

    Parameters
    ----------
    series : ndarray of shape (n_series, n_outputs)
        Samples at the normalised times ``j / (n_series - 1)``.
    positions : ndarray of shape (n_new,)
        Normalised times in [0, 1].

    Returns
    -------
    values : ndarray of shape (n_new, n_outputs)
    """
    grid = np.linspace(0.0, 1.0, series.shape[0])
    degree = min(3, series.shape[0] - 1)  # a series of 2 or 3 samples
    return make_interp_spline(grid, series, k=degree)(np.clip(positions, 0.0, 1.0))
