"""Gaussian mixture regression evaluated with NumPy alone, for the exported GMR.

The same conditional mean as :class:`~t2fmp_sklearn.baselines.GMRRegressor` (and
its input derivatives), from the mixture conditioned on its inputs (the arrays of
:data:`~t2fmp_sklearn.export._format.GMR_FIELDS`), with the log-sum-exp of the
responsibilities written out so that SciPy is not needed.

Notation: components ``k`` with log-weights ``log π_k``, input means ``μ_k``,
input precisions ``P_k = W_kᵀ W_k`` (``W_k`` the whitening), linear conditional
means ``m_k(s) = μ_k^ξ + R_k (s - μ_k)``. With ``ℓ_k(s)`` the log-density of
component ``k`` at ``s`` and ``h = softmax(ℓ)``, the mean is ``Σ_k h_k m_k``.
"""

import numpy as np

# A finite stand-in for log(0): inputs whose Mahalanobis distance overflows still
# get finite responsibilities (as in the estimator).
_LOG_FLOOR = -np.finfo(np.float64).max


def _responsibilities(X, gmr):
    """``h`` (n, C) and the input offsets ``s - μ_k`` (n, C, I)."""
    offsets = X[:, None, :] - gmr["input_means"]
    white = np.einsum("kij,nkj->nki", gmr["input_whitening"], offsets)
    with np.errstate(over="ignore"):
        squared = np.einsum("nki,nki->nk", white, white)
    log_density = gmr["log_weights"] - gmr["input_log_norm"] - 0.5 * squared
    np.maximum(log_density, _LOG_FLOOR, out=log_density)
    log_density -= log_density.max(axis=1, keepdims=True)  # the log-sum-exp shift
    resp = np.exp(log_density)
    resp /= resp.sum(axis=1, keepdims=True)
    return resp, offsets


def gmr_evaluate(X, gmr, order=0):
    """The conditional mean of the mixture and its input derivatives.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
    gmr : dict of {str: ndarray}
        The conditioned mixture (:data:`~t2fmp_sklearn.export._format.GMR_FIELDS`).
    order : {0, 1, 2}, default=0

    Returns
    -------
    derivatives : list of ndarray
        ``m`` of shape (n_samples, n_outputs), then ``∇m`` (n_samples, n_outputs,
        n_inputs) and ``∇²m`` (n_samples, n_outputs, n_inputs, n_inputs), up to
        ``order``.
    """
    resp, offsets = _responsibilities(X, gmr)
    regression = gmr["regression"]  # (C, O, I)
    means = gmr["output_means"] + np.einsum("koi,nki->nko", regression, offsets)
    result = [np.einsum("nk,nko->no", resp, means)]
    if order == 0:
        return result
    whitening = gmr["input_whitening"]
    precision = np.einsum("kji,kjl->kil", whitening, whitening)
    # ∇ℓ_k = -P_k (s - μ_k), centred on its responsibility-weighted mean, so that
    # ∇h_k = h_k c_k.
    centred = -np.einsum("kij,nkj->nki", precision, offsets)
    centred -= np.einsum("nk,nki->ni", resp, centred)[:, None, :]
    grad_resp = resp[:, :, None] * centred
    result.append(
        np.einsum("nko,nki->noi", means, grad_resp)
        + np.einsum("nk,koi->noi", resp, regression)
    )
    if order == 1:
        return result
    # ∇²h_k = h_k (A_k - Σ_j h_j A_j) with A_k = c_k c_kᵀ - P_k (Σ_j h_j c_j = 0).
    curvature = centred[:, :, :, None] * centred[:, :, None, :] - precision
    curvature -= np.einsum("nk,nkij->nij", resp, curvature)[:, None]
    hess_resp = resp[:, :, None, None] * curvature
    cross = np.einsum("koi,nkj->noij", regression, grad_resp)
    result.append(
        np.einsum("nko,nkij->noij", means, hess_resp) + cross + cross.swapaxes(2, 3)
    )
    return result
