"""The base of the estimators whose fitted model is a rule set.

:class:`RuleBasedRegressor` is to the T2FMP, the trajectory modulator, the
superposition and FMPEC what scikit-learn's ``BaseMixture`` is to its mixtures: the
subclasses fit, and state their fitted model (``_set_model``); the base validates
queries and reproduces, once for all of them: ``predict``
(Eqs. (15)-(19), ``return_std``), ``predict_derivatives`` and ``models_``. The
fitted interface that the other packages read (export, the superposition, the
plots) is public:

- ``rules_``: the model, a :class:`~t2fmp_sklearn.fuzzy.RuleSet` (or a value with
  its reproduction methods: a superposition's), whose ``input_units`` are the
  standardisation of the inputs;
- ``n_outputs_`` and ``output_ndim_`` (1 when ``y`` was 1-D, so that ``predict``
  returns 1-D outputs);
- ``transformer_``: None, or the fitted transformer whose outputs the rules
  reproduce (a pose primitive's chart, :mod:`t2fmp_sklearn.orientation`), mapped
  back by ``predict``.
"""

import numpy as np
from sklearn.base import BaseEstimator, MultiOutputMixin, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from ..utils import check_order
from ._ruleset import RuleSet

__all__ = ["RuleBasedRegressor", "RuleSet", "fitted_rules"]


def fitted_rules(estimator):
    """The rule set a fitted estimator reproduces and its output transformer.

    Read through the public interface of the rule-based estimators (``rules_``,
    ``transformer_``; also behind a ``FrozenEstimator``, which exposes its
    estimator's attributes). A pose primitive wrapped in a
    ``TransformedTargetRegressor`` is unwrapped by
    :func:`~t2fmp_sklearn.orientation.pose_primitive_parts` instead.

    Parameters
    ----------
    estimator : object

    Returns
    -------
    rules : RuleSet or None
        None if the estimator has no fitted rule set.
    transformer : fitted transformer or None
    """
    rules = getattr(estimator, "rules_", None)
    if isinstance(rules, RuleSet):
        return rules, getattr(estimator, "transformer_", None)
    return None, None


def _check_finite_result(arrays, X):
    """Raise a ValueError if a reproduction over- or underflowed to non-finite."""
    if not all(np.isfinite(a).all() for a in arrays):
        raise ValueError(
            "The reproduction at some rows of X is not finite in float64: the "
            f"inputs (up to {float(np.max(np.abs(X))):.3g}) lie so far from the "
            "training inputs that their squared distances of Eq. (15), or the "
            "outputs extrapolated there, overflow."
        )


class RuleBasedRegressor(MultiOutputMixin, RegressorMixin, BaseEstimator):
    """Base of the estimators whose fitted model is a rule set.

    Subclasses implement ``fit`` and end it with :meth:`_set_model`; this base gives
    :meth:`predict`, :meth:`predict_derivatives`, ``models_`` and the tags of a
    multi-output regressor. Not an estimator of its own.

    Attributes
    ----------
    rules_ : RuleSet
        The fitted model.
    n_outputs_ : int
        Number of outputs of ``y``.
    output_ndim_ : {1, 2}
        Dimensions of ``y`` at fit: :meth:`predict` returns 1-D outputs for 1.
    transformer_ : transformer or None
        The fitted transformer whose outputs the rules reproduce (a pose
        primitive's), or None.
    """

    def _set_model(self, rules, y, transformer=None):
        """State the fitted model: ``rules_``, the output shape, the transformer.

        Parameters
        ----------
        rules : RuleSet
            The fitted model (or a value with its reproduction methods).
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            The validated outputs of the fit (their shape only).
        transformer : transformer or None, default=None
        """
        self.rules_ = rules
        self.n_outputs_ = 1 if y.ndim == 1 else int(y.shape[1])
        self.output_ndim_ = 1 if y.ndim == 1 else 2
        self.transformer_ = transformer

    @property
    def models_(self):
        """The fitted model of each output, ``list(rules_.models)`` (read-only)."""
        return list(self.rules_.models)

    def predict(self, X, return_std=False):
        """The trajectory at inputs ``X``, Eqs. (15)-(18).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        return_std : bool, default=False
            Also return the standard deviation of each output (the band around
            the trajectory: calibrated, or Eq. (19) as printed). Not for a pose
            primitive: the band of a rotation vector is no band of a quaternion.

        Returns
        -------
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            The outputs (1-D when ``y`` was 1-D at fit).
        std : ndarray of the same shape, only if ``return_std``
        """
        check_is_fitted(self, "rules_")  # the fitted value (cheaper than a scan)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        if return_std and self.transformer_ is not None:
            raise ValueError(
                "return_std=True is not available for a pose primitive; take the "
                "band of the rules' outputs from rules_.predict."
            )
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            result = self.rules_.predict(X, return_std)
        _check_finite_result(result if return_std else [result], X)
        if self.transformer_ is not None:
            return self.transformer_.inverse_transform(result)
        if self.output_ndim_ == 1:
            return (result[0][:, 0], result[1][:, 0]) if return_std else result[:, 0]
        return result

    def predict_derivatives(self, X, order=2):
        """The trajectory and its derivatives in the inputs, analytically.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        order : {0, 1, 2}, default=2
            Highest derivative order.

        Returns
        -------
        derivatives : list of ndarray
            ``[Y, dY, d2Y]`` up to ``order``: ``Y`` of shape (n_samples, n_outputs),
            ``dY[n, r, i] = ∂ξ_r/∂s_i`` of shape (n_samples, n_outputs, n_features)
            and ``d2Y[n, r, i, j] = ∂²ξ_r/∂s_i∂s_j`` of shape (n_samples, n_outputs,
            n_features, n_features) (velocity and acceleration references for a
            time input). Always 2-D in the outputs, also when ``y`` was 1-D. For a
            pose primitive, those of the rules' outputs (positions and rotation
            vectors).
        """
        check_is_fitted(self, "rules_")  # the fitted value (cheaper than a scan)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        order = check_order(order)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            derivatives = self.rules_.predict_derivatives(X, order)
        _check_finite_result(derivatives, X)
        return derivatives
