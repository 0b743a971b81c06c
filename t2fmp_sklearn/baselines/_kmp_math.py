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
inverse. Editing the database for via-points updates the factors in O(N²) per
via-point: a removed entry by a triangular-pentagonal QR (LAPACK ``tpqrt``) of the
trailing block, an appended entry by bordering.

References
----------
.. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
   primitives", The International Journal of Robotics Research 38(7),
   833-852, 2019.
"""


import numpy as np
from scipy.linalg import LinAlgError, cholesky, solve_triangular
from scipy.linalg.lapack import dtpqrt
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.utils import gen_batches

# A free output (NaN in a via-point) gets this variance, relative to the largest
# reference variance: its weight in the KMP is then ~1e-8 of a reference point's.
_FREE_OUTPUT_VARIANCE = 1e8
# Largest number of float64 entries of the right-hand sides solved at once when
# predicting covariances (32 MiB), to bound memory for many queries.
_COVARIANCE_BATCH_ENTRIES = 2**22
# Block size of LAPACK's blocked triangular-pentagonal QR.
_TPQRT_BLOCK = 32
# Eigenvalue floor, relative to the largest eigenvalue, when inverting the
# (possibly only semi-definite) predicted covariances of a superposition.
_EIGENVALUE_RTOL = 1e-12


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
            4.0 * gamma**2 * outer
            - 2.0 * gamma * result[0][:, :, None, None] * eye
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


def _upper_cholesky(matrix):
    """Upper Cholesky factor R of a symmetric positive definite matrix (A = RᵀR).

    Parameters
    ----------
    matrix : ndarray of shape (n, n)

    Returns
    -------
    upper : ndarray of shape (n, n)
        Upper triangular, zeros below the diagonal, Fortran-ordered (the
        order LAPACK works in, so that later solves and updates copy nothing).
    """
    try:
        return cholesky(matrix, lower=False, check_finite=False)
    except LinAlgError as exc:
        raise ValueError(
            "The KMP system K + λΣ is not numerically positive definite; "
            "increase the via-point covariance or the regularisation."
        ) from exc


def _submatrix(matrix, rows, cols):
    """``matrix[rows][:, cols]`` as a Fortran-ordered copy.

    Parameters
    ----------
    matrix : ndarray of shape (n, n)
        Fortran-ordered.
    rows, cols : ndarray of int
        Kept row and column indices.

    Returns
    -------
    sub : ndarray of shape (len(rows), len(cols))
    """
    # Gathering from the C-ordered transpose reads whole columns at a time.
    return matrix.T[np.ix_(cols, rows)].T


def cholesky_append(upper, cross, corner):
    """Bordered Cholesky update: append rows and columns to a factorised matrix.

    Parameters
    ----------
    upper : ndarray of shape (n, n)
        Upper factor R of A.
    cross : ndarray of shape (n, k)
        Block B of the new matrix ``[[A, B], [Bᵀ, C]]``.
    corner : ndarray of shape (k, k)
        Block C.

    Returns
    -------
    upper : ndarray of shape (n + k, n + k)
        Upper factor ``[[R, W], [0, R_c]]`` with ``W = R^-ᵀ B`` and
        ``R_cᵀ R_c = C − WᵀW``; O(n² k) work, Fortran-ordered.
    """
    n, k = cross.shape
    border = solve_triangular(upper, cross, trans="T", check_finite=False)
    updated = np.zeros((n + k, n + k), order="F")
    updated[:n, :n] = upper
    updated[:n, n:] = border
    updated[n:, n:] = _upper_cholesky(corner - border.T @ border)
    return updated


def cholesky_delete(upper, removed):
    """Cholesky downdate: remove some rows and the same columns of A.

    With ``f`` the first removed index, the rows of R above ``f`` are kept (on
    the kept columns). Below, the kept rows and columns of R form a triangle T
    and the removed rows a dense block D (on the kept columns); the new
    trailing factor is the triangular factor of ``[T; D]``, i.e. of
    ``TᵀT + DᵀD``, a triangular-pentagonal QR (LAPACK ``tpqrt``) in
    O(n² len(removed)) work.

    Parameters
    ----------
    upper : ndarray of shape (n, n)
        Upper factor R of A, Fortran-ordered.
    removed : array-like of int
        Indices of the removed rows and columns (at least one).

    Returns
    -------
    upper : ndarray of shape (n - len(removed), n - len(removed))
        Upper factor of the reduced matrix, with a positive diagonal,
        Fortran-ordered.
    """
    n = upper.shape[0]
    removed = np.unique(removed)
    kept = np.setdiff1d(np.arange(n), removed)
    first = removed[0]
    trailing = kept[first:]
    reduced = np.zeros((kept.size, kept.size), order="F")
    reduced[:first] = _submatrix(upper, kept[:first], kept)
    if trailing.size:
        # tpqrt overwrites both arguments: they are fresh copies.
        triangle, _, _, info = dtpqrt(
            0,
            min(_TPQRT_BLOCK, trailing.size),
            _submatrix(upper, trailing, trailing),
            _submatrix(upper, removed, trailing),
            overwrite_a=True,
            overwrite_b=True,
        )
        if info != 0:
            raise ValueError(f"LAPACK dtpqrt failed with info={info}.")
        # A QR factor is unique up to row signs; Cholesky's has a positive
        # diagonal. tpqrt leaves the (zero) entries below the diagonal alone.
        triangle *= np.where(np.diagonal(triangle) < 0.0, -1.0, 1.0)[:, None]
        reduced[first:, first:] = triangle
    return reduced


def kmp_covariance(kernel_rows, covariance_factor, n_outputs, scale):
    """KMP covariance ``scale · (I_O − k* (K + λ_c Σ)^-1 k*ᵀ)`` of every query.

    Parameters
    ----------
    kernel_rows : ndarray of shape (n_queries, n_reference)
        ``k(s*, s_n)`` for every query and database input.
    covariance_factor : ndarray of shape (n_reference * n_outputs, \
            n_reference * n_outputs)
        Upper Cholesky factor of ``K + λ_c Σ``.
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
        white = solve_triangular(covariance_factor, rhs, trans="T", check_finite=False)
        white = white.reshape(n_reference * n_outputs, -1, n_outputs)
        cov[batch] = scale * (eye - np.einsum("aqo,aqp->qop", white, white))
    return cov


def reference_inputs(X, n_reference):
    """Inputs of the reference database drawn from the training inputs.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Training inputs.
    n_reference : int or None
        None: every distinct input row (for demonstrations on a common time
        grid, the grid). An int with one input feature: that many evenly
        spaced points from the smallest to the largest input. An int with
        several features: that many distinct input rows at evenly spaced
        ranks of their lexicographic order.

    Returns
    -------
    inputs : ndarray of shape (n_reference, n_features)
    """
    distinct = np.unique(X, axis=0)
    if n_reference is None:
        return distinct
    if X.shape[1] == 1:
        return np.linspace(distinct[0, 0], distinct[-1, 0], n_reference)[:, None]
    ranks = np.linspace(0, distinct.shape[0] - 1, n_reference)
    return distinct[np.unique(np.round(ranks).astype(np.intp))]


def update_database(database, factors, replaced, via, *, gamma, regularizations):
    """Replace and append database entries, updating the Cholesky factors.

    Parameters
    ----------
    database : tuple of ndarray
        ``(inputs, means, covariances)`` of shapes (N, I), (N, O), (N, O, O).
    factors : tuple of ndarray
        Upper Cholesky factors of ``K + λΣ`` for each regularisation, of shape
        (N·O, N·O).
    replaced : ndarray of shape (n_replaced,)
        Indices of the entries to remove.
    via : tuple of ndarray
        ``(inputs, means, covariances)`` of the entries to append, of shapes
        (n_via, I), (n_via, O), (n_via, O, O).
    gamma : float
        Kernel parameter ``ℓ``.
    regularizations : tuple of float
        The ``λ`` of each factor.

    Returns
    -------
    database : tuple of ndarray
        The kept entries followed by the appended ones.
    factors : list of ndarray
        Their factors, by one downdate and one bordered update (O(N²) per
        entry).
    """
    inputs, means, covariances = database
    via_inputs, via_means, via_covariances = via
    n_outputs = means.shape[1]
    factors = list(factors)
    if replaced.size:
        # Rows and columns of the replaced entries, point-major.
        removed = (replaced[:, None] * n_outputs + np.arange(n_outputs)).ravel()
        factors = [cholesky_delete(factor, removed) for factor in factors]
    kept = np.setdiff1d(np.arange(inputs.shape[0]), replaced)
    cross = np.kron(rbf_kernel(inputs[kept], via_inputs, gamma), np.eye(n_outputs))
    factors = [
        cholesky_append(
            factor, cross, kmp_system(via_inputs, via_covariances, gamma, reg)
        )
        for factor, reg in zip(factors, regularizations, strict=True)
    ]
    database = (
        np.vstack([inputs[kept], via_inputs]),
        np.vstack([means[kept], via_means]),
        np.concatenate([covariances[kept], via_covariances]),
    )
    return database, factors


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
