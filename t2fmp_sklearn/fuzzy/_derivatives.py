"""Analytic derivatives of the type-2 reproduction with respect to the input.

The reproduction of Eqs. (15)-(18) is a smooth function of the input ``s`` (for the
smooth interval constructions and ``m <= 2``), so its velocity and acceleration
references follow by the chain rule through four stages, each vectorised over
models ``r``, rules ``l`` and samples ``n`` (samples last, as in
:class:`~t2fmp_sklearn.fuzzy.ModelStack`):

1. distances ``D_l = ‖W_lᵀ (s - c_l)‖²``: ``∇D_l = 2 Â_l (s - c_l)``,
   ``∇²D_l = 2 Â_l``;
2. memberships of Eq. (15), written against the nearest rule ``k``:
   ``ρ_l = v_k / v_l`` with ``v = D^q``, ``q = 1/(m - 1)``, and ``μ_l = ρ_l / Σ ρ``.
   ``ρ_k = 1`` identically, so no term divides by the vanishing distance of the
   nearest rule (a via-point rule at its own input, say). ``v = D^q`` is C² at
   ``D = 0`` only for ``q >= 1`` (``m <= 2``): for ``m > 2`` the memberships have
   a cusp at every centre, and the derivatives returned there are those at a
   relative distance of 1e-8 (finite, not meaningful);
3. interval memberships (:mod:`~t2fmp_sklearn.fuzzy._intervals`), with the
   damping near pinned rules, and their normalisation ``ω = bound / Σ bound``;
4. the type-reduced output ``y = ½ Σ_b Σ_l ω_bl (a_bl · [1; s])``.

Arrays: gradients carry an input axis ``i`` before the samples, ``(..., I, n)``;
Hessians two, ``(..., I, I, n)``. These are the stages of the staged path of the
blend kernel (:mod:`~t2fmp_sklearn.fuzzy._blend`), which contracts the weights
with the coefficients (stage 4) and holds the packed path of the affine models.
"""

import numpy as np

from ._intervals import LOWER_FLOOR, undamped_bounds

#: Relative distance floor of the memberships' derivatives for ``m > 2``.
_CUSP_FLOOR = 1e-16


def _outer(a, b):
    """``a bᵀ`` over the input axis: (..., I, n) x (..., I, n) -> (..., I, I, n)."""
    return a[..., :, None, :] * b[..., None, :, :]


def _sym(a, b):
    """``a bᵀ + b aᵀ``."""
    product = _outer(a, b)
    return product + np.swapaxes(product, -3, -2)


def _powers(D, gD, H, q, order):
    """``v = D^q`` and its gradient and Hessian, guarded where ``D = 0``."""
    if q == 1.0:
        return (
            D,
            gD,
            (np.broadcast_to(H, gD.shape[:-2] + H.shape[-3:]) if order > 1 else None),
        )
    largest = np.max(np.where(np.isfinite(D), D, 0.0), axis=1, keepdims=True)
    floor = _CUSP_FLOOR * largest if q < 1.0 else 0.0
    safe = np.maximum(D, floor)
    v = D**q  # the value itself exact; the floor only guards the derivatives
    scale = q * np.where(safe > 0.0, safe ** (q - 1.0), 0.0)  # q D^(q-1)
    gv = scale[:, :, None, :] * gD
    if order < 2:
        return v, gv, None
    # q(q-1) D^(q-2) ∇D ∇Dᵀ = q(q-1) D^(q-1) (∇D ∇Dᵀ / D), the bracket bounded.
    ratio = np.where(safe > 0.0, 1.0 / np.where(safe > 0.0, safe, 1.0), 0.0)
    Hv = scale[:, :, None, None, :] * (
        H + (q - 1.0) * _outer(gD, gD) * ratio[:, :, None, None, :]
    )
    return v, gv, Hv


def membership_derivatives(stack, X, order):
    """Type-1 memberships of Eq. (15) and their input derivatives.

    Parameters
    ----------
    stack : ModelStack
    X : ndarray of shape (n_samples, n_inputs)
    order : {0, 1, 2}

    Returns
    -------
    mu : ndarray of shape (n_models, n_rules_max, n_samples)
    grad : ndarray of shape (n_models, n_rules_max, n_inputs, n_samples) or None
    hess : ndarray of shape (n_models, n_rules_max, n_inputs, n_inputs, n_samples)
        or None
    """
    R, L = stack.shape
    n_inputs = stack.n_inputs
    z = (stack.projection @ X.T - stack.offsets).reshape(R, L, n_inputs, -1)
    real = stack.real[:, :, None]
    z = np.where(real[..., None], z, 0.0)
    D = np.where(real, np.einsum("rlin,rlin->rln", z, z) + stack.softening, np.inf)
    # ∇D_l = 2 W_l z_l with the rows of the projection being W_lᵀ.
    gD = 2.0 * np.einsum("rlji,rljn->rlin", stack.factors_t, z)
    H = 2.0 * stack.input_norms[..., None]  # (R, L, I, I, 1)
    q = stack.exponent if np.ndim(stack.exponent) == 0 else None
    if q is None:  # models with different fuzzifiers: one pass per model
        parts = [
            _model_memberships(
                D[r : r + 1],
                gD[r : r + 1],
                H[r : r + 1],
                float(stack.exponent[r, 0, 0]),
                order,
                stack,
                r,
            )
            for r in range(R)
        ]
        return tuple(
            None if parts[0][i] is None else np.concatenate([p[i] for p in parts])
            for i in range(3)
        )
    return _model_memberships(D, gD, H, float(q), order, stack, None)


def _model_memberships(D, gD, H, q, order, stack, r):
    """:func:`membership_derivatives` for models sharing one exponent ``q``."""
    real = stack.real if r is None else stack.real[r : r + 1]
    nearest = np.argmin(D, axis=1)[:, None, :]  # (R, 1, n)
    is_nearest = np.arange(D.shape[1])[None, :, None] == nearest
    Dk = np.take_along_axis(D, nearest, axis=1)
    # Exact ties with the nearest rule (coincident centres at the query) share
    # the membership, as Eq. (5)'s special case does.
    fixed = is_nearest | (real[:, :, None] & (D == 0.0) & (Dk == 0.0))
    free = real[:, :, None] & ~fixed
    Dsafe = np.where(free, D, 1.0)
    v, gv, Hv = _powers(np.where(real[:, :, None], D, 1.0), gD, H, q, order)
    vk = np.take_along_axis(v, nearest, axis=1)
    vl = np.where(free, v, 1.0) if q != 1.0 else Dsafe
    inv = 1.0 / vl
    rho = np.where(fixed, 1.0, np.where(free, vk * inv, 0.0))
    total = rho.sum(axis=1, keepdims=True)
    mu = rho / total
    if order == 0:
        return mu, None, None
    gvk = np.take_along_axis(gv, nearest[:, :, None, :], axis=1)
    mask = free[:, :, None, :]
    gr = -gv * (inv * inv)[:, :, None, :]  # ∇(1/v_l)
    grho = np.where(mask, gvk * inv[:, :, None, :] + vk[:, :, None, :] * gr, 0.0)
    gtotal = grho.sum(axis=1, keepdims=True)
    tot = total[:, :, None, :]
    gmu = (grho - mu[:, :, None, :] * gtotal) / tot
    if order == 1:
        return mu, gmu, None
    Hvk = np.take_along_axis(Hv, nearest[:, :, None, None, :], axis=1)
    inv4 = inv[:, :, None, None, :]
    Hr = -Hv * inv4 * inv4 + 2.0 * _outer(gv, gv) * inv4 * inv4 * inv4
    Hrho = Hvk * inv4 + _sym(gvk, gr) + vk[:, :, None, None, :] * Hr
    Hrho = np.where(mask[:, :, :, None, :], Hrho, 0.0)
    Htotal = Hrho.sum(axis=1, keepdims=True)
    Hmu = (Hrho - _sym(gmu, gtotal) - mu[:, :, None, None, :] * Htotal) / tot[
        :, :, :, None, :
    ]
    return mu, gmu, Hmu


def _expand(a, extra):
    """Insert ``extra`` singleton input axes before the samples of ``a``."""
    return a.reshape(a.shape[:-1] + (1,) * extra + a.shape[-1:])


def bound_derivatives(stack, mu, gmu, Hmu, order):
    """Interval memberships (Eq. (16)) and their derivatives, lower and upper.

    Returns
    -------
    bounds : ndarray of shape (2, n_models, n_rules_max, n_samples)
    gbounds : ndarray of shape (2, n_models, n_rules_max, n_inputs, n_samples) or None
    Hbounds : ndarray of shape (2, n_models, n_rules_max, n_inputs, n_inputs,
        n_samples) or None
    """
    spread = stack.spread  # (R, L, 1)
    if stack.any_pinned:
        pinned = stack.pinned  # (R, L, 1)
        damping = 1.0 - np.sum(mu * pinned, axis=1, keepdims=True)
        np.clip(damping, 0.0, 1.0, out=damping)
        gc = -np.sum(gmu * pinned[..., None], axis=1, keepdims=True) if order else 0.0
        Hc = (
            -np.sum(Hmu * pinned[..., None, None], axis=1, keepdims=True)
            if order > 1
            else 0.0
        )
    else:
        damping, gc, Hc = np.ones((1, 1, 1)), 0.0, 0.0
    sign = np.array([-1.0, 1.0]).reshape(2, 1, 1, 1)
    results = [np.empty((2,) + mu.shape)]
    if order:
        results.append(np.empty((2,) + gmu.shape))
    if order > 1:
        results.append(np.empty((2,) + Hmu.shape))
    for kind, models in stack.kind_groups():
        sl = (slice(None), models)
        m = mu[models]
        c = damping[models] if damping.shape[0] > 1 else damping
        gck = gc[models] if np.ndim(gc) else gc
        Hck = Hc[models] if np.ndim(Hc) else Hc
        if kind == "clip":
            raw = m + sign * c * spread[models]
            inside = (raw > 0.0) & (raw < 1.0)
            bounds = np.clip(raw, 0.0, 1.0)
            floor = LOWER_FLOOR * m
            floored = bounds[0] < floor
            bounds[0] = np.where(floored, floor, bounds[0])
            results[0][sl] = bounds
            active = np.where(inside, 1.0, 0.0)
            active[0] = np.where(floored, LOWER_FLOOR, active[0])
            step = np.where(inside, sign * spread[models], 0.0)
            step[0] = np.where(floored, 0.0, step[0])
            if order:
                results[1][sl] = (
                    _expand(active, 1) * gmu[models] + _expand(step, 1) * gck
                )
            if order > 1:
                results[2][sl] = (
                    _expand(active, 2) * Hmu[models] + _expand(step, 2) * Hck
                )
            continue
        floor = LOWER_FLOOR * (sign < 0)  # (2, 1, 1, 1)
        if order:
            b0, b1, b2 = undamped_bounds(m, spread[models], kind, derivatives=True)
        else:
            b0 = undamped_bounds(m, spread[models], kind)
        # bound = (1 - c) μ + c b_0(μ) (+ the floor LOWER_FLOOR μ of the lower one)
        results[0][sl] = (1.0 - c) * m + c * b0 + floor * m
        if not order:
            continue
        g = gmu[models]
        slope = 1.0 - c + c * b1 + floor  # ∂bound/∂μ
        gap = b0 - m  # ∂bound/∂c
        results[1][sl] = _expand(slope, 1) * g + _expand(gap, 1) * gck
        if order > 1:
            Hm = Hmu[models]
            results[2][sl] = (
                _expand(slope, 2) * Hm
                + _expand(gap, 2) * Hck
                + _expand(b1 - 1.0, 2) * _sym(gck * np.ones_like(g), g)
                + _expand(c * b2, 2) * _outer(g, g)
            )
    return tuple(results) + (None,) * (3 - len(results))


def normalized_derivatives(bounds, gbounds, Hbounds, order):
    """``ω = bound / Σ_l bound`` (the weights of Eq. (18)) and their derivatives."""
    total = bounds.sum(axis=2, keepdims=True)
    w = bounds / total
    if order == 0:
        return w, None, None
    tot = total[..., None, :]
    gtotal = gbounds.sum(axis=2, keepdims=True)
    gw = (gbounds - w[..., None, :] * gtotal) / tot
    if order == 1:
        return w, gw, None
    Htotal = Hbounds.sum(axis=2, keepdims=True)
    Hw = (Hbounds - _sym(gw, gtotal) - w[..., None, None, :] * Htotal) / tot[
        ..., None, :
    ]
    return w, gw, Hw
