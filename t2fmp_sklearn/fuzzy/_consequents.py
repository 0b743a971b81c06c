"""The consequents of the type-2 fuzzy model: least squares on fixed antecedents.

With the antecedents fixed, the output of Eq. (18) is linear in the lower and
upper coefficients of every rule: per-rule weighted least squares (Eq. (12)), the
global estimate on the type-reduced output ([1]), the curvature of the output, and
the objectives of the constrained problems of Eqs. (13)-(14).

References
----------
.. [1] R. Babuška, "Fuzzy Modeling for Control", Kluwer, 1998 (global and local
   least-squares estimation of Takagi-Sugeno consequents, ch. 5).
"""

import numpy as np
import scipy.linalg

from ._stack import ModelStack


def _solve_spd(gram, rhs):
    """Solve ``gram x = rhs`` for a batch of symmetric PSD systems, ridge-guarded.

    A tiny ridge relative to each system's trace makes rank-deficient systems (a rule
    without weight, a constant input) return the minimum-norm-like solution instead
    of failing.
    """
    p = gram.shape[-1]
    ridge = 1e-10 * np.trace(gram, axis1=-2, axis2=-1) / p + np.finfo(float).tiny
    regularised = gram + ridge[..., None, None] * np.eye(p)
    return np.linalg.solve(regularised, rhs[..., None])[..., 0]


def local_consequents(regressors, weights, targets):
    """Weighted least squares per rule, Eq. (12).

    ``a_l = (Sᵀ W_l S)^(-1) Sᵀ W_l ξ`` with ``W_l = diag(weights[:, l])``.

    Parameters
    ----------
    regressors : ndarray of shape (n_samples, p)
        ``S``, rows ``[1, s(k)ᵀ]``.
    weights : ndarray of shape (n_samples, n_rules)
        Non-negative weights (the type-1 memberships, times sample weights).
    targets : ndarray of shape (n_samples,)
        ``ξ`` (or ``ξ ∓ Δξ`` for the lower and upper coefficients of Eq. (11)).

    Returns
    -------
    coef : ndarray of shape (n_rules, p)
    """
    # Sᵀ W_l for every rule, sample-minor: (n_rules, p, n_samples).
    weighted_t = np.ascontiguousarray(weights.T)[:, None, :] * regressors.T
    gram = weighted_t @ regressors
    rhs = weighted_t @ targets
    return _solve_spd(gram, rhs)


def global_design(regressors, lower_weights, upper_weights):
    """Design matrices of the type-reduced output, linear in the coefficients.

    Eq. (18) at the training inputs reads ``ξ = B_lo a̲ + B_up ā`` with
    ``B_lo[k, (l, i)] = lo w_l(s_k) S[k, i] / 2`` and likewise ``B_up``. They are
    returned transposed (sample-minor), the layout in which they are built and
    multiplied fastest.

    Parameters
    ----------
    regressors : ndarray of shape (n_samples, p)
    lower_weights, upper_weights : ndarray of shape (n_rules, n_samples)
        Normalised interval memberships (:func:`type2_weights`).

    Returns
    -------
    lower_design_t, upper_design_t : ndarray of shape (n_rules * p, n_samples)
        ``B_loᵀ`` and ``B_upᵀ``.
    """
    n_rules, n_samples = lower_weights.shape
    regressors_t = 0.5 * regressors.T  # (p, n_samples)
    lower = lower_weights[:, None, :] * regressors_t
    upper = upper_weights[:, None, :] * regressors_t
    return lower.reshape(-1, n_samples), upper.reshape(-1, n_samples)


def curvature_design(model, grid, mean, scale):
    """Design matrices of the output's Hessian in standardised inputs.

    With the antecedents fixed, the Hessian of Eq. (18) in ``z = (s - mean) /
    scale`` is linear in the coefficients (standardised, as in
    :func:`global_design`): ``∇²_z ξ = H_lo a̲ + H_up ā`` with, per rule ``l`` and
    bound ``b``, ``½ (∇²ω_bl f + ∇ω_bl a_zᵀ + a_z ∇ω_blᵀ)`` written on
    ``a = [a_0, a_z]`` (:mod:`~t2fmp_sklearn.fuzzy._derivatives`).

    Parameters
    ----------
    model : Type2FuzzyModel
        Antecedents (the coefficients are not used).
    grid : ndarray of shape (n_grid, n_inputs)
        Inputs, in data units, where the curvature is measured.
    mean, scale : ndarray of shape (n_inputs,)
        The standardisation ``z = (s - mean) / scale``.

    Returns
    -------
    lower_design, upper_design : ndarray of shape (n_grid * n_inputs**2, n_rules * p)
        Rows ordered (grid point, i, k); columns (rule, coefficient).
    """
    n_grid, n_inputs = grid.shape
    stack = ModelStack([model])
    w, gw, Hw = (a[:, 0] for a in stack.interval_weights(grid, 2)[1:])
    gw = gw * scale[None, None, :, None]  # d/dz = scale · d/ds
    Hw = Hw * (scale[:, None] * scale[None, :])[None, None, :, :, None]
    z = (grid - mean) / scale
    n_rules = w.shape[1]
    p = n_inputs + 1
    design = np.zeros((2, n_grid, n_inputs, n_inputs, n_rules, p))
    design[..., 0] = Hw.transpose(0, 4, 2, 3, 1)
    design[..., 1:] = (
        Hw.transpose(0, 4, 2, 3, 1)[..., None] * z[None, :, None, None, None, :]
    )
    eye = np.eye(n_inputs)
    # ∇ω_i a_k + ∇ω_k a_i: the gradient joins the slope columns of both indices.
    grad = gw.transpose(0, 3, 2, 1)  # (2, n_grid, I, L)
    design[..., 1:] += grad[:, :, :, None, :, None] * eye[None, None, None, :, None, :]
    design[..., 1:] += grad[:, :, None, :, :, None] * eye[None, None, :, None, None, :]
    design *= 0.5
    design = design.reshape(2, n_grid * n_inputs**2, n_rules * p)
    return design[0], design[1]


def global_consequents(
    lower_design_t, upper_design_t, targets, offset, sample_weight=None, penalty=None
):
    """Centre coefficients by least squares on the type-reduced output.

    The lower and upper coefficients are ``a_l ∓ δ_l``, with the spreads ``δ_l``
    from the local estimation of Eqs. (10)-(12); the centres ``a`` minimise
    ``Σ_k w_k (ξ(k) - ξ̂(s_k))²`` over all rules at once ("global learning" of the
    consequents of a Takagi-Sugeno model, [1]), so that the model output, not each
    local model, fits the data.

    Parameters
    ----------
    lower_design_t, upper_design_t : ndarray of shape (n_rules * p, n_samples)
        From :func:`global_design`.
    targets : ndarray of shape (n_samples,)
    offset : ndarray of shape (n_rules * p,)
        ``δ`` flattened.
    sample_weight : ndarray of shape (n_samples,), default=None
    penalty : tuple of (ndarray, ndarray), default=None
        ``(G_p, r_p)`` of a quadratic penalty ``½ aᵀ G_p a - aᵀ r_p`` added to the
        objective (the curvature penalty of :func:`curvature_penalty`).

    Returns
    -------
    coef : ndarray of shape (n_rules * p,)
        The centre coefficients ``a`` flattened rule-major.
    gram : ndarray of shape (n_rules * p, n_rules * p)
        ``Bᵀ W B`` of the objective (for the constrained problem).
    rhs : ndarray of shape (n_rules * p,)
        ``Bᵀ W (ξ - offset term)``.
    """
    design_t = lower_design_t + upper_design_t
    residual_target = targets - offset @ (upper_design_t - lower_design_t)
    weighted_t = design_t if sample_weight is None else design_t * sample_weight
    gram = weighted_t @ design_t.T
    rhs = weighted_t @ residual_target
    if penalty is not None:
        gram = gram + penalty[0]
        rhs = rhs + penalty[1]
    return _solve_spd(gram, rhs), gram, rhs


def curvature_penalty(lower_design, upper_design, offset, weight):
    """``(G_p, r_p)`` of ``weight ‖H a + (H_up - H_lo) δ‖²``, ``H = H_lo + H_up``.

    The squared Hessian of the type-reduced output (:func:`curvature_design`) with
    the lower and upper coefficients ``a ∓ δ``, as a quadratic in the centres ``a``.

    Parameters
    ----------
    lower_design, upper_design : ndarray of shape (n_rows, n_rules * p)
    offset : ndarray of shape (n_rules * p,)
        ``δ`` flattened.
    weight : float
        Non-negative.

    Returns
    -------
    gram : ndarray of shape (n_rules * p, n_rules * p)
    rhs : ndarray of shape (n_rules * p,)
    """
    design = lower_design + upper_design
    fixed = (upper_design - lower_design) @ offset
    return weight * (design.T @ design), -weight * (design.T @ fixed)


def cholesky_objective(gram, rhs):
    """``P``, ``q`` with ``½ aᵀ G a - aᵀ r = ½ ‖P a - q‖² + const``.

    Used to state the least-squares objective of Eqs. (12)-(14) compactly for the
    quadratic programs: ``P = Lᵀ`` with ``G = L Lᵀ`` and ``q = L^(-1) r``.

    Parameters
    ----------
    gram : ndarray of shape (p, p)
    rhs : ndarray of shape (p,)

    Returns
    -------
    P : ndarray of shape (p, p)
    q : ndarray of shape (p,)
    """
    p = gram.shape[0]
    ridge = 1e-10 * np.trace(gram) / p + np.finfo(float).tiny
    factor = scipy.linalg.cholesky(gram + ridge * np.eye(p), lower=True)
    q = scipy.linalg.solve_triangular(factor, rhs, lower=True)
    return factor.T, q
