"""The rules of several output models packed for one vectorised reproduction.

:class:`ModelStack` lays out the rules of all models as arrays of shape
``(n_models, n_rules_max, ...)``, so that the reproduction of Eqs. (15)-(19) (and
its derivatives, :mod:`~t2fmp_sklearn.fuzzy._derivatives`) is a handful of
array operations whatever the number of models. Like the modules it rests on
(:mod:`~t2fmp_sklearn.fuzzy._intervals`, :mod:`~t2fmp_sklearn.fuzzy._derivatives`
and :mod:`t2fmp_sklearn._fuzzy_math`), it needs NumPy alone, so that an evaluator
of fitted models can run without scikit-learn, SciPy or cvxpy.
"""

from functools import cached_property

import numpy as np

from .._fuzzy_math import (
    block_memberships,
    fast_power,
    membership_ratios,
    norm_factors,
    normalize_memberships,
)
from ._derivatives import output_derivatives, weight_derivatives
from ._intervals import INTERVALS, LOWER_FLOOR, undamped_bounds

#: The arrays of a stack that depend on the antecedents only (shared by the stacks
#: of models that differ in their coefficients).
_ANTECEDENT_ARRAYS = (
    "n_inputs",
    "shape",
    "real",
    "softening",
    "any_softening",
    "positive_distances",
    "factors_t",
    "input_norms",
    "projection",
    "offsets",
    "spread",
    "signed_spread",
    "variance",
    "pinned",
    "any_pinned",
    "exponent",
    "_kind_groups",
)


#: Samples from which the softening is added as a laid-out array.
_TILED = 1024

#: The constant regressor appended to a sample.
_ONE = np.ones(1)
_ONE.setflags(write=False)


def _batches(n_samples, rows):
    """Slices of at most ``rows`` consecutive samples."""
    starts = range(0, n_samples, rows)
    return [slice(start, min(start + rows, n_samples)) for start in starts]


class ModelStack:
    """The models of several outputs packed for one vectorised reproduction pass.

    The rules of all models are laid out as arrays of shape
    ``(n_models, n_rules_max, ...)``; models with fewer rules are padded with rules
    at infinite distance (zero membership, zero coefficients), so that every sum
    over a model's rules is a sum over one axis. Everything that does not depend on
    the query (the whitening of the input norms, the stacked coefficients) is
    computed once here.

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        Models with the same number of inputs.
    antecedents : ModelStack or None, default=None
        A stack of models with the same antecedents (the same rules, other
        coefficients), whose packed antecedent arrays are shared instead of being
        computed again; see :meth:`with_coefficients`.
    """

    #: Rule-sample elements per block of samples, so that temporaries stay in cache.
    block_elements = 1 << 16

    def __init__(self, models, *, antecedents=None):
        self.models = tuple(models)
        if antecedents is None:
            self._pack_antecedents()
        else:
            antecedents._check_same_rules(self.models)
            for name in _ANTECEDENT_ARRAYS:
                setattr(self, name, getattr(antecedents, name))
        # The lower and upper coefficients, transposed: (2, n_models, p, n_rules_max).
        coef = np.zeros((2, self.shape[0], self.n_inputs + 1, self.shape[1]))
        for r, model in enumerate(self.models):
            coef[0, r, :, : model.n_rules] = model.lower_coef.T
            coef[1, r, :, : model.n_rules] = model.upper_coef.T
        self.coef_t = coef
        # The models reproduced through the packed blend of _pack_blend: those with
        # proportional intervals and no pinned rule (no damping), the same way
        # whatever the other models of the stack (so that a model predicts the
        # same in every stack it is part of).
        fast = np.array(
            [m.interval == "proportional" and not np.any(m.pinned) for m in self.models]
        )
        self._blend = self._pack_blend() if fast.any() else None
        self._slow = None if fast.all() else np.flatnonzero(~fast)
        # The shortcuts below depend on each fast model alone, so that they too
        # reproduce a model the same way in every stack: positive distances of its
        # rules (the slow models' values are replaced, their softening is moot).
        kept = fast[:, None, None] | ~self.real[:, :, None]
        softening = np.where(kept, self.softening, 1.0)
        positive = fast.any() and bool(np.all(softening[self.real] > 0.0))
        # Packed when first used: a rule set derived for one prediction (a
        # via-point modulation) packs only the path that prediction takes.
        self._shortcut_softening = softening if positive else None
        self._soft_tile = None

    @cached_property
    def _row(self):
        """The packed one-sample path (:meth:`_pack_row`), or None."""
        softening = self._shortcut_softening
        return None if softening is None else self._pack_row(softening)

    @cached_property
    def _line(self):
        """The packed one-input path (:meth:`_pack_line`), or None."""
        softening = self._shortcut_softening
        return None if softening is None else self._pack_line(softening)

    def _pack_blend(self):
        """The hot path of :meth:`predict` for proportional intervals, packed.

        Undamped proportional bounds are affine in the memberships: the lower
        ``g̲ μ`` with ``g̲ = 1 - Δμ + LOWER_FLOOR`` and the upper ``ḡ μ + Δμ`` with
        ``ḡ = 1 - Δμ`` (Eq. (16) and the floor of :meth:`intervals`). So the
        weighted coefficients of Eq. (17) and the totals of Eq. (18) are one matrix
        product with the memberships plus a constant: rows ``[½ a g; g]`` per bound
        (the ½ of Eq. (18) folded in), and offsets ``[0; 0]`` and ``[½ Σ_l Δμ_l ā_l;
        Σ_l Δμ_l]``. Since a model's memberships sum to one, the constant is the
        product of the offsets with the memberships too: they are added to every
        rule's gains, and the blend is linear in the memberships. Each bound of
        Eq. (18) is a ratio of two such products, unchanged when the memberships
        are scaled: the unnormalised ratios of Eq. (5) serve as well.

        Returns
        -------
        gains : ndarray of shape (n_models, 2 * (n_inputs + 2), n_rules_max)
            Zero in the columns of padding rules.
        """
        spread = self.spread[:, :, 0]  # (n_models, n_rules_max)
        gains = np.stack([1.0 - spread + LOWER_FLOOR, 1.0 - spread])  # (2, R, L)
        rows = np.concatenate(
            [0.5 * self.coef_t * gains[:, :, None], gains[:, :, None]], axis=2
        )  # (2, R, p + 1, L)
        offsets = np.zeros(rows.shape[:3])
        offsets[1, :, :-1] = 0.5 * np.einsum("rpl,rl->rp", self.coef_t[1], spread)
        offsets[1, :, -1] = spread.sum(axis=1)
        n_models = self.shape[0]
        gains = rows.transpose(1, 0, 2, 3).reshape(n_models, -1, self.shape[1])
        gains += offsets.transpose(1, 0, 2).reshape(n_models, -1, 1)
        # Padding rules have zero memberships (and ratios): zero gains keep them so.
        gains *= self.real[:, None, :]
        return gains

    def _pack_row(self, softening):
        """Flat arrays of :meth:`_predict_row`, or None where it does not apply.

        One sample at a time (a control loop) costs a dozen NumPy calls whatever
        the sizes, so the fewer the better: the whitening and the centring of
        every rule of every model in one product with ``[x; 1]``, and the packed
        blend of every model in one block-diagonal matrix whose rows are ordered
        (term, bound, model), so that one product gives every term of every bound
        of every model (the other models' values are replaced by
        :meth:`predict`). Only for softened (positive) distances
        (``softening``, of shape (n_models, n_rules_max, 1), that of the
        proportional models) and one fuzzifier, and small enough that the
        block-diagonal zeros cost nothing.
        """
        n_models, n_rules = self.shape
        n_terms = self.n_inputs + 2
        size = n_terms * 2 * n_models * n_models * n_rules
        if np.ndim(self.exponent) or size > 1 << 14:
            return None
        blend = self._blend.reshape(n_models, 2, n_terms, n_rules)
        gains = np.zeros((n_terms, 2, n_models, n_models, n_rules))
        for r in range(n_models):
            gains[:, :, r, r] = blend[r].transpose(1, 0, 2)
        return (
            np.column_stack([self.projection, -self.offsets]),
            softening.ravel(),
            gains.reshape(n_terms, 2 * n_models, n_models * n_rules),
        )

    def _predict_row(self, x):
        """:meth:`predict` of one sample ``x`` of shape (n_inputs,), shape (1, R)."""
        projection, softening, gains = self._row
        n_inputs = self.n_inputs
        whitened = projection @ np.concatenate((x, _ONE))
        whitened *= whitened
        if n_inputs == 1:
            distances = whitened
        else:
            distances = whitened.reshape(-1, n_inputs).sum(axis=1)
        distances += softening
        distances = distances.reshape(self.shape)
        ratios = np.divide(distances.min(axis=1, keepdims=True), distances)
        if self.exponent != 1.0:
            ratios = fast_power(ratios, self.exponent)
        terms = gains @ ratios.ravel()  # every term of Eq. (18): (p + 1, 2 R)
        if n_inputs == 1:
            numerators = terms[1] * x[0]
        else:
            numerators = x @ terms[1:-1]
        numerators += terms[0]
        numerators /= terms[-1]
        n_models = self.shape[0]
        return (numerators[:n_models] + numerators[n_models:])[None, :]

    def _pack_line(self, softening):
        """Arrays of :meth:`_line_ratios` (one input), or None where it does not apply.

        With one input the softened distance of Eq. (15) is ``D = a² (s - c)² + δ``
        (``a`` the whitening factor, ``c`` the centre), and the ratios of Eq. (5)
        may be taken on ``D / a² = (s - c)² + δ / a²`` instead: they differ from
        those of ``D`` by the factor ``a^(-2q)`` of each rule (``q`` the exponent)
        and a factor of each sample; the first is folded into the gains of
        :meth:`_pack_blend`, the second cancels in the blend. One pass fewer over
        the (n_models, n_rules_max, n) arrays: ``s - c`` is formed from ``s``, not
        from the whitened ``a s``. Positive distances only (the shares of rules at
        distance zero of Eq. (5) are not proportional to their ratios).

        Returns
        -------
        centers : ndarray of shape (n_models * n_rules_max, 1)
            ``+inf`` for padding rules.
        softening : ndarray of shape (n_models * n_rules_max, 1)
            ``δ / a²``, zero for padding rules.
        gains : ndarray of shape (n_models, 2 * (n_inputs + 2), n_rules_max)
        """
        if self.n_inputs != 1:
            return None
        real = self.real.ravel()
        factor = np.where(real, self.projection[:, 0], 1.0)
        if np.any(factor <= 0.0):
            return None
        squares = factor * factor
        centers = np.where(real, self.offsets[:, 0] / factor, np.inf)
        exponent = np.broadcast_to(self.exponent, self.shape + (1,))[:, :, 0]
        scale = squares.reshape(self.shape) ** -exponent
        gains = self._blend * scale[:, None, :]
        softening = np.where(real, softening.ravel() / squares, 0.0)
        return centers[:, None], softening[:, None], gains

    def _line_ratios(self, s):
        """Ratios of Eq. (5) on ``D / a²`` (:meth:`_pack_line`), of samples ``s``."""
        centers, softening, _ = self._line
        distances = np.subtract(s, centers)  # (n_models * n_rules_max, n)
        distances *= distances
        if self.any_softening and s.shape[0] < _TILED:
            distances += softening
        elif self.any_softening:
            # A column operand costs twice a same-shape one (measured): on large
            # blocks, the softening laid out once, kept for the next blocks.
            tile = self._soft_tile
            if tile is None or tile.shape[1] < s.shape[0]:
                tile = np.repeat(softening, max(s.shape[0], self.block_rows()), axis=1)
                self._soft_tile = tile
            distances += tile[:, : s.shape[0]]
        distances = distances.reshape(*self.shape, -1)
        return membership_ratios(distances, self.exponent, positive=True)

    def _pack_antecedents(self):
        """The arrays of :data:`_ANTECEDENT_ARRAYS`, padded to the largest model."""
        n_inputs = self.models[0].input_norms.shape[1]
        n_rules = max(m.n_rules for m in self.models)
        self.n_inputs = n_inputs
        self.shape = (len(self.models), n_rules)
        # Every per-rule field side by side in one table per model, padded to
        # n_rules rows: a handful of array operations whatever the number of models.
        # Columns: real, centre (I), norm (I·I), Δμ, f, pinned, δ.
        width = 1 + n_inputs + n_inputs**2 + 4
        table = np.zeros(self.shape + (width,))
        table[:, :, 1 + n_inputs : 1 + n_inputs + n_inputs**2] = np.eye(
            n_inputs
        ).ravel()
        for r, m in enumerate(self.models):
            table[r, : m.n_rules] = np.column_stack(
                [
                    np.ones(m.n_rules),
                    m.centers[:, :n_inputs],
                    m.input_norms.reshape(m.n_rules, -1),
                    m.membership_spread,
                    m.covariances[:, -1, -1],
                    m.pinned,
                    np.zeros(m.n_rules) if m.softening is None else m.softening,
                ]
            )
        columns = np.cumsum([0, 1, n_inputs, n_inputs**2, 1, 1, 1, 1])
        real, centers, norms, spread, variance, pinned, soft = (
            table[:, :, a:b] for a, b in zip(columns[:-1], columns[1:], strict=True)
        )
        real = real[:, :, 0] > 0.0
        factors = norm_factors(norms.reshape(self.shape + (n_inputs, n_inputs)))
        transposed = factors.transpose(0, 1, 3, 2)  # rows: whitened axes
        offsets = np.einsum("rlij,rlj->rli", transposed, centers)
        transposed = np.where(real[:, :, None, None], transposed, 0.0)
        offsets[~real] = np.inf  # 0 · x - inf: padding rules are infinitely far
        self.real = real
        self.softening = np.where(real, soft[:, :, 0], 0.0)[:, :, None]
        self.any_softening = bool(np.any(self.softening > 0.0))
        # Softened distances D + δ of every rule are positive: memberships need no
        # zero-distance case (Eq. (5)).
        self.positive_distances = bool(np.all(self.softening[real] > 0.0))
        self.factors_t = transposed
        self.input_norms = np.where(
            real[:, :, None, None],
            norms.reshape(self.shape + (n_inputs, n_inputs)),
            0.0,
        )
        self.projection = transposed.reshape(-1, n_inputs)
        self.offsets = offsets.reshape(-1, 1)
        self.spread = spread
        # The signed spreads of the lower and upper memberships, stacked on a
        # leading axis of two (as the coefficients): one operation for both.
        self.signed_spread = np.stack([-spread, spread])
        self.variance = np.maximum(variance, 0.0)
        self.pinned = pinned
        self.any_pinned = bool(pinned.any())
        exponents = np.array([1.0 / (m.fuzzifier - 1.0) for m in self.models])
        self.exponent = (
            float(exponents[0])
            if np.all(exponents == exponents[0])
            else exponents[:, None, None]
        )
        kinds = np.array([m.interval for m in self.models])
        unknown = set(kinds.tolist()) - set(INTERVALS)
        if unknown:
            raise ValueError(
                f"Unknown interval construction(s) {sorted(unknown)}; expected one "
                f"of {list(INTERVALS)}."
            )
        self._kind_groups = tuple(
            (kind, np.flatnonzero(kinds == kind)) for kind in dict.fromkeys(kinds)
        )

    def _check_same_rules(self, models):
        """Raise unless ``models`` have the rules of this stack's, one for one."""
        if len(models) != len(self.models) or any(
            new.n_rules != old.n_rules
            for new, old in zip(models, self.models, strict=True)
        ):
            raise ValueError(
                "The antecedents of a stack are shared only by models with the same "
                "rules (one model per model of the stack, as many rules each)."
            )

    def kind_groups(self):
        """``(interval construction, indices of its models)`` pairs."""
        return self._kind_groups

    def with_coefficients(self, models):
        """This stack for models that differ from its own in their coefficients only.

        Everything that depends on the antecedents (the whitened norms, the spreads,
        the softening) is shared, so that re-estimating the consequents on fixed
        antecedents (trajectory modulation) does not pack the rules again.

        Parameters
        ----------
        models : sequence of Type2FuzzyModel
            One per model of this stack, with the same antecedents (not checked
            beyond the number of rules) and new ``lower_coef`` and ``upper_coef``.

        Returns
        -------
        stack : ModelStack
        """
        return ModelStack(models, antecedents=self)

    def memberships(self, X):
        """Type-1 memberships (Eq. (15)) of each model's rules.

        Returns
        -------
        memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        """
        return block_memberships(
            self._distances(X), self.exponent, self.positive_distances
        )

    def _distances(self, X):
        """Softened squared distances of Eq. (15), shape (n_models, n_rules_max, n)."""
        if self.n_inputs == 1:  # the product of the matrix product, without its call
            whitened = self.projection * X[:, 0]
        else:
            whitened = self.projection @ X.T
        whitened -= self.offsets
        whitened *= whitened
        distances = whitened.reshape(*self.shape, self.n_inputs, -1)
        distances = distances[:, :, 0] if self.n_inputs == 1 else distances.sum(axis=2)
        if self.any_softening:
            distances += self.softening
        return distances

    def intervals(self, X):
        """Memberships, interval memberships and their sums (Eqs. (15), (16), (18)).

        Each model's interval construction, with the damping near pinned rules
        (:func:`~t2fmp_sklearn.fuzzy.interval_memberships`). Where every lower
        membership of a model is zero, the lower term of Eq. (18) would be 0/0; the
        lower memberships carry a floor ``LOWER_FLOOR · μ`` (1e-12 of the type-1
        memberships), so that the lower term tends to the type-1 blend there.

        Returns
        -------
        memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        bounds : ndarray of shape (2, n_models, n_rules_max, n_samples)
            The lower (``bounds[0]``) and upper (``bounds[1]``) memberships.
        totals : ndarray of shape (2, n_models, 1, n_samples)
            Their sums over the rules of each model.
        """
        memberships = self.memberships(X)
        damping = 1.0
        if self.any_pinned:
            pinned = np.sum(memberships * self.pinned, axis=1, keepdims=True)
            damping = np.clip(1.0 - pinned, 0.0, 1.0)
        if len(self._kind_groups) == 1:
            bounds = self._bounds(
                self._kind_groups[0][0],
                memberships,
                damping,
                self.spread,
                self.signed_spread,
            )
        else:
            bounds = np.empty((2,) + memberships.shape)
            for kind, models in self._kind_groups:
                bounds[:, models] = self._bounds(
                    kind,
                    memberships[models],
                    damping if np.ndim(damping) == 0 else damping[models],
                    self.spread[models],
                    self.signed_spread[:, models],
                )
        return memberships, bounds, bounds.sum(axis=2, keepdims=True)

    @staticmethod
    def _bounds(kind, memberships, damping, spread, signed_spread):
        """Lower and upper memberships of one construction, shape (2, ...)."""
        if kind == "clip":
            # max(0, μ - cΔμ) and min(1, μ + cΔμ) at once: μ - cΔμ <= 1, μ + cΔμ >= 0.
            bounds = memberships + signed_spread * damping
            np.clip(bounds, 0.0, 1.0, out=bounds)
            # A floor of LOWER_FLOOR · μ keeps the lower term of Eq. (18) defined
            # where every μ_l <= Δμ_l and continuous across that region's border.
            np.maximum(bounds[0], LOWER_FLOOR * memberships, out=bounds[0])
            return bounds
        if kind == "proportional" and not np.ndim(damping):
            # [(1 - Δμ) μ, (1 - Δμ) μ + Δμ] in place: the hot path of predict.
            bounds = np.empty((2,) + memberships.shape)
            np.multiply(memberships, 1.0 - spread, out=bounds[1])
            np.multiply(memberships, LOWER_FLOOR, out=bounds[0])
            bounds[0] += bounds[1]
            bounds[1] += spread
            return bounds
        bounds = undamped_bounds(memberships, spread, kind)
        if np.ndim(damping):  # (1 - c) μ + c b_0, exact where c = 1
            bounds *= damping
            bounds += (1.0 - damping) * memberships
        bounds[0] += LOWER_FLOOR * memberships
        return bounds

    def weight_derivatives(self, X, order=2):
        """Normalised interval weights of Eq. (18) and their input derivatives.

        See :func:`~t2fmp_sklearn.fuzzy._derivatives.weight_derivatives`.
        """
        return weight_derivatives(self, X, order)

    def predict_derivatives(self, X, order=2):
        """Outputs of all models and their derivatives in the inputs, analytic.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        order : {0, 1, 2}, default=2

        Returns
        -------
        derivatives : list of ndarray
            ``Y`` of shape (n_samples, n_models), then ``dY`` of shape (n_samples,
            n_models, n_inputs) and ``d2Y`` of shape (n_samples, n_models, n_inputs,
            n_inputs), up to ``order``.
        """
        n_samples = X.shape[0]
        rows = max(
            64,
            self.block_elements
            // (
                int(np.prod(self.shape))
                * (1 + self.n_inputs * (order > 0) + self.n_inputs**2 * (order > 1))
            ),
        )
        if n_samples <= rows:
            return output_derivatives(self, X, order)
        blocks = [
            output_derivatives(self, X[b], order) for b in _batches(n_samples, rows)
        ]
        return [np.concatenate([blk[i] for blk in blocks]) for i in range(order + 1)]

    def predict(self, X, return_std=False):
        """Outputs of all models, Eqs. (15)-(18), and the band of Eq. (19).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        return_std : bool, default=False

        Returns
        -------
        y : ndarray of shape (n_samples, n_models)
        std : ndarray of shape (n_samples, n_models), only if ``return_std``
        """
        n_samples = X.shape[0]
        if n_samples == 1 and self._row is not None and not return_std:
            y = self._predict_row(X[0])
            if self._slow is not None:
                y[:, self._slow] = self._predict_general(X, False)[:, self._slow]
            return y
        rows_per_block = self.block_rows()
        if n_samples <= rows_per_block:  # one block of small products
            return self._predict_block(X, return_std)
        y = np.empty((n_samples, self.shape[0]))
        std = np.empty_like(y) if return_std else None
        for rows in _batches(n_samples, rows_per_block):
            block = self._predict_block(X[rows], return_std)
            if return_std:
                y[rows], std[rows] = block
            else:
                y[rows] = block
        return (y, std) if return_std else y

    def block_rows(self):
        """Samples per block of :meth:`predict`: beyond one block, many small
        matrix products (which a multi-threaded BLAS runs slower than one thread)."""
        return max(256, self.block_elements // (self.shape[0] * self.shape[1]))

    def _predict_block(self, X, return_std):
        """:meth:`predict` on one block of samples."""
        if self._slow is None:
            return self._predict_proportional(X, return_std)
        general = self._predict_general(X, return_std)
        if self._blend is None:
            return general
        fast = self._predict_proportional(X, return_std)
        for part, other in zip(
            fast if return_std else [fast],
            general if return_std else [general],
            strict=True,
        ):
            part[:, self._slow] = other[:, self._slow]
        return fast

    def _predict_general(self, X, return_std):
        """:meth:`_predict_block` through the interval memberships, any model."""
        memberships, bounds, totals = self.intervals(X)
        regressors = np.empty((self.n_inputs + 1, X.shape[0]))
        regressors[0] = 1.0
        regressors[1:] = X.T
        # Σ_l w_l (a_l · [1; s]) = (Σ_l w_l a_l) · [1; s]: contract the weights with
        # the coefficients (Eq. (17)) before the regressors, a smaller product.
        blended = np.matmul(self.coef_t, bounds)  # (2, n_models, n_inputs + 1, n)
        blended *= regressors
        y = (blended.sum(axis=2) / totals[:, :, 0]).sum(axis=0).T  # Eq. (18)
        y *= 0.5
        if not return_std:
            return y
        return y, np.sqrt(np.sum(memberships * self.variance, axis=1)).T

    def _predict_proportional(self, X, return_std):
        """:meth:`_predict_block` through the packed blend (:meth:`_pack_blend`)."""
        if self._line is not None and not return_std:
            ratios, gains = self._line_ratios(X[:, 0]), self._line[2]
        else:
            ratios = membership_ratios(
                self._distances(X), self.exponent, self.positive_distances
            )
            gains = self._blend
        # The blend is a ratio per bound: the ratios of Eq. (5) stand for the
        # memberships, two passes fewer over (n_models, n_rules_max, n) arrays.
        blended = np.matmul(gains, ratios)  # (n_models, 2 (p + 1), n)
        blended = blended.reshape(self.shape[0], 2, self.n_inputs + 2, -1)
        # Σ_l w_l a_l · [1; s] per bound, over its total (Eq. (18)).
        if self.n_inputs == 1:
            numerators = blended[:, :, 1] * X[:, 0]
        else:
            numerators = np.einsum("rbin,ni->rbn", blended[:, :, 1:-1], X)
        numerators += blended[:, :, 0]
        numerators /= blended[:, :, -1]
        y = numerators.sum(axis=1).T
        if not return_std:
            return y
        memberships = normalize_memberships(ratios)
        return y, np.sqrt(np.sum(memberships * self.variance, axis=1)).T
