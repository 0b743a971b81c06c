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
from ._blend import weighted_outputs
from ._model import Type2FuzzyModel
from ._stack import ModelStack
from ._units import coefficients_to_standard, inputs_to_standard


class RuleSet:
    """The type-2 fuzzy models of every output of a T2FMP, Eqs. (1)-(19).

    Parameters
    ----------
    models : sequence of Type2FuzzyModel
        One model per output (at least one), all on the same inputs, in the units
        of the data.
    input_units : tuple (mean, scale) of ndarray of shape (n_inputs,) or None, \
            default=None
        The standardisation ``z = (s - mean) / scale`` of the inputs (those of the
        training data): every reproduction is computed on ``z``, with the models
        mapped there exactly, so that its terms (``1 / D²`` and the like) neither
        over- nor underflow in units far from 1 (1e-100 or 1e100 s) where the
        outputs and derivatives themselves fit in float64. None: the inputs as
        given.

    Attributes
    ----------
    models : tuple of Type2FuzzyModel
        The model of each output.
    n_outputs : int
        Number of models.
    n_inputs : int
        Number of inputs ``I`` of every model.
    input_units : tuple (mean, scale) or None
        The standardisation of the inputs.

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

    def __init__(self, models, input_units=None):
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
        if input_units is not None:
            mean, scale = (np.asarray(a, dtype=np.float64) for a in input_units)
            if mean.shape != (n_inputs.pop(),) or mean.shape != scale.shape:
                raise ValueError(
                    "input_units must be (mean, scale) of one value per input."
                )
            input_units = (mean, scale)
        self._models = models
        self._units = input_units
        self._stack = None

    @property
    def models(self):
        """The model of each output, a tuple."""
        return self._models

    @property
    def input_units(self):
        """``(mean, scale)`` of the inputs' standardisation, or None."""
        return self._units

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
        """The models packed for the reproduction (:class:`ModelStack`), on the
        standardised inputs, built once."""
        if self._stack is None:
            self._stack = ModelStack(self.standard_models(), input_units=self._units)
        return self._stack

    def pack(self):
        """Build every packed array now (the stack, the one-sample and one-input
        paths), so that no first call pays for them (a control loop's first
        step). Returns this rule set."""
        stack = self.stack
        if stack.packed.size:
            stack.packed_blend.row()
            stack.packed_blend.line()
            _ = stack.line_row
        return self

    def standard_models(self):
        """The models on the standardised inputs ``z`` (the models themselves
        without ``input_units``)."""
        if self._units is None:
            return self._models
        mean, scale = self._units
        return tuple(inputs_to_standard(m, mean, scale) for m in self._models)

    def standardise(self, X):
        """The inputs ``z = (X - mean) / scale`` on which the stack runs."""
        if self._units is None:
            return X
        mean, scale = self._units
        return (X - mean) / scale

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
        return {"_models": self._models, "_units": self._units}

    def __setstate__(self, state):
        self._models = state["_models"]
        self._units = state.get("_units")
        self._stack = None

    # -- new rule sets --------------------------------------------------------------

    def with_models(self, models):
        """A new rule set of the given models, on these inputs (this one is not
        changed).

        Parameters
        ----------
        models : sequence of Type2FuzzyModel

        Returns
        -------
        rules : RuleSet
        """
        return RuleSet(models, self._units)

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
        rules = RuleSet(models, self._units)
        rules.share_antecedents(self)
        return rules

    def share_antecedents(self, other):
        """Pack this rule set on the antecedent arrays of ``other``'s stack (the
        same rules, other coefficients): :meth:`with_coefficients`. Only the
        coefficients are brought to the standardised inputs; the antecedents are
        ``other``'s."""
        models = self._models
        other.stack.check_same_rules(models)
        if self._units is not None:
            mean, scale = self._units
            models = tuple(
                coefficients_to_standard(model, standard, mean, scale)
                for model, standard in zip(models, other.stack.models, strict=True)
            )
        self._stack = other.stack.with_coefficients(models)

    @classmethod
    def concatenate(cls, rule_sets):
        """One rule set of the models of several, in order (one reproduction pass).

        Parameters
        ----------
        rule_sets : sequence of RuleSet
            On the same inputs; the input units of the first are kept.

        Returns
        -------
        rules : RuleSet
            ``n_outputs`` is the sum of theirs.
        """
        rule_sets = list(rule_sets)
        models = [model for rules in rule_sets for model in rules.models]
        return cls(models, rule_sets[0].input_units)

    # -- reproduction ---------------------------------------------------------------

    def predict(self, X, return_std=False):
        """Outputs of every model, Eqs. (15)-(18), and their bands.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
            Finite inputs (not validated).
        return_std : bool, default=False
            Also return the band of every model: the calibrated one
            (:mod:`~t2fmp_sklearn.fuzzy._band`) where the model has one, else
            ``sqrt(Σ_l μ_l(s) f_l)`` of Eq. (19).

        Returns
        -------
        y : ndarray of shape (n_samples, n_outputs)
        std : ndarray of shape (n_samples, n_outputs), only if ``return_std``
        """
        stack = self.stack
        if not return_std and X.shape[0] == 1:
            row = self.predict_one(X, 0)  # one time step of a control loop
            if row is not None:
                return row[0]
        Z = self.standardise(X)
        if X.shape[0] <= stack.block_rows():
            return self._predict(stack, Z, return_std)
        with single_blas_thread():  # many small products: one BLAS thread
            return self._predict(stack, Z, return_std)

    def _predict(self, stack, Z, return_std):
        """:meth:`predict` on standardised inputs (the thread limit set)."""
        if not return_std:
            return stack.predict_derivatives(Z, 0)[0]
        calibrated = [r for r, m in enumerate(stack.models) if m.band_coef is not None]
        y, gradients, mu = stack.evaluate(Z, 1 if calibrated else 0, memberships=True)
        std = np.sqrt(np.sum(mu * stack.variance, axis=1)).T  # Eq. (19)
        for r in calibrated:
            model = stack.models[r]
            std[:, r] = np.sqrt(
                band_variance(
                    mu[r, : model.n_rules],
                    gradients[:, r],
                    model.band_coef,
                    model.band_conditioning,
                )
            )
        return y, std

    def predict_derivatives(self, X, order=2):
        """Outputs of every model and their derivatives in the inputs, analytic.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
            Finite inputs (not validated).
        order : {0, 1, 2}, default=2
            Highest derivative order.

        Returns
        -------
        derivatives : list of ndarray
            ``Y`` of shape (n_samples, n_outputs), then ``dY`` of shape (n_samples,
            n_outputs, n_inputs) and ``d2Y`` of shape (n_samples, n_outputs,
            n_inputs, n_inputs), up to ``order``.
        """
        stack = self.stack
        if X.shape[0] == 1:
            row = self.predict_one(X, order)  # already in the data's units
            if row is not None:
                return row
        derivatives = stack.predict_derivatives(self.standardise(X), order)
        if self._units is None:
            return derivatives
        # d/ds = d/dz / σ: the chain rule through the standardisation.
        scale = self._units[1]
        if order > 0:
            derivatives[1] = derivatives[1] / scale
        if order > 1:
            derivatives[2] = derivatives[2] / np.outer(scale, scale)
        return derivatives

    def predict_one(self, X, order=0):
        """:meth:`predict_derivatives` of one sample by the one-sample path, or None.

        The path of a control loop's time step (one input, every model on the
        packed path of the blend kernel): the outputs and derivatives in the data's
        units, finite, or None where the path does not apply or gives a value that
        is not finite (then :meth:`predict_derivatives` takes the general path and
        its checks). Nothing is validated.

        Parameters
        ----------
        X : ndarray of shape (1, n_inputs)
        order : {0, 1, 2}, default=0

        Returns
        -------
        derivatives : list of ndarray or None
        """
        row = self.stack.line_row
        if row is None or X.shape[0] != 1:
            return None
        return row.evaluate(float(X[0, 0]), order)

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
        return self.stack.memberships(self.standardise(X))

    def weights_and_outputs(self, X):
        """Memberships, interval weights and outputs of Eq. (18) in one pass.

        For ``X`` of shape (n_samples, n_inputs): the memberships of
        :meth:`memberships`, the weights of :meth:`interval_weights` (order 0)
        and ``y`` of shape (n_samples, n_outputs), :meth:`predict` to rounding.
        """
        Z = self.standardise(X)
        mu, w, _, _ = self.stack.interval_weights(Z, 0)
        return mu, w, weighted_outputs(self.stack, w, Z)

    def interval_weights(self, X, order=0):
        """Memberships and interval weights of Eq. (18), with their derivatives in
        the inputs ``X`` (:func:`~t2fmp_sklearn.fuzzy._blend.interval_weights`).

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_inputs)
        order : {0, 1, 2}, default=0

        Returns
        -------
        memberships : ndarray of shape (n_outputs, n_rules_max, n_samples)
        weights : ndarray of shape (2, n_outputs, n_rules_max, n_samples)
        gradients, hessians : ndarray or None
            In the units of ``X``.
        """
        mu, w, gw, Hw = self.stack.interval_weights(self.standardise(X), order)
        if self._units is not None and order:
            scale = self._units[1]
            gw = gw / scale[:, None]
            if Hw is not None:
                Hw = Hw / np.outer(scale, scale)[:, :, None]
        return mu, w, gw, Hw
