"""The fitted rule set of a T2FMP: one type-2 fuzzy model per output, as one value.

A :class:`RuleSet` is what a fitted :class:`~t2fmp_sklearn.Type2FuzzyRegressor`,
:class:`~t2fmp_sklearn.primitives.TrajectoryModulator` or
:class:`~t2fmp_sklearn.environment.FMPEC` reproduces (their ``rules_``): the
:class:`~t2fmp_sklearn.fuzzy.Type2FuzzyModel` of every output, reproduced together
in one vectorised pass of their packed :class:`~t2fmp_sklearn.fuzzy.ModelStack`.

A rule set never changes. Wrappers derive new ones by explicit methods
(:meth:`RuleSet.with_models`, :meth:`RuleSet.with_coefficients`,
:meth:`RuleSet.concatenate`); the packed stack is built on first use, kept with the
rule set it belongs to, and left out of its pickled state. Like the modules it
rests on, it needs NumPy alone (the evaluator of :mod:`t2fmp_sklearn.export`).
"""

import numpy as np

from ..utils import single_blas_thread
from ._band import band_variance
from ._model import Type2FuzzyModel
from ._stack import ModelStack
from ._units import inputs_to_standard


class RuleSet:
    """The type-2 fuzzy models of every output of a T2FMP, Eqs. (1)-(19).

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        One model per output (at least one), all on the same inputs.

    Attributes
    ----------
    models : tuple of Type2FuzzyModel
        The model of each output.
    n_outputs : int
        Number of models.
    n_inputs : int
        Number of inputs ``I`` of every model.

    See Also
    --------
    Type2FuzzyModel : The model of one output.
    ModelStack : The packed arrays of the reproduction.

    Examples
    --------
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("A", n_demos=4, random_state=0)
    >>> rules = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups).rules_
    >>> rules
    RuleSet(n_outputs=2, n_inputs=1, n_rules=[6, 6])
    >>> rules.predict(X[:3]).shape
    (3, 2)
    >>> rules.with_models(rules.models[:1]).n_outputs
    1
    """

    def __init__(self, models):
        models = tuple(models)
        if not models or not all(isinstance(m, Type2FuzzyModel) for m in models):
            raise TypeError(
                "A RuleSet holds one or more Type2FuzzyModel objects, got "
                f"{[type(m).__name__ for m in models]}."
            )
        n_inputs = {m.input_norms.shape[1] for m in models}
        if len(n_inputs) > 1:
            raise ValueError(
                f"The models of a RuleSet share their inputs; got models on "
                f"{sorted(n_inputs)} inputs."
            )
        self._models = models
        self._stack = None
        self._standard = None  # (input units, stack on standardised inputs)

    @property
    def models(self):
        """The model of each output, a tuple."""
        return self._models

    @property
    def n_outputs(self):
        """Number of output models."""
        return len(self._models)

    @property
    def n_inputs(self):
        """Number of inputs ``I``."""
        return self._models[0].input_norms.shape[1]

    @property
    def stack(self):
        """The models packed for the reproduction (:class:`ModelStack`), built once."""
        if self._stack is None:
            self._stack = ModelStack(self._models)
        return self._stack

    def __len__(self):
        return len(self._models)

    def __iter__(self):
        return iter(self._models)

    def __getitem__(self, output):
        return self._models[output]

    def __repr__(self):
        n_rules = [m.n_rules for m in self._models]
        return (
            f"RuleSet(n_outputs={self.n_outputs}, n_inputs={self.n_inputs}, "
            f"n_rules={n_rules})"
        )

    def __getstate__(self):
        # The packed arrays are a cache: rebuilt on first use after unpickling.
        return {"_models": self._models}

    def __setstate__(self, state):
        self._models = state["_models"]
        self._stack = None
        self._standard = None

    # -- new rule sets --------------------------------------------------------------

    def with_models(self, models):
        """A new rule set of the given models (this one is not changed).

        Parameters
        ----------
        models : sequence of Type2FuzzyModel

        Returns
        -------
        rules : RuleSet
        """
        return RuleSet(models)

    def with_coefficients(self, models):
        """A new rule set of models that differ from these in their coefficients.

        The packed antecedents of this rule set are shared by the new one
        (:meth:`ModelStack.with_coefficients`): re-estimating the consequents on
        fixed antecedents (modulation, regulation) does not pack the rules again.

        Parameters
        ----------
        models : sequence of Type2FuzzyModel
            One per model of this rule set, with its antecedents (as many rules,
            the same clusters, norms and spreads) and new ``lower_coef`` and
            ``upper_coef``.

        Returns
        -------
        rules : RuleSet
        """
        rules = RuleSet(models)
        rules._stack = self.stack.with_coefficients(rules.models)
        return rules

    @classmethod
    def concatenate(cls, rule_sets):
        """One rule set of the models of several, in order (one reproduction pass).

        Parameters
        ----------
        rule_sets : sequence of RuleSet
            On the same inputs.

        Returns
        -------
        rules : RuleSet
            ``n_outputs`` is the sum of theirs.
        """
        return cls([model for rules in rule_sets for model in rules.models])

    # -- reproduction ---------------------------------------------------------------

    def predict(self, X, return_std=False, *, input_units=None):
        """Outputs of every model, Eqs. (15)-(18), and their bands.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
            Finite inputs (not validated).
        return_std : bool, default=False
            Also return the band of every model: the calibrated one
            (:mod:`~t2fmp_sklearn.fuzzy._band`) where the model has one, else
            ``sqrt(Σ_l μ_l(s) f_l)`` of Eq. (19).
        input_units : tuple (mean, scale) or None, default=None
            Where the calibrated band takes the slopes of the reproduction
            (:meth:`predict_derivatives`).

        Returns
        -------
        y : ndarray of shape (n_samples, n_outputs)
        std : ndarray of shape (n_samples, n_outputs), only if ``return_std``
        """
        if X.shape[0] <= self.stack.block_rows():
            return self._predict(X, return_std, input_units)
        with single_blas_thread():  # many small products: one BLAS thread
            return self._predict(X, return_std, input_units)

    def _predict(self, X, return_std, input_units):
        """:meth:`predict` (the thread limit set by the caller)."""
        result = self.stack.predict(X, return_std)
        if return_std and self.has_calibrated_band:
            result = result[0], self._calibrated_std(X, result[1], input_units)
        return result

    @property
    def has_calibrated_band(self):
        """Whether some model has a calibrated band (``band_coef``)."""
        return any(m.band_coef is not None for m in self._models)

    def _calibrated_std(self, X, std, input_units):
        """``std`` with the columns of the calibrated models replaced."""
        if input_units is None:
            stack, Z = self.stack, X
        else:
            mean, scale = input_units
            stack, Z = self._standard_stack(mean, scale), (X - mean) / scale
        gradients = stack.predict_derivatives(Z, 1)[1]  # (n, R, I)
        memberships = stack.memberships(Z)  # invariant under the standardisation
        std = std.copy()
        for r, model in enumerate(stack.models):
            if model.band_coef is None:
                continue
            variance = band_variance(
                memberships[r, : model.n_rules],
                gradients[:, r],
                model.band_coef,
                model.band_conditioning,
            )
            std[:, r] = np.sqrt(variance)
        return std

    def predict_derivatives(self, X, order=2, *, input_units=None):
        """Outputs of every model and their derivatives in the inputs, analytic.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
            Finite inputs (not validated).
        order : {0, 1, 2}, default=2
            Highest derivative order.
        input_units : tuple (mean, scale) of ndarray of shape (n_inputs,) or None, \
                default=None
            Compute the derivatives on ``z = (X - mean) / scale``, with the models
            mapped there exactly, and back by the chain rule: their terms
            (``1 / D²`` and the like) would over- or underflow in units far from 1
            (1e-100 or 1e100 s) although the derivatives themselves fit in float64.
            None computes in the units of ``X``.

        Returns
        -------
        derivatives : list of ndarray
            ``Y`` of shape (n_samples, n_outputs), then ``dY`` of shape (n_samples,
            n_outputs, n_inputs) and ``d2Y`` of shape (n_samples, n_outputs,
            n_inputs, n_inputs), up to ``order``.
        """
        if input_units is None:
            return self.stack.predict_derivatives(X, order)
        mean, scale = input_units
        stack = self._standard_stack(mean, scale)
        derivatives = stack.predict_derivatives((X - mean) / scale, order)
        # d/ds = d/dz / σ: the chain rule through the standardisation.
        if order > 0:
            derivatives[1] = derivatives[1] / scale
        if order > 1:
            derivatives[2] = derivatives[2] / np.outer(scale, scale)
        return derivatives

    def _standard_stack(self, mean, scale):
        """The models on the inputs ``(s - mean) / scale``, packed, kept for reuse."""
        key = (np.asarray(mean).tobytes(), np.asarray(scale).tobytes())
        if self._standard is None or self._standard[0] != key:
            models = [inputs_to_standard(m, mean, scale) for m in self._models]
            self._standard = (key, ModelStack(models))
        return self._standard[1]

    def memberships(self, X):
        """Type-1 memberships of Eq. (15): :meth:`ModelStack.memberships`.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)

        Returns
        -------
        memberships : ndarray of shape (n_outputs, n_rules_max, n_samples)
            Zero for the padding of models with fewer rules.
        """
        return self.stack.memberships(X)

    def intervals(self, X):
        """Interval memberships of Eq. (16), summed: :meth:`ModelStack.intervals`.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)

        Returns
        -------
        memberships, bounds, totals : ndarray
            As :meth:`ModelStack.intervals`, with ``n_models = n_outputs``.
        """
        return self.stack.intervals(X)
