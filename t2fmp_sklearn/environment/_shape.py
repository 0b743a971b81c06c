"""Step D of FMPEC (Eqs. (38)-(39) of the paper): the shape-keeping scale.

The regulated trajectory is the original one scaled about the anchor ``p_s`` by the
``ω`` that takes its point nearest the middle of the colliding segment to where the
regulation (Step C) moved it. The scaled trajectory is itself a T2FMP
(:func:`_scaled_regressor`), so that it can be queried at any input.
"""

import numpy as np

from ._planes import _DEGENERATE

#: Smallest scale ``ω`` of Eq. (38) (its constraint ``ω > 0``).
_MIN_SCALE = 1e-3


def _shape_scale(trajectory, regulated, anchor, first, last):
    """``ω`` of Eq. (38) in closed form.

    ``ω = argmin_{ω>0} ‖ω u - v‖ = max(ω_min, uᵀv / uᵀu)`` with ``u = ξ(c) - p_s``,
    ``v = ξ_new(d) - p_s``, where ``ξ(c)`` and ``ξ_new(d)`` are the points of the two
    trajectories nearest to ``p_m = (ξ(a) + ξ(b)) / 2``. When ``ξ(c)`` is ``p_s``
    itself (a closed trajectory whose colliding segment straddles its start), the
    same least squares over the whole segment ``[a, b]`` is used instead.

    Parameters
    ----------
    trajectory, regulated : ndarray of shape (n_points, n_outputs)
        ``ξ`` (before Step C) and ``ξ_new`` (after it).
    anchor : ndarray of shape (n_outputs,)
        ``p_s``.
    first, last : int
        ``a`` and ``b``.

    Returns
    -------
    scale : float
    """
    middle = 0.5 * (trajectory[first] + trajectory[last])
    c = np.argmin(np.sum((trajectory - middle) ** 2, axis=1))
    d = np.argmin(np.sum((regulated - middle) ** 2, axis=1))
    u = trajectory[c] - anchor
    v = regulated[d] - anchor
    extent = np.ptp(trajectory, axis=0).max()
    if u @ u <= (_DEGENERATE * extent) ** 2:
        u = trajectory[first : last + 1] - anchor
        v = regulated[first : last + 1] - anchor
    denominator = float(np.sum(u * u))
    if denominator <= 0.0:
        return 1.0
    return max(_MIN_SCALE, float(np.sum(u * v)) / denominator)


def _scaled_model(model, scale, anchor):
    """The fuzzy model of ``scale (ξ - anchor) + anchor``: Eq. (39) as a model.

    The output of Eq. (18) is a convex combination of the local outputs, so scaling
    every local model (``a' = ω a``, the intercept shifted by ``(1 - ω) p_s``)
    scales the output at every input. The clusters move with the output (centre,
    covariance, norm matrix), so that the memberships of scaled data are those of
    the original data; the input memberships (Eq. (15)) do not change.

    Parameters
    ----------
    model : Type2FuzzyModel
    scale : float
        ``ω > 0``.
    anchor : float
        The coordinate of ``p_s`` along this output.

    Returns
    -------
    scaled : Type2FuzzyModel
    """
    n_dims = model.centers.shape[1]
    stretch = np.ones(n_dims)
    stretch[-1] = scale
    centers = model.centers.copy()
    centers[:, -1] = scale * centers[:, -1] + (1.0 - scale) * anchor
    shift = np.zeros(model.lower_coef.shape[1])
    shift[0] = (1.0 - scale) * anchor
    return model._replace(
        centers=centers,
        covariances=model.covariances * np.outer(stretch, stretch),
        # det(F')^(1/d) F'^-1 with F' = D F D, D = diag(1, ..., 1, ω).
        norm_matrices=model.norm_matrices
        * (scale ** (2.0 / n_dims) / np.outer(stretch, stretch)),
        lower_coef=scale * model.lower_coef + shift,
        upper_coef=scale * model.upper_coef + shift,
    )


def _scaled_regressor(regressor, scale, anchor):
    """A fitted T2FMP like ``regressor`` whose trajectory is scaled about ``anchor``."""
    rules = regressor.rules_
    scaled = [_scaled_model(model, scale, anchor[r]) for r, model in enumerate(rules)]
    return regressor.with_rules(rules.with_models(scaled))
