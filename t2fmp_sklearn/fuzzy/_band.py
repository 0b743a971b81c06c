"""The band around the reproduction: a calibrated variance, or Eq. (19) as printed.

Eq. (19) draws the band ``sqrt(Σ_l μ_l(s) f_l)`` from the clusters' output
variances ``f_l``. Those contain the spread of the trajectory along the cluster as
well as the spread between demonstrations, so on the letters ±1.96σ holds 99 % of
a held-out demonstration instead of 95 % (the regressor guide). The calibrated band
keeps Eq. (19)'s form, a membership-weighted variance, with a variance per rule
estimated from the demonstrations themselves (leave-one-demonstration-out
residuals, :mod:`~t2fmp_sklearn.fuzzy._calibration`):

``σ²(s) = Σ_l μ_l(s) (v_l + Σ_i u_li (∂ξ/∂s_i)²)``,

``μ_l`` the type-1 memberships of Eq. (15), ``v_l`` the output variance of rule
``l`` and ``u_li`` the variance of the input ``s_i`` (for a time input, of the
timing of the demonstrations) that the slope of the reproduction turns into output
variance: demonstrations that differ in timing differ most where the trajectory is
fast. Both are in the units of the data, scaled so that the band holds held-out
demonstrations at the Gaussian rates.

Conditioned on exact via-points (trajectory modulation), the variance is multiplied
by ``1 - φ(s)ᵀ M φ(s)``, ``φ = μ / ‖μ‖``: the posterior of a Gaussian process whose
correlation between two inputs is ``φ(s)ᵀ φ(s')``, observed without noise at the
via inputs, so that the band closes at each via-point and opens again over the
rules' ranges of influence (:func:`via_conditioning`).

NumPy alone (the evaluator of exported models imports it).
"""

import numpy as np


def band_variance(memberships, gradients, band_coef, conditioning=None):
    """The calibrated variance of one output model at some inputs.

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_samples)
        Type-1 memberships of Eq. (15), summing to one over the rules.
    gradients : ndarray of shape (n_samples, n_inputs)
        ``∂ξ/∂s_i`` of the model's output, in the units of ``band_coef``.
    band_coef : ndarray of shape (n_rules, n_inputs + 1)
        ``[v_l, u_l1, ..., u_lI]`` of every rule.
    conditioning : ndarray of shape (n_rules, n_rules) or None, default=None
        ``M`` of :func:`via_conditioning`.

    Returns
    -------
    variance : ndarray of shape (n_samples,)
        Non-negative.
    """
    blended = band_coef.T @ memberships  # (1 + I, n): Σ_l μ_l [v_l, u_l]
    variance = blended[0] + np.einsum("in,ni->n", blended[1:], gradients * gradients)
    if conditioning is not None:
        variance *= 1.0 - conditioned_share(memberships, conditioning)
    return np.maximum(variance, 0.0)


def conditioned_share(memberships, conditioning):
    """``φ(s)ᵀ M φ(s)`` in [0, 1]: the share of the variance the via-points explain.

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_samples)
        ``φ(s)``, the type-1 memberships of Eq. (15).
    conditioning : ndarray of shape (n_rules, n_rules)
        ``M`` of :func:`via_conditioning`.

    Returns
    -------
    share : ndarray of shape (n_samples,)
    """
    norms = np.sum(memberships * memberships, axis=0)
    quadratic = np.einsum("ln,lk,kn->n", memberships, conditioning, memberships)
    return np.clip(quadratic / np.where(norms > 0.0, norms, 1.0), 0.0, 1.0)


def via_conditioning(memberships, ridge=1e-12):
    """``M = Φᵀ (Φ Φᵀ + εI)⁻¹ Φ`` of exact via-points, from their memberships.

    ``Φ`` stacks ``φ = μ / ‖μ‖`` of the via inputs row by row; ``M`` projects onto
    their span (``φᵀ M φ = 1`` at every via input, up to the ridge ``ε`` that keeps
    coincident or more via-points than rules solvable).

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_via)
        Type-1 memberships of the via inputs.
    ridge : float, default=1e-12

    Returns
    -------
    conditioning : ndarray of shape (n_rules, n_rules)
        Symmetric, positive semi-definite.
    """
    norms = np.sqrt(np.sum(memberships * memberships, axis=0))
    features = (memberships / np.where(norms > 0.0, norms, 1.0)).T  # (n_via, L)
    gram = features @ features.T + ridge * np.eye(features.shape[0])
    projection = features.T @ np.linalg.solve(gram, features)
    return 0.5 * (projection + projection.T)
