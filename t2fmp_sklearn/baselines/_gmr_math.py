"""The conditional of a Gaussian mixture, its mean and its input derivatives.

NumPy alone: :class:`~t2fmp_sklearn.baselines.GMRRegressor` predicts with these
functions, and so does the exported GMR (:func:`~t2fmp_sklearn.export.load_evaluator`),
which must not import SciPy or scikit-learn. Notation as in
:mod:`~t2fmp_sklearn.baselines._gmr`.

The responsibilities are computed in log space (a log-sum-exp shifted by each
sample's largest log-density), so that inputs far from every component, where all
densities underflow, still get finite, normalised responsibilities.
"""

from typing import NamedTuple

import numpy as np

# Lower bound of the log-densities: a finite stand-in for log(0), so that inputs
# whose squared Mahalanobis distance overflows still get finite responsibilities.
_LOG_DENSITY_FLOOR = -np.finfo(np.float64).max


class ConditionalGaussians(NamedTuple):
    """Per-component quantities of a Gaussian mixture conditioned on its inputs.

    Attributes
    ----------
    log_weights : ndarray of shape (n_components,)
        ``log π_k``.
    input_means : ndarray of shape (n_components, n_features)
        ``μ_k^s``.
    input_whitening : ndarray of shape (n_components, n_features, n_features)
        ``L_k^-1`` with ``L_k`` the lower Cholesky factor of ``Σ_k^ss``, so that
        ``‖L_k^-1 (s − μ_k^s)‖²`` is the squared Mahalanobis distance.
    input_log_norm : ndarray of shape (n_components,)
        ``log det(2π Σ_k^ss) / 2``, the log normaliser of ``N(s; μ_k^s, Σ_k^ss)``.
    output_means : ndarray of shape (n_components, n_outputs)
        ``μ_k^ξ``.
    regression : ndarray of shape (n_components, n_outputs, n_features)
        ``Σ_k^ξs (Σ_k^ss)^-1``.
    covariances : ndarray of shape (n_components, n_outputs, n_outputs)
        Conditional covariances ``Σ_k^ξ|s``.
    """

    log_weights: np.ndarray
    input_means: np.ndarray
    input_whitening: np.ndarray
    input_log_norm: np.ndarray
    output_means: np.ndarray
    regression: np.ndarray
    covariances: np.ndarray


def full_covariances(gmm):
    """Covariances of a fitted Gaussian mixture as full matrices.

    Parameters
    ----------
    gmm : sklearn.mixture.GaussianMixture
        Fitted mixture of any ``covariance_type``.

    Returns
    -------
    covariances : ndarray of shape (n_components, n_dims, n_dims)
        Full covariance matrix of every component.
    """
    n_components, n_dims = gmm.means_.shape
    covariances = gmm.covariances_
    if gmm.covariance_type == "full":
        return covariances
    if gmm.covariance_type == "tied":
        return np.broadcast_to(covariances, (n_components, n_dims, n_dims)).copy()
    if gmm.covariance_type == "diag":
        return covariances[:, :, np.newaxis] * np.eye(n_dims)
    return covariances[:, np.newaxis, np.newaxis] * np.eye(n_dims)


def condition_gaussians(weights, means, covariances, n_features):
    """Split joint Gaussians into input marginals and output conditionals.

    Parameters
    ----------
    weights : ndarray of shape (n_components,)
        Mixing weights ``π_k`` (positive).
    means : ndarray of shape (n_components, n_features + n_outputs)
        Joint means, inputs first.
    covariances : ndarray of shape (n_components, n_features + n_outputs, \
            n_features + n_outputs)
        Joint covariances (symmetric positive definite).
    n_features : int
        Number of input dimensions ``I``.

    Returns
    -------
    conditional : ConditionalGaussians
        Input marginals and output conditionals of every component.
    """
    sigma_ss = covariances[:, :n_features, :n_features]
    sigma_sx = covariances[:, :n_features, n_features:]
    sigma_xx = covariances[:, n_features:, n_features:]
    chol = np.linalg.cholesky(sigma_ss)
    eye = np.broadcast_to(np.eye(n_features), sigma_ss.shape)
    whitening = np.linalg.solve(chol, eye)
    # With Z = L^-1 Σ^sξ the conditional covariance is Σ^ξξ − ZᵀZ, a form that
    # stays symmetric and is exactly the Schur complement.
    white_cross = whitening @ sigma_sx
    conditional_cov = sigma_xx - np.swapaxes(white_cross, 1, 2) @ white_cross
    regression = np.swapaxes(white_cross, 1, 2) @ whitening
    log_det = np.sum(np.log(np.diagonal(chol, axis1=1, axis2=2)), axis=1)
    return ConditionalGaussians(
        log_weights=np.log(weights),
        input_means=means[:, :n_features],
        input_whitening=whitening,
        input_log_norm=0.5 * n_features * np.log(2.0 * np.pi) + log_det,
        output_means=means[:, n_features:],
        regression=regression,
        covariances=0.5 * (conditional_cov + np.swapaxes(conditional_cov, 1, 2)),
    )


def gmr_components(X, conditional):
    """Responsibilities ``h_k(s)`` and conditional means ``m_k(s)`` of the components.

    For inputs X of shape (n_samples, n_features) and a
    :class:`ConditionalGaussians`, returns ``resp`` of shape (n_samples,
    n_components), non-negative with rows summing to 1 also far from every
    component, and ``component_means`` of shape (n_samples, n_components,
    n_outputs).
    """
    diff = X[:, np.newaxis, :] - conditional.input_means
    white = np.einsum("kij,nkj->nki", conditional.input_whitening, diff)
    with np.errstate(over="ignore"):
        mahalanobis = np.einsum("nki,nki->nk", white, white)
    log_density = (
        conditional.log_weights - conditional.input_log_norm - 0.5 * mahalanobis
    )
    np.maximum(log_density, _LOG_DENSITY_FLOOR, out=log_density)
    log_density -= log_density.max(axis=1, keepdims=True)  # the log-sum-exp shift
    resp = np.exp(log_density)
    resp /= resp.sum(axis=1, keepdims=True)
    component_means = conditional.output_means + np.einsum(
        "koi,nki->nko", conditional.regression, diff
    )
    return resp, component_means


def gmr_predict(X, conditional, *, return_cov=False, return_var=False):
    """Mean, and optionally covariance or variance, of the conditioned mixture.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Inputs s.
    conditional : ConditionalGaussians
        Conditioned mixture.
    return_cov : bool, default=False
        Also return the full output covariance ``Σ(s)`` of every sample.
    return_var : bool, default=False
        Also return its diagonal (ignored if ``return_cov``).

    Returns
    -------
    mean : ndarray of shape (n_samples, n_outputs)
        ``m(s) = Σ_k h_k(s) m_k(s)``.
    cov : ndarray of shape (n_samples, n_outputs, n_outputs)
        Only if ``return_cov``: ``Σ_k h_k (Σ_k^ξ|s + (m_k − m)(m_k − m)ᵀ)``,
        the law of total variance in its centred, cancellation-free form.
    var : ndarray of shape (n_samples, n_outputs)
        Only if ``return_var`` and not ``return_cov``: the diagonal of ``cov``.
    """
    resp, component_means = gmr_components(X, conditional)
    mean = np.einsum("nk,nko->no", resp, component_means)
    if not (return_cov or return_var):
        return mean
    spread = component_means - mean[:, np.newaxis, :]
    if return_cov:
        cov = np.einsum("nk,kop->nop", resp, conditional.covariances)
        cov += np.einsum("nk,nko,nkp->nop", resp, spread, spread)
        return mean, cov
    within = np.diagonal(conditional.covariances, axis1=1, axis2=2)
    var = resp @ within + np.einsum("nk,nko->no", resp, spread**2)
    return mean, var


def gmr_derivatives(X, conditional, order=2):
    """Conditional mean of the mixture and its input derivatives, analytically.

    With ``ℓ_k(s) = log π_k + log N(s; μ_k, Σ_k^ss)`` (``∇ℓ_k = -P_k (s - μ_k)``,
    ``∇²ℓ_k = -P_k``, ``P_k`` the input precision), ``h = softmax(ℓ)`` and the
    linear component means ``m_k(s)`` (``∇m_k = R_k``, the regression matrix):
    ``∇h_k = h_k (∇ℓ_k - ḡ)``, ``ḡ = Σ_j h_j ∇ℓ_j``, and
    ``∇²h_k = ∇h_k (∇ℓ_k - ḡ)ᵀ + h_k (∇²ℓ_k - ∇ḡ)``,
    ``∇ḡ = Σ_j ∇h_j ∇ℓ_jᵀ + h_j ∇²ℓ_j``; then ``∇m = Σ_k m_k ∇h_kᵀ + h_k R_k`` and
    ``∇²m = Σ_k m_k ∇²h_k + R_k ∇h_k ⊗ + (∇h_k ⊗ R_k)``.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
    conditional : ConditionalGaussians
    order : {0, 1, 2}, default=2

    Returns
    -------
    derivatives : list of ndarray
        ``mean`` (n_samples, n_outputs), then ``d_mean`` (n_samples, n_outputs,
        n_features) and ``d2_mean`` (n_samples, n_outputs, n_features, n_features)
        up to ``order``.
    """
    resp, component_means = gmr_components(X, conditional)
    result = [np.einsum("nk,nko->no", resp, component_means)]
    if order == 0:
        return result
    whitening = conditional.input_whitening
    precision = np.swapaxes(whitening, 1, 2) @ whitening  # (k, i, j)
    diff = X[:, np.newaxis, :] - conditional.input_means
    grad_log = -np.einsum("kij,nkj->nki", precision, diff)  # ∇ℓ_k
    centred = grad_log - np.einsum("nk,nki->ni", resp, grad_log)[:, None, :]
    grad_resp = resp[:, :, None] * centred  # (n, k, i)
    regression = conditional.regression  # (k, o, i)
    result.append(
        np.einsum("nko,nki->noi", component_means, grad_resp)
        + np.einsum("nk,koi->noi", resp, regression)
    )
    if order == 1:
        return result
    # ∇ḡ = Σ_j ∇h_j ∇ℓ_jᵀ + h_j ∇²ℓ_j, the first sum in its centred form
    # Σ_j h_j (∇ℓ_j - ḡ)(∇ℓ_j - ḡ)ᵀ: symmetric, no cancellation far from the means.
    grad_mean_log = np.einsum("nki,nkj->nij", grad_resp, centred) - np.einsum(
        "nk,kij->nij", resp, precision
    )
    hess_resp = np.einsum("nki,nkj->nkij", grad_resp, centred) - resp[
        :, :, None, None
    ] * (precision[None] + grad_mean_log[:, None])
    cross = np.einsum("koi,nkj->noij", regression, grad_resp)
    result.append(
        np.einsum("nko,nkij->noij", component_means, hess_resp)
        + cross
        + np.swapaxes(cross, 2, 3)
    )
    return result
