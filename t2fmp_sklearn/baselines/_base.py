"""What every baseline regressor shares: fit validation, prediction plumbing, tags.

The baselines (GMR, KMP, ProMP, DMP) are fitted alike, ``fit(X, y, groups)`` on
stacked demonstrations, and predict alike: a mean, with ``return_std`` a
per-output standard deviation, and with :meth:`predict_derivatives` the
analytic input derivatives. One base class holds this plumbing so that each
estimator states only its own mathematics.
"""

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from ..utils import _fit_context, check_groups, check_order, check_via_points


def output_standardization(Y):
    """Offset and scale of outputs: their mean, and their root mean variance.

    Computed without overflow for any finite outputs. Constant outputs get the
    scale 1e-12 of their magnitude (1 if they are all zero), so that dividing
    by it is always defined.

    Parameters
    ----------
    Y : ndarray of shape (n_samples, n_outputs)

    Returns
    -------
    offset : ndarray of shape (n_outputs,)
    scale : float
        Positive and finite.
    """
    peak = np.float64(np.max(np.abs(Y)))
    if peak == 0.0:
        return np.zeros(Y.shape[1]), 1.0
    unit = Y / peak
    offset = np.mean(unit, axis=0)
    spread = np.sqrt(np.mean(np.var(unit, axis=0)))
    scale = peak * max(float(spread), 1e-12)
    return offset * peak, float(scale)


class BaselineRegressor(RegressorMixin, BaseEstimator):
    """Base of the baseline regressors: validation and output formatting.

    Subclasses implement ``_fit(X, Y, groups)`` (validated data, Y 2-D) and
    ``_predict_mean(X)``, ``_predict_mean_std(X)`` and, for
    :meth:`predict_derivatives`, ``_derivatives(X, order)``, all on validated
    inputs and 2-D in the outputs.
    """

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, groups=None):
        """Fit on stacked demonstrations.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs (time, or any number of input dimensions where the method
            allows them).
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Outputs.
        groups : array-like of shape (n_samples,), default=None
            Demonstration labels, for the methods that learn from
            demonstrations one by one (ProMP, DMP); the others accept and
            ignore them, so that every baseline is fitted with the same call.

        Returns
        -------
        self : estimator
            The fitted estimator.
        """
        X, Y, groups = self._validate_fit_data(X, y, groups)
        return self._fit(X, Y, groups)

    def _validate_fit_data(self, X, y, groups):
        """Validated X, Y (2-D) and groups; sets ``n_outputs_``."""
        X, y = validate_data(
            self,
            X,
            y,
            multi_output=True,
            y_numeric=True,
            dtype=np.float64,
            ensure_min_samples=2,
        )
        groups = check_groups(groups, X.shape[0])
        Y = y.reshape(y.shape[0], -1)
        if not np.all(np.isfinite(Y)):
            # An object y with None passes validate_data as NaN.
            raise ValueError(
                "y must contain only finite numbers (no NaN, None or infinity)."
            )
        self.n_outputs_ = Y.shape[1]
        self.output_ndim_ = 1 if y.ndim == 1 else 2
        return X, Y, groups

    def _validate_query(self, X):
        """Check fitted and validate query inputs against the fitted features."""
        check_is_fitted(self)
        return validate_data(self, X, reset=False, dtype=np.float64)

    def predict(self, X, return_std=False):
        """Mean of the method's output distribution, with its spread on demand.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Where to predict.
        return_std : bool, default=False
            Whether to return the per-output standard deviation as well.

        Returns
        -------
        y_mean : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            The mean; without output axis when ``y`` was 1-D in ``fit``.
        y_std : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            Its standard deviation, when ``return_std`` is True.
        """
        X = self._validate_query(X)
        if not return_std:
            return self._format(self._predict_mean(X))
        mean, std = self._predict_mean_std(X)
        return self._format(mean), self._format(std)

    def predict_derivatives(self, X, order=2):
        """The predicted mean and its first and second input derivatives.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Where to differentiate.
        order : {0, 1, 2}, default=2
            How many derivatives besides the mean.

        Returns
        -------
        derivatives : list of ndarray
            The mean (n_samples, n_outputs), its gradient (n_samples,
            n_outputs, n_features) and Hessian (n_samples, n_outputs,
            n_features, n_features), as far as ``order``; the output axis is
            kept also for a 1-D ``y``.
        """
        X = self._validate_query(X)
        return self._derivatives(X, check_order(order))

    def predict_distribution(self, X):
        """The mean and the full covariance of the outputs at ``X``.

        For the methods with a Gaussian predictive distribution (GMR, KMP): the
        reference database of KMP, the fusion of KMP superpositions.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)

        Returns
        -------
        mean : ndarray of shape (n_samples, n_outputs)
        covariance : ndarray of shape (n_samples, n_outputs, n_outputs)
        """
        X = self._validate_query(X)
        return self._predict_mean_cov(X)

    def _predict_mean_cov(self, X):
        raise TypeError(
            f"{type(self).__name__} has no full predictive covariance "
            "(predict_distribution)."
        )

    def _check_via_arrays(self, via_inputs, via_outputs):
        """Validated via-point inputs (n_via, n_features) and outputs (n_via, O):
        :func:`~t2fmp_sklearn.utils.check_via_points`, every via-point asking at
        least one output."""
        if via_inputs is None or via_outputs is None:
            raise ValueError("via_inputs and via_outputs must both be given.")
        return check_via_points(
            via_inputs,
            via_outputs,
            self.n_features_in_,
            self.n_outputs_,
            require_output=True,
        )

    def _format(self, values):
        """Drop the output axis when ``y`` was 1-D in fit."""
        return values[:, 0] if self.output_ndim_ == 1 else values

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags
