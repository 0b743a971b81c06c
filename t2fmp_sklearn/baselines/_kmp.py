"""Kernelized movement primitives (KMP), the kernel baseline of [1].

KMP learns from a probabilistic *reference database* rather than from the raw
demonstrations: a Gaussian mixture regression (GMR) of the demonstrations gives,
at N reference inputs, a mean and a covariance of the outputs. A kernelized
regression then reproduces this reference and can be adapted to via-points by
editing the database. Notation of [1] (section "Kernelized movement primitives"):

- database ``D = {s_n, μ_n, Σ_n}``, n = 1..N: inputs ``s_n ∈ R^I``, means
  ``μ_n ∈ R^O`` and covariances ``Σ_n ∈ R^(O×O)``;
- kernel ``k(s, s') = exp(−ℓ ‖s − s'‖²)`` (``ℓ`` is ``gamma``), applied to every
  output alike: the block kernel is ``k(s, s') I_O``;
- ``K = [k(s_i, s_j) I_O]`` (NO × NO), ``Σ = blockdiag(Σ_1, ..., Σ_N)``,
  ``μ = [μ_1; ...; μ_N]``, ``k* = [k(s*, s_1) I_O, ..., k(s*, s_N) I_O]``;
- KMP mean ``E[ξ(s*)] = k* (K + λ Σ)^-1 μ``;
- KMP covariance ``D[ξ(s*)] = (N / λ_c) (k(s*, s*) I_O − k* (K + λ_c Σ)^-1 k*ᵀ)``.

Both systems are solved through their Cholesky factors, never through an
explicit inverse. Via-points are new database entries with a small covariance;
a via-point whose input lies within ``via_replace_distance`` of a reference
input replaces that entry ([1], "Trajectory modulation"). The factors are then
updated in O(N²) per via-point: a removed entry by a triangular-pentagonal QR
(LAPACK ``tpqrt``) of the trailing block, an appended entry by bordering.
Superposition fuses several databases with priorities ``γ_u(s)`` summing to 1:
``Σ(s) = (Σ_u (Σ_u / γ_u)^-1)^-1`` and ``μ(s) = Σ(s) Σ_u (Σ_u / γ_u)^-1 μ_u``
([1], "Trajectory superposition").

References
----------
.. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
   primitives", The International Journal of Robotics Research 38(7),
   833-852, 2019.
"""


from numbers import Integral, Real

import numpy as np
from scipy.linalg import cho_solve
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_array, check_is_fitted, validate_data

from ..utils import Interval, StrOptions, _fit_context, check_groups, check_order
from ._gmr import GMRRegressor
from ._kmp_math import (
    _FREE_OUTPUT_VARIANCE,
    _free_output_covariances,
    _upper_cholesky,
    kmp_covariance,
    kmp_derivatives,
    kmp_system,
    reference_inputs,
    update_database,
)

#: Fitted attributes that do not depend on the database.
_FIT_METADATA = ("n_features_in_", "feature_names_in_", "n_outputs_", "n_iter_")


class KMPRegressor(RegressorMixin, BaseEstimator):
    """Kernelized movement primitives (KMP) on a GMR reference trajectory.

    ``fit`` builds the reference database of [1]_: a :class:`GMRRegressor`
    with ``n_components`` components is fitted on the joint data ``[X, y]``
    and evaluated at the reference inputs ``s_n``, giving means ``μ_n`` and
    conditional covariances ``Σ_n``. ``predict`` returns the KMP mean
    ``k* (K + λΣ)^-1 μ`` and, with ``return_std``, the per-output standard
    deviation of the KMP covariance ``(N/λ_c)(k** − k* (K + λ_c Σ)^-1 k*ᵀ)``,
    with the Gaussian kernel ``k(s, s') = exp(−ℓ ‖s − s'‖²)`` on every output
    (``k* = [k(s*, s_n) I_O]``). :meth:`modulate` adapts the trajectory to
    via-points and returns a new fitted estimator; :func:`kmp_superpose`
    fuses several of them with priorities.

    Parameters
    ----------
    n_components : int, default=8
        Number of components of the GMR reference model.
    n_reference : int or None, default=None
        Number N of reference inputs. None: every distinct training input (the
        time grid of demonstrations sampled at common times). An int with one
        input feature: N evenly spaced inputs over the training range; with
        several features: N distinct training inputs at evenly spaced ranks.
        Fit time grows as (N·O)³ and memory as (N·O)² (three N·O × N·O
        matrices of float64 during fit): with several input features and no
        common grid, set it to bound N.
    gamma : float, default=6.0
        Kernel parameter ``ℓ`` of ``k(s, s') = exp(−ℓ ‖s − s'‖²)``, in inverse
        squared input units; the length scale of scikit-learn's ``RBF`` is
        ``1 / sqrt(2ℓ)`` (0.29 s for the default and time in seconds). The
        default is the value of the authors' letter demonstrations (2-s
        strokes sampled at 0.01 s).
    mean_regularization : float, default=1.0
        ``λ`` of the KMP mean (authors' letter demonstrations: 1).
    covariance_regularization : float, default=60.0
        ``λ_c`` of the KMP covariance (authors' letter demonstrations: 60).
    via_covariance : float, default=1e-6
        Default via-point covariance ``ε``, used as ``ε I_O`` by
        :meth:`modulate` (authors' demonstrations: ``1e-6 I``).
    via_replace_distance : float, default=5e-4
        A via-point replaces the nearest reference entry when their inputs are
        at most this (Euclidean) distance apart, and is inserted otherwise
        (the update rule of [1]_; the authors' code uses 5e-4 s). 0 replaces
        only an entry at exactly the same input.
    reg_covar : float, default=1e-6
        ``reg_covar`` of the GMR reference model.
    max_iter : int, default=100
        Maximum EM iterations of the GMR reference model.
    tol : float, default=1e-3
        EM convergence threshold of the GMR reference model.
    n_init : int, default=1
        EM runs of the GMR reference model.
    init_params : {"kmeans", "k-means++", "random", "random_from_data"}, \
            default="kmeans"
        EM initialisation of the GMR reference model.
    random_state : int, RandomState instance or None, default=None
        Seeds the GMR reference model.

    Attributes
    ----------
    reference_model_ : GMRRegressor or None
        The fitted GMR reference model (None for the result of
        :func:`kmp_superpose`).
    reference_inputs_ : ndarray of shape (n_reference, n_features)
        Database inputs ``s_n`` (via-points included after :meth:`modulate`).
    reference_means_ : ndarray of shape (n_reference, n_outputs)
        Database means ``μ_n``.
    reference_covariances_ : ndarray of shape (n_reference, n_outputs, n_outputs)
        Database covariances ``Σ_n``.
    dual_coef_ : ndarray of shape (n_reference, n_outputs)
        ``(K + λΣ)^-1 μ``, one row per database entry.
    mean_cholesky_ : ndarray of shape (n_reference * n_outputs, \
            n_reference * n_outputs)
        Upper Cholesky factor R of ``K + λΣ`` (``RᵀR``), point-major.
    covariance_cholesky_ : ndarray of shape (n_reference * n_outputs, \
            n_reference * n_outputs)
        Upper Cholesky factor of ``K + λ_c Σ``.
    n_iter_ : int
        EM iterations of the GMR reference model.
    n_outputs_ : int
        Number of outputs O.
    n_features_in_ : int
        Number of input features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of features seen during fit, when ``X`` has string column names.

    See Also
    --------
    GMRRegressor : The reference model.
    kmp_superpose : Fuse several KMPs with priority functions.

    Notes
    -----
    Far from every reference input the kernel vanishes, so the mean tends to 0
    and the standard deviation to ``sqrt(N/λ_c)``. The defaults of ``gamma``,
    ``mean_regularization``, ``covariance_regularization``, ``via_covariance``
    and ``via_replace_distance`` are those of the authors' public MATLAB
    demonstrations of [1]_ on the 2Dletters data (robInfLib, ``demo_KMP01``
    and ``demo_KMP02``), which learn positions and velocities with a
    derivative kernel; this estimator learns the given outputs with the plain
    kernel ``k I_O`` of the paper's general formulation. KMP is not invariant
    to the output scale (``λΣ`` is in squared output units, the kernel is
    unitless): the defaults suit outputs of about ten units, as the letters in
    centimetres. ``fit`` accepts ``groups`` and ignores them; there is no
    ``sample_weight``, as the GMR reference has none.

    References
    ----------
    .. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
       primitives", The International Journal of Robotics Research 38(7),
       833-852, 2019.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.baselines import KMPRegressor
    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("G", n_demos=4, n_points=100,
    ...                                  random_state=0)
    >>> kmp = KMPRegressor(n_components=6, random_state=0).fit(X, y)
    >>> kmp.reference_inputs_.shape
    (100, 1)
    >>> via = kmp.modulate([[1.0]], [[0.0, 0.0]], via_covariance=1e-10)
    >>> bool(np.allclose(via.predict([[1.0]]), 0.0, atol=1e-4))
    True
    >>> via.reference_inputs_.shape  # t = 1.0 is on the grid: replaced
    (100, 1)
    """

    _parameter_constraints: dict = {
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "n_reference": [Interval(Integral, 1, None, closed="left"), None],
        "gamma": [Interval(Real, 0.0, None, closed="neither")],
        "mean_regularization": [Interval(Real, 0.0, None, closed="neither")],
        "covariance_regularization": [Interval(Real, 0.0, None, closed="neither")],
        "via_covariance": [Interval(Real, 0.0, None, closed="neither")],
        "via_replace_distance": [Interval(Real, 0.0, None, closed="left")],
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
        n_reference=None,
        gamma=6.0,
        mean_regularization=1.0,
        covariance_regularization=60.0,
        via_covariance=1e-6,
        via_replace_distance=5e-4,
        reg_covar=1e-6,
        max_iter=100,
        tol=1e-3,
        n_init=1,
        init_params="kmeans",
        random_state=None,
    ):
        self.n_components = n_components
        self.n_reference = n_reference
        self.gamma = gamma
        self.mean_regularization = mean_regularization
        self.covariance_regularization = covariance_regularization
        self.via_covariance = via_covariance
        self.via_replace_distance = via_replace_distance
        self.reg_covar = reg_covar
        self.max_iter = max_iter
        self.tol = tol
        self.n_init = n_init
        self.init_params = init_params
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, groups=None):
        """Build the GMR reference database and factorise the KMP systems.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs (time, or any number of input dimensions).
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Outputs.
        groups : array-like of shape (n_samples,), default=None
            Demonstration labels; ignored (accepted so that every baseline is
            fitted with the same call).

        Returns
        -------
        self : KMPRegressor
            The fitted estimator.
        """
        X, y = validate_data(
            self,
            X,
            y,
            multi_output=True,
            y_numeric=True,
            dtype=np.float64,
            ensure_min_samples=2,
        )
        check_groups(groups, X.shape[0])
        Y = y.reshape(y.shape[0], -1)
        self.reference_model_ = GMRRegressor(
            n_components=self.n_components,
            reg_covar=self.reg_covar,
            max_iter=self.max_iter,
            tol=self.tol,
            n_init=self.n_init,
            init_params=self.init_params,
            random_state=check_random_state(self.random_state),
        ).fit(X, Y)
        inputs = reference_inputs(X, self.n_reference)
        means, covariances = self.reference_model_._predict_mean_cov(inputs)
        self.n_iter_ = self.reference_model_.n_iter_
        self.n_outputs_ = Y.shape[1]
        self._y_is_1d = y.ndim == 1
        self._set_database(inputs, means, covariances)
        return self

    def predict(self, X, return_std=False):
        """Predict the KMP mean, and optionally its standard deviation.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs ``s*``.
        return_std : bool, default=False
            Also return the standard deviation of every output, the square root
            of the diagonal of the KMP covariance; costs
            O(n_samples · (N·O)²).

        Returns
        -------
        y_mean : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            ``k* (K + λΣ)^-1 μ``; 1-D when ``y`` was 1-D in ``fit``.
        y_std : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            Only if ``return_std``.
        """
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        if not return_std:
            return self._format(self._predict_mean(X))
        mean, cov = self._predict_mean_cov(X)
        std = np.sqrt(np.maximum(np.diagonal(cov, axis1=1, axis2=2), 0.0))
        return self._format(mean), self._format(std)

    def modulate(self, via_inputs, via_outputs, *, via_covariance=None):
        """Adapt the trajectory to via-points; return a new fitted estimator.

        Every via-point ``(s̄, ξ̄)`` becomes a database entry with mean ``ξ̄``
        and covariance ``Σ̄`` (small: the trajectory then passes through it).
        It replaces the reference entry whose input is nearest to ``s̄`` if
        they are at most ``via_replace_distance`` apart, and is inserted
        otherwise ([1], "Trajectory modulation"). The Cholesky factors are
        updated in O(N²) per via-point instead of being recomputed. This
        estimator is not changed.

        Parameters
        ----------
        via_inputs : array-like of shape (n_via, n_features)
            Inputs ``s̄`` of the via-points (e.g. the via-times).
        via_outputs : array-like of shape (n_via, n_outputs)
            Desired outputs ``ξ̄``. NaN leaves an output free at that via-point:
            it gets the current prediction as mean, no correlation with the
            other outputs and a variance 1e8 times the largest reference
            variance, so it carries no information. A 1-D array is accepted
            when there is a single output.
        via_covariance : float or array-like of shape (n_outputs, n_outputs) \
                or (n_via, n_outputs, n_outputs), default=None
            Covariance ``Σ̄`` of the via-points: a float ``ε`` gives ``ε I_O``;
            None uses ``self.via_covariance``. Matrices must be symmetric
            positive definite.

        Returns
        -------
        modulated : KMPRegressor
            A fitted copy with the via-points in its database.

        Raises
        ------
        ValueError
            If the estimator is not fitted, an input is not finite (NaN is
            allowed in ``via_outputs``), a shape is wrong, a via-point has no
            desired output, two via-points compete for the same reference
            entry or lie within ``via_replace_distance`` of each other, or a
            covariance is not positive definite.
        """
        check_is_fitted(self)
        via_inputs, via_outputs, via_cov = self._check_via_points(
            via_inputs, via_outputs, via_covariance
        )
        via_outputs, via_cov = self._fill_free_outputs(via_inputs, via_outputs, via_cov)
        database, factors = update_database(
            (
                self.reference_inputs_,
                self.reference_means_,
                self.reference_covariances_,
            ),
            (self.mean_cholesky_, self.covariance_cholesky_),
            self._replaced_entries(via_inputs),
            (via_inputs, via_outputs, via_cov),
            gamma=self.gamma,
            regularizations=(self.mean_regularization, self.covariance_regularization),
        )
        return self._with_database(
            database,
            factors=factors,
            reference_model=self.reference_model_,
        )

    def _with_database(self, database, *, factors=(None, None), reference_model=None):
        """A new fitted KMP with this one's parameters and fit metadata, on a database.

        The one constructor of derived estimators (modulation, superposition):
        ``database`` is ``(inputs, means, covariances)``; ``factors`` the Cholesky
        factors of its mean and covariance systems, computed when None.
        """
        derived = clone(self)
        for name in (*_FIT_METADATA, "_y_is_1d"):
            if hasattr(self, name):
                setattr(derived, name, getattr(self, name))
        derived.reference_model_ = reference_model
        derived._set_database(
            *database, mean_factor=factors[0], cov_factor=factors[1]
        )
        return derived

    def _set_database(
        self, inputs, means, covariances, *, mean_factor=None, cov_factor=None
    ):
        """Store a database with its factors (computed if not given)."""
        if mean_factor is None:
            mean_factor = _upper_cholesky(
                kmp_system(inputs, covariances, self.gamma, self.mean_regularization)
            )
        if cov_factor is None:
            cov_factor = _upper_cholesky(
                kmp_system(
                    inputs, covariances, self.gamma, self.covariance_regularization
                )
            )
        self.reference_inputs_ = inputs
        self.reference_means_ = means
        self.reference_covariances_ = covariances
        self.mean_cholesky_ = mean_factor
        self.covariance_cholesky_ = cov_factor
        self.dual_coef_ = cho_solve(
            (mean_factor, False), means.reshape(-1), check_finite=False
        ).reshape(means.shape)

    def predict_derivatives(self, X, order=2):
        """KMP mean and its derivatives in the inputs, analytically.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query inputs.
        order : {0, 1, 2}, default=2

        Returns
        -------
        derivatives : list of ndarray
            ``[Y, dY, d2Y]`` up to ``order``, of shapes (n_samples, n_outputs),
            (n_samples, n_outputs, n_features) and (n_samples, n_outputs,
            n_features, n_features); always 2-D in the outputs.
        """
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return kmp_derivatives(
            X, self.reference_inputs_, self.dual_coef_, self.gamma, check_order(order)
        )

    def _predict_mean(self, X):
        """KMP mean at validated inputs, shape (n_samples, n_outputs)."""
        return rbf_kernel(X, self.reference_inputs_, self.gamma) @ self.dual_coef_

    def _predict_mean_cov(self, X):
        """KMP mean and covariance at validated inputs.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_features)
            Inputs, already validated.

        Returns
        -------
        mean : ndarray of shape (n_samples, n_outputs)
        cov : ndarray of shape (n_samples, n_outputs, n_outputs)
        """
        kernel_rows = rbf_kernel(X, self.reference_inputs_, self.gamma)
        n_reference = self.reference_inputs_.shape[0]
        cov = kmp_covariance(
            kernel_rows,
            self.covariance_cholesky_,
            self.n_outputs_,
            n_reference / self.covariance_regularization,
        )
        return kernel_rows @ self.dual_coef_, cov

    def _fill_free_outputs(self, via_inputs, via_outputs, via_cov):
        """Give the NaN (free) via-outputs the current prediction and no weight."""
        free = np.isnan(via_outputs)
        if not free.any():
            return via_outputs, via_cov
        largest = np.max(np.diagonal(self.reference_covariances_, 0, 1, 2))
        return (
            np.where(free, self._predict_mean(via_inputs), via_outputs),
            _free_output_covariances(via_cov, free, _FREE_OUTPUT_VARIANCE * largest),
        )

    def _check_via_points(self, via_inputs, via_outputs, via_covariance):
        """Validate via-points; return float arrays and covariances (n_via, O, O)."""
        via_inputs = check_array(via_inputs, dtype=np.float64, input_name="via_inputs")
        if via_inputs.shape[1] != self.n_features_in_:
            raise ValueError(
                f"via_inputs has {via_inputs.shape[1]} features, but "
                f"{type(self).__name__} was fitted with {self.n_features_in_}."
            )
        n_via, n_outputs = via_inputs.shape[0], self.n_outputs_
        via_outputs = check_array(
            via_outputs,
            dtype=np.float64,
            ensure_2d=False,
            ensure_all_finite="allow-nan",
            input_name="via_outputs",
        )
        if via_outputs.ndim == 1 and n_outputs == 1:
            via_outputs = via_outputs[:, np.newaxis]
        if via_outputs.shape != (n_via, n_outputs):
            raise ValueError(
                f"via_outputs must have shape ({n_via}, {n_outputs}) (one row per "
                f"via-input, one column per output), got {via_outputs.shape}."
            )
        unconstrained = np.flatnonzero(np.all(np.isnan(via_outputs), axis=1))
        if unconstrained.size:
            raise ValueError(
                f"via-point(s) {unconstrained.tolist()} have no desired output "
                "(all NaN)."
            )
        return (
            via_inputs,
            via_outputs,
            self._check_via_covariance(via_covariance, n_via),
        )

    def _check_via_covariance(self, via_covariance, n_via):
        """Via-point covariances as an array of shape (n_via, n_outputs, n_outputs)."""
        n_outputs = self.n_outputs_
        if via_covariance is None:
            via_covariance = self.via_covariance
        cov = np.asarray(via_covariance, dtype=np.float64)
        if cov.ndim == 0:
            if not (np.isfinite(cov) and cov > 0):
                raise ValueError(
                    f"via_covariance must be positive and finite, got {cov}."
                )
            return np.broadcast_to(
                cov * np.eye(n_outputs), (n_via, n_outputs, n_outputs)
            )
        if cov.shape == (n_outputs, n_outputs):
            cov = np.broadcast_to(cov, (n_via, n_outputs, n_outputs))
        if cov.shape != (n_via, n_outputs, n_outputs):
            raise ValueError(
                f"via_covariance must be a float or of shape ({n_outputs}, "
                f"{n_outputs}) or ({n_via}, {n_outputs}, {n_outputs}), got "
                f"{cov.shape}."
            )
        if not np.all(np.isfinite(cov)) or not np.allclose(cov, np.swapaxes(cov, 1, 2)):
            raise ValueError("via_covariance must be finite and symmetric.")
        try:
            np.linalg.cholesky(cov)
        except np.linalg.LinAlgError as exc:
            raise ValueError("via_covariance must be positive definite.") from exc
        return cov

    def _replaced_entries(self, via_inputs):
        """Database indices replaced by via-points (the update rule of [1]).

        Parameters
        ----------
        via_inputs : ndarray of shape (n_via, n_features)

        Returns
        -------
        replaced : ndarray of shape (n_replaced,)
            Index of the entry each replacing via-point takes over.
        """
        threshold = self.via_replace_distance
        if via_inputs.shape[0] > 1:
            gaps = cdist(via_inputs, via_inputs)
            np.fill_diagonal(gaps, np.inf)
            close = np.argwhere(np.triu(gaps <= threshold))
            if close.size:
                raise ValueError(
                    f"via-points {close[0].tolist()} are within "
                    f"via_replace_distance={threshold} of each other; give one "
                    "via-point per input."
                )
        distance, nearest = cKDTree(self.reference_inputs_).query(via_inputs)
        replaced = nearest[distance <= threshold]
        if np.unique(replaced).size < replaced.size:
            raise ValueError(
                "Several via-points would replace the same reference entry; "
                "space them more than via_replace_distance="
                f"{threshold} from each other's nearest reference input."
            )
        return replaced

    def _format(self, values):
        """Drop the output axis when ``y`` was 1-D in fit."""
        return values[:, 0] if self._y_is_1d else values

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags
