"""The one-sample, one-input path of the blend kernel, in the data's units.

A control loop's time step: :class:`LineRow` reproduces every model of a packed
one-input stack (:class:`~t2fmp_sklearn.fuzzy._blend.PackedBlend`) at one scalar
input, with its first and second derivatives, in a few NumPy calls and the quotient
rule on Python floats. NumPy alone, for the evaluator of exported models.
"""

import math

import numpy as np

from .._fuzzy_math import fast_power


class LineRow:
    """The one-sample path of one input, in the units of the data.

    For a control loop: ``D_l = (α_l x - α_l c_l)² + δ_l`` with the centre and the
    whitening of every rule stated in the data's units, and the gains' local models
    ``c_0 + c_1 z`` on ``z = (x - m) / σ`` restated as ``(c_0 - c_1 m / σ) + (c_1 /
    σ) x``, so that neither the standardisation nor the chain rule costs a step;
    the ratios are ``(1 / D)^q`` (a factor per sample cancels), and the quotient
    rule runs on Python floats, a few per model. Where a ratio underflows (an input
    astronomically far from the rules) the result is not finite and the caller
    takes the block path, whose ratios are relative to the nearest rule.

    Parameters
    ----------
    pack : PackedBlend
        Of a one-input stack whose every model is packed.
    input_units : tuple (mean, scale) or None
    """

    def __init__(self, pack, input_units):
        mean, scale = (
            (0.0, 1.0)
            if input_units is None
            else (float(input_units[0][0]), float(input_units[1][0]))
        )
        R, L = pack.shape
        factor = pack.projection[:, 0]  # whitening of z
        real = pack.real.ravel()
        centers = pack.offsets[:, 0] / np.where(real, factor, 1.0) * scale + mean
        self.alpha = alpha = factor / scale
        self.shift = np.where(real, alpha * centers, 0.0)
        self.softening = pack.softening.ravel()
        self.R = R
        # Within this distance of the inputs' mean no step overflows (|z| < 1e100).
        self.mean, self.reach = mean, 1e100 * scale
        self.exponent = q = pack.exponent
        # [ρ, ρ', ρ''] = ρ [1, -2q v, 4(q² + q) v² - 2q α² / D], v = α e / D: the
        # products [ρ, ρ v, ρ v², ρ / D] side by side, the constants and α² folded
        # into block diagonals of the gains (one product per order).
        gains = pack.gains.reshape(R, 2, 3, L)  # (model, bound, [c_0, c_1, g], rule)
        data = gains.copy()
        data[:, :, 0] -= gains[:, :, 1] * (mean / scale)
        data[:, :, 1] = gains[:, :, 1] / scale
        block = np.zeros((3, 2, R, R, L))
        for r in range(R):
            block[:, :, r, r] = data[r].transpose(1, 0, 2)
        self.gains = gains = block.reshape(3 * 2 * R, R * L)
        zero = np.zeros_like(gains)
        first = -2.0 * q * gains
        self.gains_by_order = {
            1: np.block([[gains, zero], [zero, first]]),
            2: np.block(
                [
                    [gains, zero, zero, zero],
                    [zero, first, zero, zero],
                    [zero, zero, 4.0 * (q * q + q) * gains, first * alpha * alpha],
                ]
            ),
        }

    def evaluate(self, x, order):
        """``[y, dy, d2y]`` at the scalar input ``x``, shapes (1, R), (1, R, 1),
        (1, R, 1, 1); None where they are not all finite (a ratio underflowed, or
        the input is astronomically far)."""
        if not abs(x - self.mean) <= self.reach:
            return None
        e = self.alpha * x
        e -= self.shift  # α (x - c)
        D = e * e
        D += self.softening
        inverse = 1.0 / D
        q = self.exponent
        ratios = inverse if q == 1.0 else fast_power(inverse, q)
        try:
            return self._evaluate(x, order, e, inverse, ratios)
        except ZeroDivisionError:  # every ratio of a model underflowed
            return None

    def _evaluate(self, x, order, e, inverse, ratios):
        """:meth:`evaluate` from the whitened offsets, ``1 / D`` and the ratios."""
        if order == 0:
            return _row_values((self.gains @ ratios).tolist(), x, self.R)
        v = self.alpha * e
        v *= inverse  # ∂D/∂x / (2 D)
        rv = ratios * v
        if order == 1:
            terms = np.concatenate((ratios, rv))
        else:
            terms = np.concatenate((ratios, rv, rv * v, ratios * inverse))
        rows = (self.gains_by_order[order] @ terms).tolist()
        return _row_quotients(rows, x, self.R, order)


def _row_values(values, x, R):
    """``[y]`` of one sample from the rows ``[A_0; A_1; W]`` (bound, model)."""
    n = 2 * R
    y = [(values[j] + values[n + j] * x) / values[2 * n + j] for j in range(n)]
    y = [y[r] + y[R + r] for r in range(R)]
    if not math.isfinite(sum(y)):
        return None
    return [np.array([y])]


def _row_quotients(rows, x, R, order):
    """The quotient rule of one sample, in Python floats (a few per model).

    ``rows`` holds the rows ``[A_0; A_1; W]`` (each of 2 R, bound-major) of the
    ratios, then of their first and (``order`` 2) second derivatives. None where
    the result is not finite.
    """
    n = 2 * R
    ys, ds, hs = [0.0] * R, [0.0] * R, [0.0] * R
    for j in range(n):
        a1, w = rows[n + j], rows[2 * n + j]
        y = (rows[j] + a1 * x) / w
        da1, dw = rows[4 * n + j], rows[5 * n + j]
        dy = (rows[3 * n + j] + da1 * x + a1 - y * dw) / w
        r = j if j < R else j - R  # the two bounds of Eq. (18), summed per model
        ys[r] += y
        ds[r] += dy
        if order > 1:
            hn = rows[6 * n + j] + rows[7 * n + j] * x + 2.0 * da1
            hs[r] += (hn - 2.0 * dy * dw - y * rows[8 * n + j]) / w
    if not math.isfinite(sum(ys) + sum(ds) + sum(hs)):
        return None
    if order == 1:
        table = np.array([ys, ds])
        return [table[:1], table[1:, :, None]]
    table = np.array([ys, ds, hs])
    return [table[:1], table[1:2, :, None], table[2:, :, None, None]]
