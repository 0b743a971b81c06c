"""Gaussian mixture regression (GMR), the probabilistic baseline of [1] and [2].

A Gaussian mixture model is fitted to the joint data ``d = [s; ξ]`` (inputs s,
outputs ξ), then conditioned on the inputs. Notation, per component k of K:

- ``π_k``: mixing weight; ``μ_k = [μ_k^s; μ_k^ξ]``: mean;
  ``Σ_k = [[Σ_k^ss, Σ_k^sξ], [Σ_k^ξs, Σ_k^ξξ]]``: covariance;
- ``h_k(s) ∝ π_k N(s; μ_k^s, Σ_k^ss)``: responsibility of component k for the
  input s, normalised over k;
- ``m_k(s) = μ_k^ξ + Σ_k^ξs (Σ_k^ss)^-1 (s − μ_k^s)``: conditional mean and
  ``Σ_k^ξ|s = Σ_k^ξξ − Σ_k^ξs (Σ_k^ss)^-1 Σ_k^sξ``: conditional covariance;
- prediction ``m(s) = Σ_k h_k(s) m_k(s)`` with covariance (law of total variance)
  ``Σ(s) = Σ_k h_k(s) (Σ_k^ξ|s + m_k m_kᵀ) − m mᵀ``.

The conditioning and the prediction are :mod:`~t2fmp_sklearn.baselines._gmr_math`
(NumPy alone, shared with the exported GMR).

References
----------
.. [1] S. Calinon, F. Guenter, A. Billard, "On learning, representing, and
   generalizing a task in a humanoid robot", IEEE Transactions on Systems, Man,
   and Cybernetics, Part B 37(2), 2007.
.. [2] H. G. Sung, "Gaussian mixture regression and classification", PhD thesis,
   Rice University, 2004.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state

from ..utils import Interval, StrOptions
from ._base import BaselineRegressor
from ._gmr_math import (
    condition_gaussians,
    full_covariances,
    gmr_derivatives,
    gmr_predict,
)


class GMRRegressor(BaselineRegressor):
    """Gaussian mixture regression (GMR).

    Fits a :class:`~sklearn.mixture.GaussianMixture` to the joint data
    ``[X, y]`` and predicts the conditional mean of the outputs given the
    inputs [1]_, [2]_: the responsibility-weighted mean of the components'
    linear conditional means, ``m(s) = Σ_k h_k(s) m_k(s)`` with
    ``h_k(s) ∝ π_k N(s; μ_k^s, Σ_k^ss)`` and
    ``m_k(s) = μ_k^ξ + Σ_k^ξs (Σ_k^ss)^-1 (s − μ_k^s)``. With ``return_std``
    it also returns the per-output standard deviation of the conditional
    mixture (law of total variance). This is the GMR baseline of the T2FMP
    paper's comparisons, and the reference model of :class:`KMPRegressor`.

    Parameters
    ----------
    n_components : int, default=8
        Number of mixture components K (8 in the letter experiments of the
        T2FMP paper and in the KMP demonstrations).
    covariance_type : {"full", "tied", "diag", "spherical"}, default="full"
        Covariance structure of the joint components, as in
        :class:`~sklearn.mixture.GaussianMixture`. Only "full" and "tied"
        couple inputs and outputs; with "diag" or "spherical" every component
        predicts its constant output mean.
    reg_covar : float, default=1e-6
        Non-negative value added to the diagonal of every joint covariance,
        which keeps the conditioning well defined for flat or duplicated data.
    max_iter : int, default=100
        Maximum number of EM iterations.
    tol : float, default=1e-3
        EM convergence threshold on the lower bound of the log-likelihood.
    n_init : int, default=1
        Number of EM runs; the best is kept.
    init_params : {"kmeans", "k-means++", "random", "random_from_data"}, \
            default="kmeans"
        Initialisation of the EM, as in :class:`~sklearn.mixture.GaussianMixture`.
    random_state : int, RandomState instance or None, default=None
        Seeds the initialisation.

    Attributes
    ----------
    gmm_ : sklearn.mixture.GaussianMixture
        The mixture fitted on ``[X, y]`` (inputs first).
    conditional_ : ConditionalGaussians
        The mixture conditioned on the inputs (marginal input Gaussians,
        regression matrices and conditional covariances of every component).
    n_iter_ : int
        EM iterations of the best run.
    converged_ : bool
        Whether the best EM run converged.
    n_outputs_ : int
        Number of output columns of ``y``.
    n_features_in_ : int
        Number of input features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of features seen during fit, when ``X`` has string column names.

    See Also
    --------
    KMPRegressor : Kernelized movement primitives on a GMR reference.
    sklearn.mixture.GaussianMixture : The joint density model.

    Notes
    -----
    :class:`~sklearn.mixture.GaussianMixture` takes no sample weights, so
    neither does this estimator. ``fit`` accepts ``groups`` (the
    demonstration labels) and ignores them, so that every baseline is called
    alike. A single component gives ordinary least squares of ``y`` on ``X``
    (for ``reg_covar=0``).

    References
    ----------
    .. [1] S. Calinon, F. Guenter, A. Billard, "On learning, representing, and
       generalizing a task in a humanoid robot", IEEE Transactions on Systems,
       Man, and Cybernetics, Part B 37(2), 2007.
    .. [2] H. G. Sung, "Gaussian mixture regression and classification", PhD
       thesis, Rice University, 2004.

    Examples
    --------
    >>> from t2fmp_sklearn.baselines import GMRRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("G", n_demos=4, random_state=0)
    >>> gmr = GMRRegressor(n_components=8, random_state=0).fit(X, y)
    >>> mean, std = gmr.predict(X[:200], return_std=True)
    >>> mean.shape, std.shape
    ((200, 2), (200, 2))
    """

    _parameter_constraints: dict = {
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "covariance_type": [StrOptions({"full", "tied", "diag", "spherical"})],
        "reg_covar": [Interval(Real, 0.0, None, closed="left")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0.0, None, closed="left")],
        "n_init": [Interval(Integral, 1, None, closed="left")],
        "init_params": [
            StrOptions({"kmeans", "k-means++", "random", "random_from_data"})
        ],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_components=8,
        *,
        covariance_type="full",
        reg_covar=1e-6,
        max_iter=100,
        tol=1e-3,
        n_init=1,
        init_params="kmeans",
        random_state=None,
    ):
        self.n_components = n_components
        self.covariance_type = covariance_type
        self.reg_covar = reg_covar
        # The EM's stopping rule, then its initialisation.
        self.max_iter, self.tol = max_iter, tol
        self.n_init = n_init
        self.init_params = init_params
        self.random_state = random_state

    def _fit(self, X, Y, groups):
        """Fit the Gaussian mixture on the joint data ``[X, Y]``."""
        self.gmm_ = GaussianMixture(
            n_components=self.n_components,
            covariance_type=self.covariance_type,
            reg_covar=self.reg_covar,
            max_iter=self.max_iter,
            tol=self.tol,
            n_init=self.n_init,
            init_params=self.init_params,
            random_state=check_random_state(self.random_state),
        ).fit(np.hstack([X, Y]))
        self.conditional_ = condition_gaussians(
            self.gmm_.weights_,
            self.gmm_.means_,
            full_covariances(self.gmm_),
            X.shape[1],
        )
        self.n_iter_ = self.gmm_.n_iter_
        self.converged_ = self.gmm_.converged_
        return self

    def _predict_mean(self, X):
        """Conditional mean ``m(s)`` at validated inputs."""
        return gmr_predict(X, self.conditional_)

    def _predict_mean_std(self, X):
        """Conditional mean and the square root of the diagonal of ``Σ(s)``."""
        mean, var = gmr_predict(X, self.conditional_, return_var=True)
        return mean, np.sqrt(np.maximum(var, 0.0))

    def _derivatives(self, X, order):
        """Analytic derivatives of ``m(s)`` (:func:`gmr_derivatives`)."""
        return gmr_derivatives(X, self.conditional_, order)

    def _predict_mean_cov(self, X):
        """Mean (n_samples, n_outputs) and full covariance (n_samples,
        n_outputs, n_outputs) of the conditional mixture at validated inputs
        (the reference database of :class:`KMPRegressor`)."""
        return gmr_predict(X, self.conditional_, return_cov=True)
