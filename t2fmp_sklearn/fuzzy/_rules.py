"""The reproduction methods of the estimators whose fitted ``rules_`` is a RuleSet.

:class:`RuleSetMixin` gives ``predict`` (Eqs. (15)-(19)), ``predict_derivatives``
and ``models_`` to the T2FMP and the estimators that wrap one, on top of their
fitted :class:`~t2fmp_sklearn.fuzzy.RuleSet` (:mod:`~t2fmp_sklearn.fuzzy._ruleset`,
imported from here too).
"""

import numpy as np
from sklearn.base import MultiOutputMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from ..utils import check_order
from ._ruleset import RuleSet

__all__ = ["RuleSet", "RuleSetMixin"]


def _check_finite_result(arrays, X):
    """Raise a ValueError if a reproduction over- or underflowed to non-finite."""
    if not all(np.isfinite(a).all() for a in arrays):
        raise ValueError(
            "The reproduction at some rows of X is not finite in float64: the "
            f"inputs (up to {float(np.max(np.abs(X))):.3g}) lie so far from the "
            "training inputs that their squared distances of Eq. (15), or the "
            "outputs extrapolated there, overflow."
        )


class RuleSetMixin(MultiOutputMixin):
    """The reproduction of an estimator whose fitted ``rules_`` is a RuleSet.

    Gives :meth:`predict` (Eqs. (15)-(19)), :meth:`predict_derivatives`, the
    read-only ``models_`` and the tags of a multi-output regressor to the T2FMP and
    the estimators that wrap one. At fit the estimator sets ``rules_``,
    ``n_features_in_`` (through ``validate_data``) and ``_single_output``
    (whether ``y`` was 1-D).
    """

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
            Also return the standard deviation of each output from Eq. (19) (the
            band around the trajectory).

        Returns
        -------
        y : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            The outputs (1-D when ``y`` was 1-D at fit).
        std : ndarray of the same shape, only if ``return_std``
        """
        check_is_fitted(self, "rules_")  # the fitted value (cheaper than a scan)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            result = self.rules_.predict(X, return_std)
        _check_finite_result(result if return_std else [result], X)
        if self._single_output:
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
            time input). Always 2-D in the outputs, also when ``y`` was 1-D.
        """
        check_is_fitted(self, "rules_")  # the fitted value (cheaper than a scan)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        order = check_order(order)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            derivatives = self.rules_.predict_derivatives(X, order)
        _check_finite_result(derivatives, X)
        return derivatives
