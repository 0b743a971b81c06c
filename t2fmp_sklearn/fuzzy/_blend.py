"""The blend kernel: the reproduction of Eqs. (15)-(18) and its input derivatives.

Every output of a rule set, and its velocity and acceleration, is computed here,
in one pass over samples × rules: :func:`blend`. Two paths:

**Packed** (models with proportional intervals, no pinned rule, one fuzzifier and
softened, positive distances: the identification's defaults). The bounds of
Eq. (16) are affine in the memberships, so each bound of Eq. (18) is a ratio of two
sums over the rules, ``y_b = N_b / W_b`` with ``N_b = Σ_l ρ_l (c_bl0 + c_bl · s)``
and ``W_b = Σ_l ρ_l g_bl`` (the gains of :class:`PackedBlend`, the ½ of Eq. (18)
and the offsets of the upper bound folded in), on the unnormalised ratios of
Eq. (5), ``ρ_l = (D_min / D_l)^q``. A per-sample factor common to the rules of a
model cancels from the ratio, and so does its derivative: with ``∇ρ_l = -q ρ_l
∇D_l / D_l`` and ``∇²ρ_l = ρ_l ((q² + q) ∇D_l ∇D_lᵀ / D_l² - q ∇²D_l / D_l)``
(``D_min`` held constant), the values, gradients and Hessians of ``N_b`` and
``W_b`` are one matrix product of the gains with ``[ρ, ∇ρ, ∇²ρ]``, and the quotient
rule gives ``y``, ``∇y`` and ``∇²y``. One sample at a time (a control loop) the
products of all models are one block-diagonal product; with one input the
distances are taken on ``(s - c)² + δ / a²`` (the whitening factor ``a^(-2q)``
folded into the gains).

**Staged** (every other model: the printed clips of Eq. (9), the smooth clip,
damped intervals near pinned via-point rules, fuzzifiers that differ between
models): memberships, interval bounds and their normalisation, each with its
derivatives (:mod:`~t2fmp_sklearn.fuzzy._derivatives`), then the type reduction.

Both give the interval weights of Eq. (18) too (:func:`interval_weights`), which
the identification, the modulation and the regulation build their least squares
on. NumPy alone, for the evaluator of exported models.
"""


import numpy as np

from .._fuzzy_math import fast_power, membership_ratios, normalize_memberships
from ._derivatives import (
    bound_derivatives,
    membership_derivatives,
    normalized_derivatives,
)
from ._intervals import LOWER_FLOOR

#: The constant regressor appended to a sample.
_ONE = np.ones(1)
_ONE.setflags(write=False)

#: Largest block-diagonal one-sample gains, in elements.
_ROW_LIMIT = 1 << 14


#: The arrays of a :class:`PackedBlend` that depend on the antecedents alone.
_PACKED_ANTECEDENTS = (
    "models",
    "n_inputs",
    "shape",
    "exponent",
    "real",
    "projection",
    "offsets",
    "softening",
    "factors_t",
    "input_norms",
)


class PackedBlend:
    """The packed arrays of the affine models of a :class:`ModelStack`.

    Parameters
    ----------
    stack : ModelStack
        Its ``packed`` models are reproduced here.
    antecedents : PackedBlend, default=None
        The pack of a stack whose models have the same antecedents (differing in
        their coefficients only): its arrays are shared, only the gains formed.

    Attributes
    ----------
    models : ndarray of int
        The stack's models reproduced by this pack.
    shape : tuple of int
        ``(len(models), n_rules_max)``.
    gains : ndarray of shape (len(models), 2 * (n_inputs + 2), n_rules_max)
        Rows ``[½ a g; g]`` per bound of every model (zero for padding rules):
        ``N_b`` and ``W_b`` are their product with the ratios.
    """

    def __init__(self, stack, antecedents=None):
        if antecedents is not None:
            for name in _PACKED_ANTECEDENTS:
                setattr(self, name, getattr(antecedents, name))
        else:
            self._pack_antecedents(stack)
        self.gains = _affine_gains(stack, self.models)
        self._row = self._line = None
        self._row_ready = self._line_ready = False
        if antecedents is not None and antecedents.line_formed():
            # The one-input path: the antecedents' centres, softening and
            # whitening factors, the new gains.
            centers, softening, _, rule_scale = antecedents.line()
            scaled = self.gains * rule_scale[:, None, :, 0]
            self._line = centers, softening, scaled, rule_scale
            self._line_ready = True

    def _pack_antecedents(self, stack):
        """The arrays of :data:`_PACKED_ANTECEDENTS`, from the stack's."""
        models = stack.packed
        self.models = models
        self.n_inputs = n_inputs = stack.n_inputs
        self.shape = (models.size, stack.shape[1])
        self.exponent = stack.packed_exponent
        real = stack.real[models]
        self.real = real
        L = stack.shape[1]
        rows = (models[:, None] * L + np.arange(L)).ravel()
        whitened_rows = (rows[:, None] * n_inputs + np.arange(n_inputs)).ravel()
        self.projection = stack.projection[whitened_rows]
        # Padding rules: no offset, an infinite softening (zero ratios, zero
        # derivatives; no infinity enters a product).
        self.offsets = np.where(
            np.isfinite(stack.offsets[whitened_rows]), stack.offsets[whitened_rows], 0.0
        )
        self.softening = np.where(real, stack.softening[models][:, :, 0], np.inf)
        self.factors_t = np.where(real[:, :, None, None], stack.factors_t[models], 0.0)
        self.input_norms = stack.input_norms[models]

    def line_formed(self):
        """Whether the one-input path's arrays are formed (and apply)."""
        return self._line_ready and self._line is not None

    def with_gains(self, stack):
        """This pack for ``stack``, whose models differ from this pack's in their
        coefficients only: the antecedents' arrays shared, the gains new (and the
        one-input path's, if this pack has formed it)."""
        return PackedBlend(stack, antecedents=self)

    def row(self):
        """Arrays of the one-sample path, packed on first use (None if too big)."""
        if not self._row_ready:
            self._row = _pack_row(self)
            self._row_ready = True
        return self._row

    def line(self):
        """Arrays of the one-input path, packed on first use (None if not one)."""
        if not self._line_ready:
            self._line = _pack_line(self)
            self._line_ready = True
        return self._line


def _affine_gains(stack, models):
    """The gains of the affine bounds of Eq. (16), per bound of the given models.

    Undamped proportional bounds are ``g̲ μ`` with ``g̲ = 1 - Δμ + LOWER_FLOOR`` and
    ``ḡ μ + Δμ`` with ``ḡ = 1 - Δμ``. Since a model's memberships sum to one, the
    constant ``Δμ`` is its product with the memberships too, so it is added to every
    rule's gain and the bounds are linear in the memberships; each bound of Eq. (18)
    being a ratio of two such sums, the unnormalised ratios of Eq. (5) serve as
    well as the memberships.
    """
    spread = stack.spread[models, :, 0]  # (n_models, n_rules_max)
    coef_t = stack.coef_t[:, models]
    gains = np.stack([1.0 - spread + LOWER_FLOOR, 1.0 - spread])  # (2, R, L)
    rows = np.concatenate(
        [0.5 * coef_t * gains[:, :, None], gains[:, :, None]], axis=2
    )  # (2, R, p + 1, L)
    offsets = np.zeros(rows.shape[:3])
    offsets[1, :, :-1] = 0.5 * np.einsum("rpl,rl->rp", coef_t[1], spread)
    offsets[1, :, -1] = spread.sum(axis=1)
    n_models = models.size
    gains = rows.transpose(1, 0, 2, 3).reshape(n_models, -1, stack.shape[1])
    gains += offsets.transpose(1, 0, 2).reshape(n_models, -1, 1)
    # Padding rules have zero ratios; zero gains keep them so.
    gains *= stack.real[models][:, None, :]
    return gains


def _pack_row(pack):
    """Flat arrays of the one-sample path, or None where it does not apply.

    The whitening and the centring of every rule of every model in one product
    with ``[x; 1]``; the gains of every model in one block-diagonal matrix whose
    rows are ordered (term, bound, model). Only where small enough that the
    block-diagonal zeros cost nothing.
    """
    n_models, n_rules = pack.shape
    n_terms = pack.n_inputs + 2
    if n_terms * 2 * n_models**2 * n_rules > _ROW_LIMIT:
        return None
    blend = pack.gains.reshape(n_models, 2, n_terms, n_rules)
    block = np.zeros((n_terms, 2, n_models, n_models, n_rules))
    for r in range(n_models):
        block[:, :, r, r] = blend[r].transpose(1, 0, 2)
    return (
        np.column_stack([pack.projection, -pack.offsets]),
        pack.softening.ravel(),
        block.reshape(n_terms * 2 * n_models, n_models * n_rules),
    )


def _pack_line(pack):
    """Arrays of the one-input path, or None where it does not apply.

    With one input the softened distance of Eq. (15) is ``D = a² (s - c)² + δ``,
    and the ratios of Eq. (5) may be taken on ``D / a² = (s - c)² + δ / a²``: they
    differ from those of ``D`` by ``a^(-2q)`` per rule (folded into the gains) and a
    factor per sample (which cancels). ``s - c`` is formed from ``s``, not from the
    whitened ``a s``.
    """
    if pack.n_inputs != 1:
        return None
    real = pack.real.ravel()
    factor = np.where(real, pack.projection[:, 0], 1.0)
    if np.any(factor <= 0.0):
        return None
    squares = factor * factor
    centers = np.where(real, pack.offsets[:, 0] / factor, 0.0)
    rule_scale = squares.reshape(pack.shape) ** -pack.exponent
    scaled = pack.gains * rule_scale[:, None, :]
    softening = pack.softening.ravel() / squares
    return centers[:, None], softening[:, None], scaled, rule_scale[:, :, None]


#: Smallest weight sum ``W`` of the unnormalised one-input path trusted: below it
#: (an input so far from every rule that ``(1 / D)^q`` nears underflow) the ratios
#: relative to the nearest rule are taken instead.
_SAFE_TOTAL = 1e-200


def _line_distances(pack, s):
    """``(s - c)² + δ / a²`` (one input), shape (n_models, n_rules_max, n)."""
    centers, softening, _, _ = pack.line()
    D = np.subtract(s, centers)  # (R L, n)
    np.multiply(D, D, out=D)
    D += softening
    return D.reshape(*pack.shape, s.size)


def _line_ratios(pack, s):
    """The ratios of Eq. (5) on ``(s - c)² + δ / a²`` (one input), shape
    (n_models, n_rules_max, n), formed in place in one array."""
    D = _line_distances(pack, s)
    return membership_ratios(D, pack.exponent, positive=True, overwrite=True)


def _line_values(pack, s):
    """The reproduction ``y`` (n, n_models) of the one-input path: each bound's
    sums ``Σ ρ g [c_0, c_1, 1]`` in one product, then ``Σ_b (N_0 + N_1 s) / W``.

    The ratios are taken as ``(1 / D)^q``, without the nearest rule's ``D_min^q``
    (a factor per sample, which cancels): two passes over samples × rules fewer.
    Where that leaves a sum too small to trust, the ratios of Eq. (5) are used.
    """
    gains = pack.line()[2]
    weights = _line_distances(pack, s)
    np.reciprocal(weights, out=weights)
    if pack.exponent != 1.0:
        weights = fast_power(weights, pack.exponent)
    sums = np.matmul(gains, weights)  # (R, 2 (p + 1), n)
    if not np.all(sums[:, 2::3] >= _SAFE_TOTAL):
        sums = np.matmul(gains, _line_ratios(pack, s))
    sums = sums.reshape(pack.shape[0], 2, 3, s.size)
    values = sums[:, :, 1] * s
    values += sums[:, :, 0]
    values /= sums[:, :, 2]
    return values.sum(axis=1).T


def _line_terms(pack, s, order, normalised=False):
    """Ratios and their derivatives on ``(s - c)² + δ / a²`` (one input), for
    ``order`` 1 or 2 (the values alone: :func:`_line_values`).

    Every pass but the first works in place: on long inputs the passes over
    samples × rules, not the arithmetic, set the cost. The ratios are ``(1 /
    D)^q`` (a factor per sample cancels from every quotient, as in
    :func:`_line_values`) unless ``normalised``: then those of Eq. (5), relative
    to the nearest rule.

    Returns
    -------
    terms : ndarray of shape (n_models, n_rules_max, order + 1, n)
        ``ρ``, ``∂ρ/∂s``, ``∂²ρ/∂s²``; the gains of the one-input path.
    gains : ndarray
    """
    centers, softening, gains, _ = pack.line()
    shape = (*pack.shape, s.size)
    q = pack.exponent
    d = np.subtract(s, centers)
    D = d * d
    D += softening
    D = D.reshape(shape)
    terms = np.empty(shape[:2] + (order + 1,) + shape[2:])
    ratios = terms[:, :, 0]
    if normalised:
        ratios[...] = membership_ratios(D, q, positive=True)
    else:
        np.divide(1.0, D, out=ratios)
        if q != 1.0:
            ratios[...] = fast_power(ratios, q)
    u = d.reshape(shape)
    u /= D  # ∂D/∂s / (2 D)
    first = terms[:, :, 1]
    np.multiply(ratios, u, out=first)
    first *= -2.0 * q
    if order > 1:
        second = terms[:, :, 2]
        np.multiply(u, u, out=second)
        second *= 4.0 * (q * q + q)
        np.divide(2.0 * q, D, out=D)
        second -= D
        second *= ratios
    return terms, gains


def _line_quotients(sums, s, order):
    """``y``, ``dy/ds``, ``d²y/ds²`` of the one-input path by the quotient rule.

    Parameters
    ----------
    sums : ndarray of shape (n_models, 2, 3, order + 1, n)
        Per model and bound, ``Σ ρ g c_0``, ``Σ ρ g c_1`` and ``W = Σ ρ g``, each
        with its derivatives in ``s`` (the gains' product with :func:`_line_terms`).
    s : ndarray of shape (n,)
    order : {0, 1, 2}
    """
    A0, A1, W = sums[:, :, 0], sums[:, :, 1], sums[:, :, 2]
    N = A1 * s  # (R, 2, K, n): every derivative of Σ ρ g (c_0 + c_1 s), less c_1
    N += A0
    y_b = N[:, :, 0] / W[:, :, 0]
    result = [y_b.sum(axis=1).T]
    if order == 0:
        return result
    inverse = 1.0 / W[:, :, 0]
    dy_b = N[:, :, 1] + A1[:, :, 0]
    dy_b -= y_b * W[:, :, 1]
    dy_b *= inverse
    result.append(dy_b.sum(axis=1).T[:, :, None])
    if order == 1:
        return result
    d2y_b = N[:, :, 2]
    d2y_b += 2.0 * A1[:, :, 1]
    d2y_b -= 2.0 * dy_b * W[:, :, 1]
    d2y_b -= y_b * W[:, :, 2]
    d2y_b *= inverse
    result.append(d2y_b.sum(axis=1).T[:, :, None, None])
    return result


def _general_terms(pack, X, order):
    """Ratios and their derivatives in the whitened coordinates (any inputs).

    Returns
    -------
    terms : ndarray of shape (n_models, n_rules_max, 1 + I + I², n)
        ``ρ``, then ``∇ρ`` (``I`` components), then ``∇²ρ`` (``I²``, row-major), up
        to ``order``.
    """
    R, L = pack.shape
    n_inputs = pack.n_inputs
    z = pack.projection @ X.T
    z -= pack.offsets
    z = z.reshape(R, L, n_inputs, -1)
    D = np.einsum("rlin,rlin->rln", z, z)
    D += pack.softening[:, :, None]
    ratios = membership_ratios(D, pack.exponent, positive=True)
    if order == 0:
        return ratios[:, :, None, :]
    q = pack.exponent
    u = np.einsum("rlji,rljn->rlin", pack.factors_t, z) / D[:, :, None, :]
    size = 1 + n_inputs + (n_inputs * n_inputs if order > 1 else 0)
    terms = np.empty((R, L, size, X.shape[0]))
    terms[:, :, 0] = ratios
    terms[:, :, 1 : 1 + n_inputs] = (-2.0 * q) * ratios[:, :, None] * u
    if order > 1:
        outer = u[:, :, :, None, :] * u[:, :, None, :, :]  # (R, L, I, I, n)
        hess = (4.0 * (q * q + q)) * outer
        hess -= (2.0 * q) * pack.input_norms[..., None] / D[:, :, None, None, :]
        hess *= ratios[:, :, None, None, :]
        terms[:, :, 1 + n_inputs :] = hess.reshape(R, L, n_inputs * n_inputs, -1)
    return terms


def _quotients(T, X, order):
    """``y``, ``∇y``, ``∇²y`` of the packed blend from the gains' products.

    Parameters
    ----------
    T : ndarray of shape (p + 1, 2, n_models, 1 + I + I², n)
        Terms (intercept, slopes, total) by bound and model, with their
        derivatives: the product of the gains with :func:`_general_terms`.
    X : ndarray of shape (n, n_inputs)
    order : {0, 1, 2}

    Returns
    -------
    derivatives : list of ndarray
        ``y`` (n, n_models), ``dy`` (n, n_models, I), ``d2y`` (n, n_models, I, I).
    """
    n_inputs = X.shape[1]
    A0, slopes, W = T[0], T[1:-1], T[-1]  # (2, R, K, n), (I, 2, R, K, n), (2, R, K, n)
    s = X.T  # (I, n)
    if n_inputs == 1:
        N = A0 + slopes[0] * s[0]  # every derivative of Σ ρ (c_0 + c_1 s), less c_1
    else:
        N = A0 + np.einsum("ibrkn,in->brkn", slopes, s)
    total = W[:, :, 0]
    y_b = N[:, :, 0] / total
    result = [y_b.sum(axis=0).T]
    if order == 0:
        return result
    first = slice(1, 1 + n_inputs)
    # ∂_j N = ∂_j A0 + Σ_i ∂_j A_i s_i + A_j.
    dN = N[:, :, first] + np.moveaxis(slopes[:, :, :, 0], 0, 2)
    dW = W[:, :, first]
    dy_b = (dN - y_b[:, :, None] * dW) / total[:, :, None]
    result.append(dy_b.sum(axis=0).transpose(2, 0, 1))
    if order == 1:
        return result
    shape = dy_b.shape[:3] + (n_inputs,) + dy_b.shape[3:]
    HN = N[:, :, 1 + n_inputs :].reshape(shape)
    cross = np.moveaxis(slopes[:, :, :, first], 0, 2)  # ∂_k A_j: (2, R, j, k, n)
    HN = HN + cross + cross.swapaxes(2, 3)
    HW = W[:, :, 1 + n_inputs :].reshape(shape)
    outer = dy_b[:, :, :, None] * dW[:, :, None, :]
    H_b = HN - outer - outer.swapaxes(2, 3) - y_b[:, :, None, None] * HW
    H_b /= total[:, :, None, None]
    result.append(H_b.sum(axis=0).transpose(3, 0, 1, 2))
    return result


def _packed_block(pack, X, order, ratios=True):
    """The packed path on one block of samples: ``[y, dy, d2y]`` and the ratios
    (None unless ``ratios``)."""
    n_models = pack.shape[0]
    n_inputs = X.shape[1]
    line = pack.line()
    if line is not None and order == 0:
        # The values the same way whatever else is asked (a model reproduces
        # alike in every stack); the ratios of the memberships apart.
        values = [_line_values(pack, X[:, 0])]
        if not ratios:
            return values, None
        return values, _line_ratios(pack, X[:, 0]) * line[3]
    if line is not None:
        terms, gains = _line_terms(pack, X[:, 0], order)
    else:
        terms, gains = _general_terms(pack, X, order), pack.gains
    size = terms.shape[2]
    products = np.matmul(gains, terms.reshape(n_models, terms.shape[1], -1))
    if line is not None:
        sums = products.reshape(n_models, 2, 3, size, -1)
        if not np.all(sums[:, :, 2, 0] >= _SAFE_TOTAL):  # near underflow
            terms, _ = _line_terms(pack, X[:, 0], order, normalised=True)
            products = np.matmul(gains, terms.reshape(n_models, terms.shape[1], -1))
            sums = products.reshape(n_models, 2, 3, size, -1)
        derivatives = _line_quotients(sums, X[:, 0], order)
        if not ratios:
            return derivatives, None
        return derivatives, terms[:, :, 0] * line[3]
    T = products.reshape(n_models, 2, n_inputs + 2, size, -1).transpose(2, 1, 0, 3, 4)
    if not ratios:
        return _quotients(T, X, order), None
    # The ratios of the memberships: those of the one-input path carry a^(-2q).
    ratios = terms[:, :, 0] if line is None else terms[:, :, 0] * line[3]
    return _quotients(T, X, order), ratios


def _packed_row(pack, x, order):
    """The packed path on one sample ``x`` of shape (n_inputs,)."""
    projection, softening, gains = pack.row()
    n_inputs = x.size
    R, L = pack.shape
    whitened = projection @ np.concatenate((x, _ONE))
    if n_inputs == 1:
        D = whitened * whitened
    else:
        D = (whitened * whitened).reshape(-1, n_inputs).sum(axis=1)
    D += softening
    D = D.reshape(R, L)
    ratios = np.divide(D.min(axis=1, keepdims=True), D)
    q = pack.exponent
    if q != 1.0:
        ratios = fast_power(ratios, q)
    if order == 0:
        terms = ratios.reshape(-1, 1)
    else:
        D = D.ravel()
        ratios = ratios.ravel()
        z = whitened.reshape(-1, n_inputs)
        factors = pack.factors_t.reshape(R * L, n_inputs, n_inputs)
        u = np.einsum("lji,lj->li", factors, z)
        u /= D[:, None]
        size = 1 + n_inputs + (n_inputs * n_inputs if order > 1 else 0)
        terms = np.empty((ratios.size, size))
        terms[:, 0] = ratios
        terms[:, 1 : 1 + n_inputs] = (-2.0 * q) * ratios[:, None] * u
        if order > 1:
            hess = (4.0 * (q * q + q)) * (u[:, :, None] * u[:, None, :])
            hess -= (
                (2.0 * q)
                * pack.input_norms.reshape(-1, n_inputs, n_inputs)
                / D[:, None, None]
            )
            hess *= ratios[:, None, None]
            terms[:, 1 + n_inputs :] = hess.reshape(ratios.size, -1)
    products = gains @ terms  # (terms · bounds · models, size)
    T = products.reshape(n_inputs + 2, 2, R, terms.shape[1], 1)
    return _quotients(T, x[None, :], order)


def _staged(stack, X, order, models=None):
    """The staged path: memberships, bounds, weights, type reduction.

    Returns
    -------
    derivatives : list of ndarray
        As :func:`blend`, for every model of the stack.
    memberships : ndarray of shape (n_models, n_rules_max, n)
    """
    mu, w, gw, Hw = interval_weights(stack, X, order, staged=True)
    coef = stack.coef_t  # (2, R, p, L)
    local = coef[:, :, 0, :, None] + np.einsum("bril,ni->brln", coef[:, :, 1:, :], X)
    y = 0.5 * np.einsum("brln,brln->rn", w, local)
    result = [y.T]
    if order:
        slopes = coef[:, :, 1:, :]  # (2, R, I, L)
        gy = 0.5 * (
            np.einsum("brlin,brln->rin", gw, local)
            + np.einsum("brln,bril->rin", w, slopes)
        )
        result.append(gy.transpose(2, 0, 1))
    if order > 1:
        cross = np.einsum("brlin,brkl->rikn", gw, slopes)
        Hy = 0.5 * (
            np.einsum("brlikn,brln->rikn", Hw, local) + cross + cross.swapaxes(1, 2)
        )
        result.append(Hy.transpose(3, 0, 1, 2))
    return result, mu


def interval_weights(stack, X, order=0, *, staged=False):
    """Memberships and the normalised interval weights of Eq. (18), with derivatives.

    Parameters
    ----------
    stack : ModelStack
    X : ndarray of shape (n_samples, n_inputs)
    order : {0, 1, 2}, default=0
    staged : bool, default=False
        Take the staged path for every model (else the affine simplification for
        the packed models).

    Returns
    -------
    memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        Type-1 memberships of Eq. (15).
    weights : ndarray of shape (2, n_models, n_rules_max, n_samples)
        Lower and upper weights, each summing to one over the rules.
    gradients : ndarray of shape (2, n_models, n_rules_max, n_inputs, n_samples) or
        None
    hessians : ndarray of shape (2, n_models, n_rules_max, n_inputs, n_inputs,
        n_samples) or None
    """
    if not staged and stack.packed.size == stack.shape[0]:
        return _affine_weights(stack, X, order)
    mu, gmu, Hmu = membership_derivatives(stack, X, order)
    bounds = bound_derivatives(stack, mu, gmu, Hmu, order)
    return (mu, *normalized_derivatives(*bounds, order))


def _affine_weights(stack, X, order):
    """:func:`interval_weights` of affine models in fewer passes.

    ``μ_l ∝ D_l^(-q)``, so ``∇μ_l = q μ_l (Σ_k μ_k ∇D_k / D_k - ∇D_l / D_l)``; the
    bounds ``g_b μ + o_b`` are affine in ``μ``, so ``∇ω_b = (g_b ∇μ - ω_b Σ_l g_bl
    ∇μ_l) / Σ_l b_bl``. Second derivatives through the staged path.
    """
    if order > 1:
        return interval_weights(stack, X, order, staged=True)
    R, L = stack.shape
    real = stack.real
    padded = not real.all()
    z = stack.projection @ X.T
    z -= stack.offsets
    z = z.reshape(R, L, stack.n_inputs, -1)
    if padded:
        z[~real] = 0.0
    D = np.einsum("rlin,rlin->rln", z, z)
    if padded:
        D[~real] = np.inf
    D += stack.softening
    q = float(stack.exponent)
    mu = normalize_memberships(membership_ratios(D, q, positive=True))
    gain = 1.0 - stack.spread  # (R, L, 1)
    gains = np.stack([gain + LOWER_FLOOR, gain])  # (2, R, L, 1)
    w = gains * mu  # the bounds, then the weights in place
    w[1] += stack.spread
    totals = w.sum(axis=2, keepdims=True)
    w /= totals
    if order == 0:
        return mu, w, None, None
    # ∇ log D, then ∇μ = q μ (Σ_k μ_k ∇log D_k - ∇log D_l), in place.
    gmu = np.einsum("rlji,rljn->rlin", stack.factors_t, z)
    gmu *= 2.0
    gmu /= D[:, :, None, :]
    mean = np.einsum("rln,rlin->rin", mu, gmu)[:, None]
    np.subtract(mean, gmu, out=gmu)
    gmu *= mu[:, :, None, :]
    gmu *= q
    gw = gains[..., None] * gmu  # ∇ of the bounds, (2, R, L, I, n)
    gtotals = gw.sum(axis=2, keepdims=True)
    gw -= w[..., None, :] * gtotals
    gw /= totals[..., None, :]
    return mu, w, gw, None


def weighted_outputs(stack, weights, X):
    """The outputs of Eq. (18) from its normalised interval weights.

    ``y = ½ Σ_b Σ_l ω_bl a_bl · [1, x]``: the last step of :func:`blend`, for a
    caller that needs the weights themselves too (the modulation's designs), so
    that the outputs need no second pass.

    Parameters
    ----------
    stack : ModelStack
    weights : ndarray of shape (2, n_models, n_rules_max, n_samples)
        From :func:`interval_weights` at ``X``.
    X : ndarray of shape (n_samples, n_inputs)

    Returns
    -------
    y : ndarray of shape (n_samples, n_models)
    """
    local = np.einsum("brpl,brln->brpn", stack.coef_t, weights)  # (2, R, p, n)
    y = local[:, :, 0] + np.einsum("brin,ni->brn", local[:, :, 1:], X)
    return 0.5 * y.sum(axis=0).T


def blend(stack, X, order=0, memberships=False):
    """The reproduction of every model of a stack and its input derivatives.

    Parameters
    ----------
    stack : ModelStack
    X : ndarray of shape (n_samples, n_inputs)
        Finite inputs, one block (the stack splits long inputs).
    order : {0, 1, 2}, default=0
    memberships : bool, default=False
        Also return the type-1 memberships of Eq. (15) (for the bands).

    Returns
    -------
    derivatives : list of ndarray
        ``Y`` of shape (n_samples, n_models), then ``dY`` (n_samples, n_models,
        n_inputs) and ``d2Y`` (n_samples, n_models, n_inputs, n_inputs), up to
        ``order``.
    memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        Only if ``memberships``.
    """
    n_models = stack.shape[0]
    packed = stack.packed
    if packed.size:
        pack = stack.packed_blend
        ratios = None
        if X.shape[0] == 1 and not memberships and pack.row() is not None:
            fast = _packed_row(pack, X[0], order)
        else:
            fast, ratios = _packed_block(
                pack, X, order, memberships or packed.size < n_models
            )
        if packed.size == n_models:
            if memberships:
                return fast, normalize_memberships(ratios)
            return fast
    result, mu = _staged(stack, X, order)
    if packed.size:
        for part, values in zip(result, fast, strict=True):
            part[:, packed] = values
        if memberships:
            mu[packed] = normalize_memberships(ratios)
    if memberships:
        return result, mu
    return result
