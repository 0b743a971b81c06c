"""The mathematics of kernelized movement primitives (KMP) [1].

Notation of [1] (section "Kernelized movement primitives"):

- database ``D = {s_n, μ_n, Σ_n}``, n = 1..N: inputs ``s_n ∈ R^I``, means
  ``μ_n ∈ R^O`` and covariances ``Σ_n ∈ R^(O×O)``;
- kernel ``k(s, s') = exp(−ℓ ‖s − s'‖²)`` (``ℓ`` is ``gamma``;
  :func:`sklearn.metrics.pairwise.rbf_kernel`), applied to every output alike: the
  block kernel is ``k(s, s') I_O``;
- ``K = [k(s_i, s_j) I_O]`` (NO × NO), ``Σ = blockdiag(Σ_1, ..., Σ_N)``,
  ``μ = [μ_1; ...; μ_N]``, ``k* = [k(s*, s_1) I_O, ..., k(s*, s_N) I_O]``;
- KMP mean ``E[ξ(s*)] = k* (K + λ Σ)^-1 μ``;
- KMP covariance ``D[ξ(s*)] = (N / λ_c) (k(s*, s*) I_O − k* (K + λ_c Σ)^-1 k*ᵀ)``.

Both systems are solved through their Cholesky factors, never through an explicit
inverse; an edited database (via-points) through the factor of the fitted one
(:mod:`._kmp_solver`).

References
----------
.. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
   primitives", The International Journal of Robotics Research 38(7),
   833-852, 2019.
"""

import numpy as np
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.utils import gen_batches

# A free output (NaN in a via-point) gets this variance, relative to the largest
# reference variance: its weight in the KMP is then ~1e-8 of a reference point's.
_FREE_OUTPUT_VARIANCE = 1e8
# Largest number of float64 entries of the right-hand sides solved at once when
# predicting covariances (32 MiB), to bound memory for many queries.
_COVARIANCE_BATCH_ENTRIES = 2**22
# Eigenvalue floor, relative to the largest eigenvalue, when inverting the
# (possibly only semi-definite) predicted covariances of a superposition.
_EIGENVALUE_RTOL = 1e-12
# Smallest squared data scale, relative to the largest squared magnitude of the
# data (a spread of 1e-12 of it, near the float resolution): the scale of
# constant data. Data that are all zero get the scale 1.
_SCALE_FLOOR = 1e-24
#: Largest number of rows ``N·O`` of a KMP system ``K + λΣ`` (N database
#: entries, O outputs): KMP keeps two dense Cholesky factors of it, of
#: ``(N·O)²`` float64 entries each, 512 MB each at this limit.
MAX_SYSTEM_SIZE = 8000


def kmp_derivatives(X, inputs, dual_coef, gamma, order=2):
    """KMP mean ``k(s) α`` and its input derivatives, analytically.

    ``∇k_n = -2ℓ (s - s_n) k_n`` and ``∇²k_n = (4ℓ² (s - s_n)(s - s_n)ᵀ - 2ℓ I) k_n``
    for the Gaussian kernel ``k(s, s_n) = exp(-ℓ ‖s - s_n‖²)``.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
    inputs : ndarray of shape (n_reference, n_features)
        Database inputs ``s_n``.
    dual_coef : ndarray of shape (n_reference, n_outputs)
        ``α = (K + λΣ)^-1 μ``.
    gamma : float
        ``ℓ``.
    order : {0, 1, 2}, default=2

    Returns
    -------
    derivatives : list of ndarray
        ``mean`` (n_samples, n_outputs), then (n_samples, n_outputs, n_features)
        and (n_samples, n_outputs, n_features, n_features) up to ``order``.
    """
    kernel = rbf_kernel(X, inputs, gamma)
    result = [kernel @ dual_coef]
    if order == 0:
        return result
    diff = X[:, None, :] - inputs[None, :, :]  # (n, N, i)
    weighted = kernel[:, :, None] * diff
    result.append(-2.0 * gamma * np.einsum("nmi,mo->noi", weighted, dual_coef))
    if order == 2:
        outer = np.einsum("nmi,nmj,mo->noij", weighted, diff, dual_coef)
        eye = np.eye(X.shape[1])
        result.append(
            4.0 * gamma**2 * outer - 2.0 * gamma * result[0][:, :, None, None] * eye
        )
    return result


def kmp_system(inputs, covariances, gamma, regularization):
    """The regularised KMP matrix ``K + λ Σ`` of a database.

    Parameters
    ----------
    inputs : ndarray of shape (n_reference, n_features)
        Database inputs ``s_n``.
    covariances : ndarray of shape (n_reference, n_outputs, n_outputs)
        Database covariances ``Σ_n``.
    gamma : float
        Kernel parameter ``ℓ``.
    regularization : float
        ``λ`` (mean) or ``λ_c`` (covariance).

    Returns
    -------
    system : ndarray of shape (n_reference * n_outputs, n_reference * n_outputs)
        Point-major: rows ``n * n_outputs + o``.
    """
    n_reference, n_outputs = covariances.shape[:2]
    system = np.kron(rbf_kernel(inputs, inputs, gamma), np.eye(n_outputs))
    # A 4-D view of the blocks: [n, :, n, :] is the diagonal block of point n.
    blocks = system.reshape(n_reference, n_outputs, n_reference, n_outputs)
    diagonal = np.arange(n_reference)
    blocks[diagonal, :, diagonal, :] += regularization * covariances
    return system


def kmp_covariance(kernel_rows, system, n_outputs, scale):
    """KMP covariance ``scale · (I_O − k* (K + λ_c Σ)^-1 k*ᵀ)`` of every query.

    Parameters
    ----------
    kernel_rows : ndarray of shape (n_queries, n_reference)
        ``k(s*, s_n)`` for every query and database input.
    system : EditedSystem
        The system ``K + λ_c Σ`` of the database (:mod:`._kmp_solver`).
    n_outputs : int
        Number of outputs O.
    scale : float
        ``N / λ_c``.

    Returns
    -------
    cov : ndarray of shape (n_queries, n_outputs, n_outputs)
    """
    n_queries, n_reference = kernel_rows.shape
    eye = np.eye(n_outputs)
    cov = np.empty((n_queries, n_outputs, n_outputs))
    batch_size = max(1, _COVARIANCE_BATCH_ENTRIES // (n_reference * n_outputs**2))
    for batch in gen_batches(n_queries, batch_size):
        # k*ᵀ of the batch side by side: entry [(n, o), (q, p)] = k(s_q, s_n) δ_op.
        rhs = np.einsum("qn,op->noqp", kernel_rows[batch], eye)
        rhs = rhs.reshape(n_reference * n_outputs, -1)
        quadratic = np.zeros((rhs.shape[1] // n_outputs, n_outputs, n_outputs))
        for sign, white in system.whitened(rhs):
            white = white.reshape(white.shape[0], -1, n_outputs)
            quadratic += sign * np.einsum("aqo,aqp->qop", white, white)
        cov[batch] = scale * (eye - quadratic)
    return cov


def _free_output_covariances(covariances, free, variance):
    """Decouple and inflate the outputs left free at via-points.

    Parameters
    ----------
    covariances : ndarray of shape (n_via, n_outputs, n_outputs)
        Via-point covariances.
    free : ndarray of shape (n_via, n_outputs), dtype=bool
        Outputs without a desired value.
    variance : float
        Variance given to a free output.

    Returns
    -------
    covariances : ndarray of shape (n_via, n_outputs, n_outputs)
        Free outputs uncorrelated with the others and of variance ``variance``.
    """
    kept = ~free
    covariances = np.where(kept[:, :, None] & kept[:, None, :], covariances, 0.0)
    diagonal = np.arange(free.shape[1])
    covariances[:, diagonal, diagonal] += np.where(free, variance, 0.0)
    return covariances


def _stable_precisions(covariances):
    """Inverses of symmetric positive semi-definite matrices, eigenvalues floored.

    Parameters
    ----------
    covariances : ndarray of shape (..., n_outputs, n_outputs)

    Returns
    -------
    precisions : ndarray of shape (..., n_outputs, n_outputs)
    """
    values, vectors = np.linalg.eigh(covariances)
    floor = _EIGENVALUE_RTOL * np.max(np.abs(values), axis=-1, keepdims=True)
    values = np.maximum(values, np.maximum(floor, np.finfo(np.float64).tiny))
    return np.einsum("...ij,...j,...kj->...ik", vectors, 1.0 / values, vectors)


def _column_variances(values):
    """Variances of the columns of ``values``, computed without overflow.

    The data are divided by their largest magnitude first, so that the squares
    stay finite; the result overflows to infinity only when the variance
    itself exceeds the float range.
    """
    peak = np.float64(np.max(np.abs(values)))
    if peak == 0.0:
        return np.zeros(values.shape[1]), 0.0
    with np.errstate(over="ignore"):
        return np.var(values / peak, axis=0) * peak**2, peak


def data_scales(X, Y):
    """Squared scales ``(s_x², s_y²)`` of the inputs and the outputs.

    ``s_x² = Σ_i Var(X_i)`` is the squared length of the input cloud (``T²/12``
    for time evenly sampled over [0, T]); ``s_y² = mean_o Var(Y_o)`` the mean
    output variance. Each is floored at 1e-24 times the largest squared
    magnitude of its data (1 for data that are all zero), so that constant
    data give finite "scale" settings in any units. X is (n_samples,
    n_features) and Y (n_samples, n_outputs).

    Raises
    ------
    ValueError
        If a squared scale leaves the float range (data beyond about 1e154 in
        magnitude, or a spread below about 1e-154).
    """
    scales = []
    for name, values, reduce in (("X", X, np.sum), ("y", Y, np.mean)):
        variances, peak = _column_variances(values)
        with np.errstate(over="ignore"):
            floor = _SCALE_FLOOR * peak**2 if peak > 0 else np.float64(1.0)
            scale = float(max(reduce(variances), floor))
        if not (np.isfinite(scale) and scale >= np.finfo(np.float64).tiny):
            raise ValueError(
                f"The squared scale of {name} leaves the float range (values up to "
                f"{peak:.3g}, squared scale {scale:.3g}); rescale {name} (e.g. divide "
                "it by its largest magnitude)."
            )
        scales.append(scale)
    return tuple(scales)


def check_system_size(n_reference, n_outputs):
    """Refuse a KMP system too large to factorise, before it is allocated.

    ``K + λΣ`` has ``N·O`` rows and KMP keeps two dense Cholesky factors of
    it, each of ``(N·O)²`` float64 entries.

    Parameters
    ----------
    n_reference : int
        Number N of database entries.
    n_outputs : int
        Number O of outputs.

    Raises
    ------
    ValueError
        If ``N·O`` exceeds :data:`MAX_SYSTEM_SIZE`.
    """
    size = n_reference * n_outputs
    if size > MAX_SYSTEM_SIZE:
        gib = 2 * size**2 * 8 / 2**30
        raise ValueError(
            f"The KMP system would have {n_reference} entries x {n_outputs} "
            f"outputs = {size} rows (two dense factors of {gib:.3g} GiB); at most "
            f"{MAX_SYSTEM_SIZE} rows are allowed. Set n_reference to at most "
            f"{MAX_SYSTEM_SIZE // n_outputs}, or use fewer via-points."
        )
