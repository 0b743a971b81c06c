"""The rules of several output models packed for one vectorised reproduction pass.

:class:`ModelStack` lays out the rules of all models as arrays of shape
``(n_models, n_rules_max, ...)``, so that the reproduction of Eqs. (15)-(19) and its
derivatives (the blend kernel, :mod:`~t2fmp_sklearn.fuzzy._blend`) are a handful of
array operations whatever the number of models. Like the modules it rests on, it
needs NumPy alone, so that an evaluator of fitted models can run without
scikit-learn, SciPy or cvxpy.
"""

from functools import cached_property

import numpy as np

from .._fuzzy_math import block_memberships, norm_factors
from ._blend import PackedBlend, blend, interval_weights
from ._blend_row import LineRow
from ._intervals import INTERVALS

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
    "packed",
    "packed_exponent",
    "staged",
    "kinds",
)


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
    the query (the whitening of the input norms, the stacked coefficients, the
    gains of the blend) is computed once here.

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        Models with the same number of inputs.
    antecedents : ModelStack or None, default=None
        A stack of models with the same antecedents (the same rules, other
        coefficients), whose packed antecedent arrays are shared instead of being
        computed again; see :meth:`with_coefficients`.
    input_units : tuple (mean, scale) or None, default=None
        The standardisation ``z = (s - mean) / scale`` the models are stated on,
        for the one-sample path that works in the data's units (:attr:`line_row`).

    Attributes
    ----------
    packed : ndarray of int
        The models reproduced by the packed path of the blend kernel: proportional
        intervals, no pinned rule, positive (softened) distances, the fuzzifier of
        the first such model. A model takes the same path in every stack.
    staged : ndarray of int
        The others (:mod:`~t2fmp_sklearn.fuzzy._blend`).
    """

    #: Rule-sample elements per block of samples, so that temporaries stay in cache.
    block_elements = 1 << 16

    def __init__(self, models, *, antecedents=None, input_units=None):
        self.models = tuple(models)
        self.input_units = input_units
        self._antecedents = antecedents
        if antecedents is None:
            self._pack_antecedents()
        else:
            antecedents.check_same_rules(self.models)
            for name in _ANTECEDENT_ARRAYS:
                setattr(self, name, getattr(antecedents, name))
        # The lower and upper coefficients, transposed: (2, n_models, p, n_rules_max).
        coef = np.zeros((2, self.shape[0], self.n_inputs + 1, self.shape[1]))
        for r, model in enumerate(self.models):
            coef[0, r, :, : model.n_rules] = model.lower_coef.T
            coef[1, r, :, : model.n_rules] = model.upper_coef.T
        self.coef_t = coef

    @cached_property
    def packed_blend(self):
        """The arrays of the packed path (``_blend.PackedBlend``), built on first
        use: a rule set derived for one prediction packs only what that
        prediction takes. A stack of new coefficients on packed antecedents
        (:meth:`with_coefficients`) reuses their arrays and forms its gains only."""
        source = self._antecedents
        if source is not None and "packed_blend" in vars(source):
            return source.packed_blend.with_gains(self)
        return PackedBlend(self)

    @cached_property
    def line_row(self):
        """The one-sample, one-input path in the data's units
        (``_blend_row.LineRow``), or None where it does not apply: several inputs,
        a model off the packed path, or block-diagonal gains too large."""
        if self.n_inputs != 1 or self.packed.size < self.shape[0]:
            return None
        pack = self.packed_blend
        if pack.row() is None or pack.line() is None:
            return None
        return LineRow(pack, self.input_units)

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
        self.kinds = tuple(
            (kind, np.flatnonzero(kinds == kind)) for kind in dict.fromkeys(kinds)
        )
        # The packed path of the blend: affine bounds (proportional intervals, no
        # pinned rule), positive distances, one fuzzifier (each model's own
        # properties, so that it takes the same path in every stack).
        affine = np.array(
            [
                m.interval == "proportional"
                and not np.any(m.pinned)
                and m.softening is not None
                and bool(np.all(m.softening > 0.0))
                for m in self.models
            ]
        )
        self.packed_exponent = None
        if affine.any():
            self.packed_exponent = float(exponents[np.flatnonzero(affine)[0]])
            affine &= exponents == self.packed_exponent
        self.packed = np.flatnonzero(affine)
        self.staged = np.flatnonzero(~affine)

    def check_same_rules(self, models):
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
        return self.kinds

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
        return ModelStack(models, antecedents=self, input_units=self.input_units)

    def memberships(self, X):
        """Type-1 memberships (Eq. (15)) of each model's rules.

        Returns
        -------
        memberships : ndarray of shape (n_models, n_rules_max, n_samples)
        """
        whitened = self.projection @ X.T
        whitened -= self.offsets
        whitened *= whitened
        distances = whitened.reshape(*self.shape, self.n_inputs, -1).sum(axis=2)
        if self.any_softening:
            distances += self.softening
        return block_memberships(distances, self.exponent, self.positive_distances)

    def interval_weights(self, X, order=0):
        """Memberships and interval weights of Eq. (18), and their derivatives.

        See :func:`~t2fmp_sklearn.fuzzy._blend.interval_weights`.
        """
        rows = self._rows(order)
        if X.shape[0] <= rows:
            return interval_weights(self, X, order)
        blocks = [interval_weights(self, X[b], order) for b in _batches(len(X), rows)]
        return tuple(
            None if blocks[0][i] is None else np.concatenate([b[i] for b in blocks], -1)
            for i in range(4)
        )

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
        rows = self._rows(order)
        if X.shape[0] <= rows:
            return blend(self, X, order)
        blocks = [blend(self, X[b], order) for b in _batches(X.shape[0], rows)]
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
        if not return_std:
            return self.predict_derivatives(X, 0)[0]
        y, _, mu = self.evaluate(X, 0, memberships=True)
        return y, np.sqrt(np.sum(mu * self.variance, axis=1)).T

    def evaluate(self, X, order, memberships=False):
        """:func:`~t2fmp_sklearn.fuzzy._blend.blend` in blocks: the outputs, their
        derivatives up to ``order`` (None above it) and the memberships of Eq. (15).

        Returns
        -------
        y : ndarray of shape (n_samples, n_models)
        dy : ndarray of shape (n_samples, n_models, n_inputs) or None
        memberships : ndarray of shape (n_models, n_rules_max, n_samples) or None
        """
        rows = self._rows(order)
        parts = [
            blend(self, X[b], order, memberships=memberships)
            for b in _batches(X.shape[0], rows)
        ]
        if memberships:
            results = [p[0] for p in parts]
            mu = np.concatenate([p[1] for p in parts], axis=-1)
        else:
            results, mu = parts, None
        y = np.concatenate([r[0] for r in results])
        dy = np.concatenate([r[1] for r in results]) if order else None
        return y, dy, mu

    def block_rows(self):
        """Samples per block of :meth:`predict`: beyond one block, many small
        matrix products (which a multi-threaded BLAS runs slower than one thread)."""
        return self._rows(0)

    def _rows(self, order):
        """Samples per block for derivatives up to ``order``."""
        per_sample = int(np.prod(self.shape)) * (
            1 + self.n_inputs * (order > 0) + self.n_inputs**2 * (order > 1)
        )
        return max(256 if order == 0 else 64, self.block_elements // per_sample)
