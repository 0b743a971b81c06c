"""The superposition of Eqs. (23)-(25) and its derivatives in the input.

Notation (EQUATIONS.md, section 7): candidates ``u = 1..U`` with outputs
``ξ_u(s) ∈ R^O``, keypoints ``(š_κ, ξ̌_κ)``, ``κ = 1..K``, fuzzifier ``m`` and
``q = 1 / (m - 1)``. With the squared keypoint distances

    ``e_uκ(s) = ‖ξ_u(s) - ξ̌_κ‖² + λ² ‖s - š_κ‖²``

(the fixed outputs of the keypoint only; ``λ = 0`` for the distance as printed),
``Dx_u² = E_u = Π_κ e_uκ`` and Eq. (24) reads ``μ_u = E_u^(-q) / Σ_υ E_υ^(-q)``.

Smoothness. The exponent ``2/(m-1)`` of Eq. (24) applied to the product of
distances is the exponent ``q`` applied to the product of *squared* distances,
which are polynomials of the candidates' outputs and of the input: no kink where
a candidate meets a keypoint. Near its keypoint a candidate's ``E`` vanishes like
``(s - š)²``, so its priority deviates from 1 like ``|s - š|^(2q)``: C∞ for
``m = 2``, C² for ``m < 2``, but only ``C^⌊2q⌋`` for ``m > 2`` (a kink at ``m = 3``),
hence the fuzzifier of :class:`TrajectorySuperposition` is at most 2.

Derivatives. As for the memberships of Eq. (15)
(:mod:`~t2fmp_sklearn.fuzzy._derivatives`), the priorities are written against the
nearest candidate ``k`` of each sample, ``ρ_u = v_k / v_u`` with ``v = E^q``, so
that no term divides by the vanishing ``E_k`` of a candidate at its keypoint. Each
``e_uκ`` is divided by its largest value over the candidates (a common factor of
every ``E``, which leaves ``μ`` unchanged), so the products stay in [0, 1].

Arrays: candidates first, then samples: ``(U, n, ...)``; gradients carry an input
axis ``i`` last, Hessians two.
"""

import numpy as np


def squared_distances(candidates, inputs, keypoint_inputs, keypoint_outputs, scale):
    """``e_uκ`` and their gradients and Hessians in the input.

    Parameters
    ----------
    candidates : list of ndarray
        ``[Y (U, n, O), dY (U, n, O, I), d2Y (U, n, O, I, I)]`` up to the order
        needed.
    inputs : ndarray of shape (n, I)
    keypoint_inputs : ndarray of shape (K, I)
    keypoint_outputs : ndarray of shape (K, O)
        NaN where an output of a keypoint is free.
    scale : float
        ``λ``.

    Returns
    -------
    derivatives : list of ndarray
        ``e`` (U, n, K), then ``∇e`` (U, n, K, I) and ``∇²e`` (U, n, K, I, I).
    """
    fixed = ~np.isnan(keypoint_outputs)  # (K, O)
    diff = np.where(fixed, candidates[0][:, :, None, :] - keypoint_outputs, 0.0)
    gap = inputs[:, None, :] - keypoint_inputs[None]  # (n, K, I)
    squared = np.einsum("unko,unko->unk", diff, diff)
    result = [squared + scale**2 * np.einsum("nki,nki->nk", gap, gap)[None]]
    if len(candidates) > 1:
        dY = candidates[1]
        result.append(
            2.0 * np.einsum("unko,unoi->unki", diff, dY) + 2.0 * scale**2 * gap[None]
        )
    if len(candidates) > 2:
        n_inputs = inputs.shape[1]
        hessian = 2.0 * np.einsum("ko,unoi,unoj->unkij", fixed, dY, dY)
        hessian += 2.0 * np.einsum("unko,unoij->unkij", diff, candidates[2])
        hessian += 2.0 * scale**2 * np.eye(n_inputs)
        result.append(hessian)
    return result


def _leave_out_products(factors, n_left_out):
    """Products of ``factors`` (..., K) over κ leaving out one or two of them.

    Returns ``(..., K)`` (one left out) or ``(..., K, K)`` (two, zero on the
    diagonal), without division so that vanishing factors are exact.
    """
    K = factors.shape[-1]
    eye = np.eye(K, dtype=bool)
    if n_left_out == 1:
        return np.prod(np.where(eye, 1.0, factors[..., None, :]), axis=-1)
    left_out = eye[:, None, :] | eye[None, :, :]  # (K, K, K): κ in {a, b}
    products = np.prod(np.where(left_out, 1.0, factors[..., None, None, :]), axis=-1)
    return np.where(eye, 0.0, products)


def distance_products(distances):
    """``E_u = Π_κ e_uκ`` (scaled per keypoint) and its gradient and Hessian.

    Parameters
    ----------
    distances : list of ndarray
        From :func:`squared_distances`.

    Returns
    -------
    products : list of ndarray
        ``E`` (U, n), then ``∇E`` (U, n, I) and ``∇²E`` (U, n, I, I), each divided
        by ``Π_κ max_u e_uκ`` (common to all candidates).
    """
    largest = distances[0].max(axis=0, keepdims=True)  # (1, n, K)
    scale = np.where(largest > 0.0, largest, 1.0)
    e = distances[0] / scale
    result = [np.prod(e, axis=-1)]
    if len(distances) == 1:
        return result
    ge = distances[1] / scale[..., None]
    one_out = _leave_out_products(e, 1)
    result.append(np.einsum("unk,unki->uni", one_out, ge))
    if len(distances) > 2:
        He = distances[2] / scale[..., None, None]
        two_out = _leave_out_products(e, 2)
        result.append(
            np.einsum("unk,unkij->unij", one_out, He)
            + np.einsum("unab,unai,unbj->unij", two_out, ge, ge)
        )
    return result


def _powers(E, gE, HE, q):
    """``v = E^q`` and its derivatives, finite where ``E = 0`` (``q >= 1``)."""
    v = E**q
    if gE is None:
        return v, None, None
    safe = np.where(E > 0.0, E, 1.0)
    first = np.where(E > 0.0, q * safe ** (q - 1.0), 1.0 if q == 1.0 else 0.0)
    gv = first[..., None] * gE
    if HE is None:
        return v, gv, None
    # q(q-1) E^(q-2) ∇E ∇Eᵀ = q(q-1) E^(q-1) (∇E ∇Eᵀ / E), the bracket bounded.
    ratio = np.where(E > 0.0, 1.0 / safe, 0.0)
    outer = gE[..., :, None] * gE[..., None, :]
    Hv = first[..., None, None] * (HE + (q - 1.0) * outer * ratio[..., None, None])
    return v, gv, Hv


def priority_derivatives(products, fuzzifier):
    """The priorities ``μ_u`` of Eq. (24) and their derivatives.

    Parameters
    ----------
    products : list of ndarray
        From :func:`distance_products`.
    fuzzifier : float
        ``m`` in (1, 2] for finite second derivatives at the keypoints.

    Returns
    -------
    priorities : list of ndarray
        ``μ`` (U, n), then ``∇μ`` (U, n, I) and ``∇²μ`` (U, n, I, I). Each sums to
        one (its derivatives to zero) over the candidates.
    """
    q = 1.0 / (fuzzifier - 1.0)
    E = products[0]
    gE = products[1] if len(products) > 1 else None
    HE = products[2] if len(products) > 2 else None
    v, gv, Hv = _powers(E, gE, HE, q)
    nearest = np.argmin(E, axis=0)  # (n,)
    samples = np.arange(E.shape[1])
    Ek = E[nearest, samples]
    candidates = np.arange(E.shape[0])[:, None]
    # Candidates tied with the nearest at a keypoint share its priority.
    fixed = (candidates == nearest) | ((E == 0.0) & (Ek == 0.0))
    vk = v[nearest, samples]
    inv = np.where(fixed, 0.0, 1.0 / np.where(fixed, 1.0, v))
    rho = np.where(fixed, 1.0, vk * inv)
    total = rho.sum(axis=0)
    mu = rho / total
    if gv is None:
        return [mu]
    gvk = gv[nearest, samples]
    ginv = -gv * (inv * inv)[..., None]  # ∇(1 / v_u), zero where fixed
    grho = gvk * inv[..., None] + vk[..., None] * ginv
    gtotal = grho.sum(axis=0)
    gmu = (grho - mu[..., None] * gtotal) / total[..., None]
    if Hv is None:
        return [mu, gmu]
    Hvk = Hv[nearest, samples]
    inv4 = inv[..., None, None]
    Hinv = -Hv * inv4**2 + 2.0 * gv[..., :, None] * gv[..., None, :] * inv4**3
    cross = gvk[..., :, None] * ginv[..., None, :]
    Hrho = Hvk * inv4 + cross + np.swapaxes(cross, -1, -2) + vk[..., None, None] * Hinv
    Htotal = Hrho.sum(axis=0)
    sym = gmu[..., :, None] * gtotal[..., None, :]
    Hmu = (
        Hrho - sym - np.swapaxes(sym, -1, -2) - mu[..., None, None] * Htotal
    ) / total[..., None, None]
    return [mu, gmu, Hmu]


def superposed_derivatives(candidates, priorities):
    """Eq. (25), ``ξ = Σ_u μ_u ξ_u``, and its derivatives by the product rule.

    Parameters
    ----------
    candidates : list of ndarray
        ``[Y (U, n, O), dY (U, n, O, I), d2Y (U, n, O, I, I)]``.
    priorities : list of ndarray
        From :func:`priority_derivatives`, of the same length.

    Returns
    -------
    derivatives : list of ndarray
        ``Y`` (n, O), ``dY`` (n, O, I), ``d2Y`` (n, O, I, I), up to the order
        given.
    """
    Y, mu = candidates[0], priorities[0]
    result = [np.einsum("un,uno->no", mu, Y)]
    if len(candidates) > 1:
        dY, gmu = candidates[1], priorities[1]
        result.append(
            np.einsum("un,unoi->noi", mu, dY) + np.einsum("uno,uni->noi", Y, gmu)
        )
    if len(candidates) > 2:
        cross = np.einsum("unoi,unj->noij", dY, gmu)
        result.append(
            np.einsum("un,unoij->noij", mu, candidates[2])
            + cross
            + np.swapaxes(cross, -1, -2)
            + np.einsum("uno,unij->noij", Y, priorities[2])
        )
    return result
