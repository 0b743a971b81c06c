"""The mathematics of the ProMP baseline: its basis, its via-points, its conditioning.

A ProMP [1] writes the trajectory of O outputs at the phase ``z ∈ [0, 1]`` as
``ξ_o(z) = φ(z)ᵀ w_o`` with ``w = [w_1; ...; w_O] ~ N(μ_w, Σ_w)`` (output-major, the
layout of ``movement_primitives``) and ``n`` normalised Gaussian basis functions
``φ_i(z) ∝ exp(−(z − c_i)² / (2h))`` centred at ``c_i = i / (n − 1)``, of width
``h = −1 / (8 n² ln 0.7)`` (the basis of ``movement_primitives.promp.ProMP``).

Conditioning on via-points (Eqs. (5)-(6) of [1]) is done once for all of them, in
the square-root form: with ``Σ_w = L Lᵀ`` and the observation rows ``H`` (one per
asked output of a via-point, noise variances ``D``), ``Ã = D^(-1/2) H L`` and the
Cholesky factor ``Rᵀ R = I + ÃᵀÃ`` (eigenvalues at least 1, so always definite),

- ``μ_w' = μ_w + L R^-1 R^-ᵀ Ãᵀ D^(-1/2) (ξ̂ − H μ_w)``,
- ``Σ_w' = (R^-ᵀ Lᵀ)ᵀ (R^-ᵀ Lᵀ)``, symmetric positive semi-definite by construction.

No matrix is inverted explicitly, and the cost is linear in the number of
via-points: many via-points, even more than weights, condition stably.

References
----------
.. [1] A. Paraschos, C. Daniel, J. Peters, G. Neumann, "Probabilistic movement
   primitives", NeurIPS 26, 2013.
"""

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular

#: Overlap of neighbouring basis functions (that of ``movement_primitives``).
_OVERLAP = 0.7
#: Noise variance of an exact via-point, relative to the largest prior variance
#: at the via-points: a spread of 1e-5 of the prior's, so that the conditioning
#: stays definite.
_EXACT_VARIANCE_RTOL = 1e-10
#: Via-points whose phases are closer than this are at the same phase.
_SAME_PHASE_ATOL = 1e-12


def promp_basis(phase, n_weights_per_dim):
    """The normalised Gaussian basis ``φ(z)`` at phases.

    Parameters
    ----------
    phase : ndarray of shape (n_samples,)
        Phases in [0, 1].
    n_weights_per_dim : int
        Number n of basis functions.

    Returns
    -------
    basis : ndarray of shape (n_samples, n_weights_per_dim)
        Every row sums to 1.
    """
    centres = np.linspace(0.0, 1.0, n_weights_per_dim)
    width = -1.0 / (8.0 * n_weights_per_dim**2 * np.log(_OVERLAP))
    activations = np.exp(-((phase[:, None] - centres) ** 2) / (2.0 * width))
    return activations / activations.sum(axis=1, keepdims=True)


def promp_mean_var(basis, weight_mean, weight_cov):
    """Mean ``φᵀ μ_o`` and variance ``φᵀ Σ_oo φ`` of every output.

    Parameters
    ----------
    basis : ndarray of shape (n_samples, n)
    weight_mean : ndarray of shape (O * n,)
    weight_cov : ndarray of shape (O * n, O * n)

    Returns
    -------
    mean, variance : ndarray of shape (n_samples, O)
    """
    n = basis.shape[1]
    n_outputs = weight_mean.size // n
    mean = basis @ weight_mean.reshape(n_outputs, n).T
    outputs = np.arange(n_outputs)
    blocks = weight_cov.reshape(n_outputs, n, n_outputs, n)[outputs, :, outputs, :]
    variance = np.einsum("si,oij,sj->so", basis, blocks, basis)
    return mean, np.maximum(variance, 0.0)


def merge_via_points(phases, outputs):
    """Merge via-points at the same phase; refuse those that conflict.

    Parameters
    ----------
    phases : ndarray of shape (n_via,)
    outputs : ndarray of shape (n_via, O)
        NaN: that output is free at that via-point.

    Returns
    -------
    phases : ndarray of shape (n_distinct,)
    outputs : ndarray of shape (n_distinct, O)
        One row per distinct phase, each output the value asked there (NaN if
        none).

    Raises
    ------
    ValueError
        If two via-points at the same phase ask different values of an output:
        no trajectory passes through both.
    """
    order = np.argsort(phases, kind="stable")
    phases, outputs = phases[order], outputs[order]
    new = np.concatenate([[True], np.diff(phases) > _SAME_PHASE_ATOL])
    starts = np.flatnonzero(new)
    if starts.size == phases.size:
        return phases, outputs
    low = np.fmin.reduceat(outputs, starts, axis=0)
    high = np.fmax.reduceat(outputs, starts, axis=0)
    conflict = np.argwhere(low != high)  # NaN != NaN is only for all-free outputs
    conflict = conflict[~np.isnan(low[conflict[:, 0], conflict[:, 1]])]
    if conflict.size:
        group, output = conflict[0]
        members = order[np.flatnonzero(np.cumsum(new) - 1 == group)]
        raise ValueError(
            f"Conflicting via-points {sorted(members.tolist())} for output "
            f"{int(output)}: the same time with different values "
            f"{float(low[group, output])!r} and {float(high[group, output])!r}."
        )
    return phases[starts], low


def condition_weights(weight_mean, weight_cov, basis, targets, noise):
    """The weight distribution conditioned on via-points, in square-root form.

    Parameters
    ----------
    weight_mean : ndarray of shape (O * n,)
    weight_cov : ndarray of shape (O * n, O * n)
        Symmetric positive semi-definite.
    basis : ndarray of shape (n_via, n)
        ``φ`` at the via-points' phases.
    targets : ndarray of shape (n_via, O)
        Asked outputs; NaN leaves an output free (it is not observed).
    noise : float
        Variance of every asked output (0: exact, then a variance of 1e-10 of the
        largest prior variance at the via-points is used).

    Returns
    -------
    weight_mean : ndarray of shape (O * n,)
    weight_cov : ndarray of shape (O * n, O * n)
    """
    n_via, n = basis.shape
    n_outputs = targets.shape[1]
    # One observation row per asked output: e_o ⊗ φ(z_k), output-major weights.
    rows = np.einsum("op,ki->kopi", np.eye(n_outputs), basis)
    rows = rows.reshape(n_via * n_outputs, n_outputs * n)
    asked = ~np.isnan(targets.ravel())
    rows, values = rows[asked], targets.ravel()[asked]
    eigenvalues, vectors = np.linalg.eigh(0.5 * (weight_cov + weight_cov.T))
    root = vectors * np.sqrt(np.maximum(eigenvalues, 0.0))  # Σ_w = L Lᵀ
    projected = rows @ root
    prior_variance = np.einsum("md,md->m", projected, projected)
    floor = _EXACT_VARIANCE_RTOL * max(
        float(np.max(prior_variance)), np.finfo(float).tiny
    )
    scale = 1.0 / np.sqrt(noise + floor)
    whitened = projected * scale
    residual = (values - rows @ weight_mean) * scale
    information = whitened.T @ whitened
    information[np.diag_indices_from(information)] += 1.0
    factor = cho_factor(information, lower=False, check_finite=False)
    mean = weight_mean + root @ cho_solve(factor, whitened.T @ residual)
    half = solve_triangular(
        np.triu(factor[0]), root.T, trans="T", lower=False, check_finite=False
    )
    return mean, half.T @ half
