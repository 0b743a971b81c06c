"""Interval memberships ``[lo μ, up μ]`` of the type-2 fuzzy model, Eqs. (9) and (16).

A type-1 membership ``μ`` and a spread ``Δμ`` give an interval that brackets ``μ``.
Eq. (9) of the paper clips ``μ ∓ Δμ`` to [0, 1]; every clip is a kink of the
membership as a function of the input, so the reproduced trajectory has velocity
jumps wherever a membership crosses ``Δμ`` or ``1 - Δμ``. The constructions here
(``interval``):

``"proportional"`` (default)
    ``lo μ = (1 - Δμ) μ`` and ``up μ = μ + Δμ (1 - μ)``: the chords of the clipped
    functions of Eq. (9) between ``μ = 0`` and ``μ = 1``. The bounds need no clip,
    equal those of Eq. (9) where the clip does not bind at the far end
    (``up μ = Δμ`` where ``μ = 0``, ``lo μ = 1 - Δμ`` where ``μ = 1``), have width
    ``Δμ`` everywhere, and are as smooth as ``μ`` itself (C∞ for ``m = 2``).
``"smooth-clip"``
    Eq. (9) with the clips replaced by a C² smooth maximum: ``lo μ = S(μ - Δμ)``,
    ``up μ = 1 - S(1 - μ - Δμ)``, where ``S`` equals ``max(0, x)`` outside
    ``|x| < ε``, ``ε = Δμ / 2``, and is a convex quartic inside. Equal to Eq. (9)
    away from the clip points; C² but not C³ there.
``"clip"``
    Eq. (9) as printed: continuous, with kinks (velocity jumps).

Near a pinned rule (a via-point of trajectory modulation, EQUATIONS.md 11.1) the
interval shrinks onto ``μ`` by a damping factor ``c(s) = 1 - Σ_pinned μ(s)``: for the
smooth constructions ``lo = μ - c (μ - lo_0)`` and ``up = μ + c (up_0 - μ)`` (a convex
combination of ``μ`` and the undamped bounds ``lo_0``, ``up_0``, so the bracket
holds); for ``"clip"`` the spread itself is damped, ``max(0, μ - c Δμ)``.

Each construction is written as its undamped bounds ``b_0(μ) = [lo_0, up_0]``
together with ``∂b_0/∂μ`` and ``∂²b_0/∂μ²``, and the damped bounds as the convex
combination ``(1 - c) μ + c b_0`` (no cancellation where the bounds are tiny), so that
the derivatives of the reproduction with respect to the input
(:mod:`~t2fmp_sklearn.fuzzy._derivatives`) follow by the chain rule.
"""

import numpy as np

#: The interval constructions, the default first.
INTERVALS = ("proportional", "smooth-clip", "clip")

#: Half-width of the smoothed region of ``"smooth-clip"`` relative to ``Δμ``.
SMOOTH_CLIP_WIDTH = 0.5

#: Floor of the lower memberships relative to the type-1 ones: keeps the lower term
#: of Eq. (18) defined where every lower membership vanishes (it tends to the
#: type-1 blend there).
LOWER_FLOOR = 1e-12


def smooth_max0(x, width):
    """A C² convex smooth ``max(0, x)`` and its first two derivatives in ``x``.

    ``S(x) = 0`` for ``x <= -ε``, ``x`` for ``x >= ε``, and
    ``ε σ((x/ε + 1)/2)`` in between with ``σ(t) = 2t³ - t⁴`` (so that ``S'`` is the
    cubic smoothstep ``3t² - 2t³``, ``S''`` vanishes at both ends). ``S(x) >= max(0,
    x)`` and ``S(x) <= max(0, x) + 3ε/16`` (the gap at ``x = 0``).

    Parameters
    ----------
    x : ndarray
    width : ndarray broadcastable to ``x``
        ``ε``, non-negative (0 gives ``max(0, x)``).

    Returns
    -------
    value, first, second : ndarray of the shape of ``x``
    """
    safe = np.where(width > 0.0, width, 1.0)
    t = np.clip((x / safe + 1.0) * 0.5, 0.0, 1.0)
    t = np.where(width > 0.0, t, (x > 0.0).astype(float))
    t2 = t * t
    inner = safe * t2 * t * (2.0 - t)
    value = np.where((width > 0.0) & (x < width), inner, np.maximum(x, 0.0))
    first = t2 * (3.0 - 2.0 * t)
    second = np.where(width > 0.0, 3.0 * t * (1.0 - t) / safe, 0.0)
    return value, first, second


def undamped_bounds(memberships, spread, kind, derivatives=False):
    """Undamped bounds ``b_0 = [lo_0(μ), up_0(μ)]`` of a smooth construction.

    Parameters
    ----------
    memberships : ndarray
        Type-1 memberships ``μ``.
    spread : ndarray broadcastable to ``memberships``
        ``Δμ``.
    kind : {"proportional", "smooth-clip"}
    derivatives : bool, default=False
        Also return ``∂b_0/∂μ`` and ``∂²b_0/∂μ²``.

    Returns
    -------
    bounds : ndarray of shape (2,) + memberships.shape
        ``[lo_0, up_0]`` with ``0 <= lo_0 <= μ <= up_0 <= 1``.
    d_bounds, d2_bounds : ndarray of the same shape, only if ``derivatives``
    """
    mu = memberships
    if kind == "proportional":
        # up = μ + Δμ (1 - μ) as lo + Δμ, the rounding of ModelStack's fast path.
        lower = (1.0 - spread) * mu
        bounds = np.stack(np.broadcast_arrays(lower, lower + spread))
        if not derivatives:
            return bounds
        first = np.stack(
            np.broadcast_arrays(1.0 - spread + 0.0 * mu, 1.0 - spread + 0.0 * mu)
        )
        return bounds, first, np.zeros_like(bounds)
    if kind != "smooth-clip":
        raise ValueError(f"Unknown smooth interval construction {kind!r}.")
    width = SMOOTH_CLIP_WIDTH * spread
    low, low_1, low_2 = smooth_max0(mu - spread, width)
    high, high_1, high_2 = smooth_max0(1.0 - mu - spread, width)
    bounds = np.stack([low, 1.0 - high])
    if not derivatives:
        return bounds
    return bounds, np.stack([low_1, high_1]), np.stack([low_2, -high_2])


def interval_memberships(memberships, spread, damping=None, kind="clip"):
    """Interval memberships ``[lo μ, up μ]`` of one construction, Eqs. (9) and (16).

    Parameters
    ----------
    memberships : ndarray of shape (n_rules, n_samples)
        Type-1 memberships, rule-major.
    spread : ndarray of shape (n_rules,)
        ``Δμ_l``.
    damping : ndarray of shape (n_samples,) or (n_rules, n_samples), default=None
        The factor ``c`` in [0, 1] that shrinks the interval onto ``μ`` (1 = no
        damping). A modulated model passes ``1 - Σ_{pinned} μ_l``: the intervals
        vanish where a pinned rule is crisp, so that the output there is exactly
        the pinned rule's, and grow back smoothly with the membership.
    kind : {"clip", "proportional", "smooth-clip"}, default="clip"
        The construction (module docstring); ``"clip"`` is Eq. (9) as printed,
        ``max(0, μ - c Δμ)`` and ``min(1, μ + c Δμ)``.

    Returns
    -------
    lower, upper : ndarray of shape (n_rules, n_samples)
        ``0 <= lower <= memberships <= upper <= 1``.
    """
    spread = spread[:, None]
    if kind == "clip":
        width = spread if damping is None else spread * damping
        return np.maximum(memberships - width, 0.0), np.minimum(
            memberships + width, 1.0
        )
    bounds = undamped_bounds(memberships, spread, kind)
    if damping is not None:
        bounds = (1.0 - damping) * memberships + damping * bounds
    return bounds[0], bounds[1]
