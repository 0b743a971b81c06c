"""Gustafson-Kessel fuzzy clustering, Eqs. (4)-(7).

G-K clustering [1] is fuzzy c-means with one adaptive norm per cluster: each cluster
``l`` measures distances with ``A_l = (ρ_l det F_l)^(1/d) F_l^(-1)``, so clusters take
the ellipsoidal shape of the data they hold at a fixed volume ``ρ_l``. It is the
antecedent identification of the T2FMP (one clustering per output dimension) and the
basis of the environment classifier.

The alternating optimisation runs on standardised data (zero mean, unit variance per
feature); memberships, and hence every result, are invariant under that affine map
because the volume constraint scales all distances by the same factor. The fitted
centres, covariances and norm matrices are reported in the original units, where they
satisfy Eq. (6) exactly.

References
----------
.. [1] D. E. Gustafson, W. C. Kessel, "Fuzzy clustering with a fuzzy covariance
   matrix", IEEE CDC 1978.
.. [2] R. Babuška, P. J. van der Veen, U. Kaymak, "Improved covariance estimation for
   Gustafson-Kessel clustering", FUZZ-IEEE 2002.
.. [3] R. Varadhan, C. Roland, "Simple and globally convergent methods for
   accelerating the convergence of any EM algorithm", Scandinavian Journal of
   Statistics 35(2), 2008.
"""

import warnings
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np
from sklearn.base import (
    BaseEstimator,
    ClassNamePrefixFeaturesOutMixin,
    ClusterMixin,
    TransformerMixin,
    clone,
)
from sklearn.cluster import kmeans_plusplus
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from .._fuzzy_math import (
    DISTANCE_LIMIT,
    check_representable,
    cluster_distances,
    cluster_memberships,
    fast_power,
    fuzzy_covariances,
    log_gain,
    moments_to_covariances,
    norm_factors_from_eigen,
    norm_inducing_matrices,
    quadratic_coefficients,
    quadratic_features,
    reference_scale,
    regularized_spectrum,
    standardization,
    whitened_distances,
)
from ..utils import (
    Interval,
    StrOptions,
    _check_sample_weight,
    _fit_context,
    check_clustering_samples,
    single_blas_thread,
)


class GKResult(NamedTuple):
    """A fitted G-K partition, in the units of the data it was fitted on.

    Attributes
    ----------
    centers : ndarray of shape (n_clusters, n_features)
        Cluster centres ``c_l``.
    covariances : ndarray of shape (n_clusters, n_features, n_features)
        Regularised fuzzy covariances ``F_l``, Eq. (7).
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Norm-inducing matrices ``A_l``, Eq. (6).
    memberships : ndarray of shape (n_samples, n_clusters)
        Memberships of the training samples, Eq. (5).
    objective : float
        ``J`` of Eq. (4) at the returned partition.
    n_iter : int
        Iterations run (evaluations of the G-K update).
    converged : bool
        Whether the largest membership change fell below ``tol``.
    """

    centers: np.ndarray
    covariances: np.ndarray
    norm_matrices: np.ndarray
    memberships: np.ndarray
    objective: float
    n_iter: int
    converged: bool


def _initial_memberships(Z, n_clusters, fuzzifier, init, sample_weight, random_state):
    """Memberships (n_clusters, n_samples) to start the alternating optimisation."""
    if isinstance(init, str) and init == "random":
        u = random_state.random_sample((n_clusters, Z.shape[0])) + 1e-3
        return u / u.sum(axis=0)
    if isinstance(init, str):  # "k-means++": seeds from scikit-learn, Euclidean norm
        centers, _ = kmeans_plusplus(
            Z, n_clusters, sample_weight=sample_weight, random_state=random_state
        )
    else:
        centers = init
    identity = np.broadcast_to(np.eye(Z.shape[1]), (n_clusters,) + (Z.shape[1],) * 2)
    return cluster_memberships(cluster_distances(Z, centers, identity), fuzzifier)


class _Context(NamedTuple):
    """Constants of one clustering problem on standardised data."""

    features: np.ndarray  # quadratic features, (n_quadratic, n_samples)
    points: np.ndarray  # the standardised data, (n_samples, n_features)
    n_features: int
    sample_weight: np.ndarray | None
    fuzzifier: float
    volume: np.ndarray
    reference_scale: float
    blend: float
    max_condition: float


class _State(NamedTuple):
    """A partition evaluated at given centres and covariances."""

    centers: np.ndarray
    covariances: np.ndarray
    norm_matrices: np.ndarray
    memberships: np.ndarray  # (n_clusters, n_samples)
    objective: float


def _weights(memberships, ctx):
    """``μ^m`` times the sample weights: the weights of Eqs. (4) and (7)."""
    weights = fast_power(memberships, ctx.fuzzifier)
    if ctx.sample_weight is not None:
        weights *= ctx.sample_weight
    return weights


def _moments(weights, ctx):
    """Centres and raw covariances (Eq. (7)) from membership weights, as one vector.

    The moment form ``E[x xᵀ] - c cᵀ`` is one matrix product but carries a round-off
    of order ``eps · E‖x‖²``; for nearly flat clusters that noise would reach the
    smallest eigenvalue and, through the volume normalisation of Eq. (6), the whole
    norm. Those clusters get their covariance recomputed from centred differences.
    """
    centers, covariances, _ = moments_to_covariances(
        weights @ ctx.features.T, ctx.n_features
    )
    eigenvalues = np.linalg.eigvalsh(covariances)
    flat = eigenvalues[:, 0] < 1e-8 * np.abs(eigenvalues[:, -1])
    if flat.any():
        covariances[flat] = fuzzy_covariances(
            ctx.points, centers[flat], weights[flat].T
        )
    return np.concatenate([centers.ravel(), covariances.ravel()])


def _training_distances(centers, norm_matrices, eigenvalues, eigenvectors, ctx):
    """Distances (n_clusters, n_samples) of the training points to every cluster.

    One matrix product with the quadratic features for well-conditioned clusters;
    the expansion loses about ``eps · cond(F)`` in relative precision, so clusters
    of condition number above 1e6 get exact whitened distances instead.
    """
    distances = quadratic_coefficients(centers, norm_matrices) @ ctx.features
    np.maximum(distances, 0.0, out=distances)
    flat = eigenvalues[:, -1] > 1e6 * eigenvalues[:, 0]
    if flat.any():
        factors = norm_factors_from_eigen(
            eigenvalues[flat], eigenvectors[flat], ctx.volume[flat]
        )
        distances[flat] = whitened_distances(ctx.points, centers[flat], factors)
    return distances


def _evaluate(theta, ctx):
    """One G-K iteration from the parameters ``theta`` = (centres, covariances).

    Regularises the covariances [2], forms the norm matrices (Eq. (6)), the
    memberships (Eq. (5)) and the objective ``J`` (Eq. (4)) at ``theta``, and the
    parameters of the next iteration (centre update and Eq. (7)).
    """
    n_clusters = ctx.volume.shape[0]
    d = ctx.n_features
    centers = theta[: n_clusters * d].reshape(n_clusters, d)
    raw = theta[n_clusters * d :].reshape(n_clusters, d, d)
    covariances, eigenvalues, eigenvectors = regularized_spectrum(
        raw, ctx.reference_scale, ctx.blend, ctx.max_condition
    )
    norm_matrices = norm_inducing_matrices(eigenvalues, eigenvectors, ctx.volume)
    distances = _training_distances(
        centers, norm_matrices, eigenvalues, eigenvectors, ctx
    )
    memberships = cluster_memberships(distances, ctx.fuzzifier)
    weights = _weights(memberships, ctx)
    objective = float(np.vdot(weights, distances))
    state = _State(centers, covariances, norm_matrices, memberships, objective)
    return state, _moments(weights, ctx)


#: Factor by which the bound on the SQUAREM step length grows or shrinks.
_STEP_GROWTH = 4.0


def _alternating_optimization(theta, ctx, max_iter, tol, accelerate):
    """The G-K loop, optionally accelerated by SQUAREM [3].

    Plain G-K is a fixed-point iteration ``θ ← G(θ)`` that decreases ``J`` at every
    step (block coordinate descent). Each SQUAREM cycle takes two plain steps, then
    extrapolates along them (step length of the "S3" scheme) and keeps the
    extrapolated point only if it is valid (positive definite covariances) and
    decreases ``J`` below the second plain step; otherwise it continues from the plain
    step. The step length is bounded by a maximum that grows by 4 while it is
    reached and accepted and shrinks by 4 after a rejection (as the reference
    implementation of [3]). Convergence is tested on two consecutive plain steps:
    the largest membership change is below ``tol``. The evaluated state of lowest
    ``J`` is returned, so that stopping at ``max_iter`` evaluations never returns a
    worse partition than an earlier stop would have.

    Returns
    -------
    best : _State
    n_iter : int
        Number of evaluations of ``G`` (plain G-K iterations, or their equivalent).
    converged : bool
    """
    best = None
    n_iter = 0
    converged = False

    def step(point):
        nonlocal best, n_iter
        state, nxt = _evaluate(point, ctx)
        n_iter += 1
        if best is None or state.objective <= best.objective:
            best = state
        return state, nxt

    n_clusters, d = ctx.volume.shape[0], ctx.n_features
    step_max = _STEP_GROWTH
    while n_iter < max_iter:
        first, theta1 = step(theta)
        if n_iter >= max_iter:
            break
        second, theta2 = step(theta1)
        if np.max(np.abs(second.memberships - first.memberships)) < tol:
            converged = True
            break
        theta0, theta = theta, theta2
        if not accelerate or n_iter >= max_iter:
            continue
        r = theta1 - theta0
        v = theta2 - 2.0 * theta1 + theta0
        vv = float(v @ v)
        if vv <= 0.0:
            continue
        # Step length of the "S3" scheme, bounded by an adaptive maximum that grows
        # while the bound is active and accepted and shrinks after a rejection (the
        # safeguards of the reference SQUAREM implementation).
        alpha = max(min(-np.sqrt(float(r @ r) / vv), -1.0), -step_max)
        if alpha == -1.0:  # the plain step: the bound may grow again
            step_max *= _STEP_GROWTH if step_max == 1.0 else 1.0
            continue
        candidate = theta0 - 2.0 * alpha * r + alpha**2 * v
        raw = candidate[n_clusters * d :].reshape(n_clusters, d, d)
        if np.linalg.eigvalsh(raw)[:, 0].min() > 0.0:
            extrapolated, theta3 = step(candidate)
            if extrapolated.objective <= second.objective:
                theta = theta3
                if alpha == -step_max:
                    step_max *= _STEP_GROWTH
                continue
        step_max = max(1.0, step_max / _STEP_GROWTH)
    return best, n_iter, converged


def _standard_context(Z, config, sample_weight):
    """The :class:`_Context` of standardised data ``Z`` for a configuration."""
    reference = np.atleast_2d(
        np.cov(Z, rowvar=False, aweights=sample_weight, bias=True)
    )
    volume = np.asarray(config.cluster_volume, dtype=float)
    return _Context(
        features=quadratic_features(Z),
        points=Z,
        n_features=Z.shape[1],
        sample_weight=sample_weight,
        fuzzifier=float(config.fuzzifier),
        volume=np.broadcast_to(volume, (config.n_clusters,)),
        reference_scale=reference_scale(reference, config.max_condition),
        blend=float(config.covariance_blend),
        max_condition=float(config.max_condition),
    )


def _in_data_units(state, mean, scale):
    """A partition of the standardised data stated in the units of the data.

    ``F = S F_z S`` and ``A = det(S)^(2/d) S^-1 A_z S^-1``, so that Eq. (6) holds for
    the reported matrices; distances scale by ``det(S)^(2/d)``.
    """
    unit_gain = np.exp(log_gain(scale))
    return (
        mean + state.centers * scale,
        state.covariances * np.outer(scale, scale),
        state.norm_matrices * (unit_gain / np.outer(scale, scale)),
        state.objective * unit_gain,
    )


def _partition(X, config, sample_weight, random_state, standardised=False):
    """:func:`gustafson_kessel` of ``X`` with the parameters of ``config``.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
    config : GKClustering
        The parameters (not validated here).
    sample_weight : ndarray of shape (n_samples,) or None
    random_state : int, RandomState instance or None
    standardised : bool, default=False
        ``X`` is already in standardised units (the caller's), where the
        optimisation runs as it is and the result stays.

    Returns
    -------
    result : GKResult
    """
    random_state = check_random_state(random_state)
    if standardised:
        Z = X
    else:
        mean, scale = standardization(X, sample_weight)
        check_representable(scale, "X")
        Z = (X - mean) / scale
    ctx = _standard_context(Z, config, sample_weight)
    init, n_init = config.init, config.n_init
    if not isinstance(init, str):
        init = np.asarray(init, dtype=float)
        if not np.all(np.isfinite(init)):
            raise ValueError("init centres must be finite.")
        init, n_init = (init if standardised else (init - mean) / scale), 1
    best = None
    with single_blas_thread():
        for _ in range(n_init):
            start = _initial_memberships(
                Z, config.n_clusters, ctx.fuzzifier, init, sample_weight, random_state
            )
            theta = _moments(_weights(start, ctx), ctx)
            run = _alternating_optimization(
                theta, ctx, config.max_iter, config.tol, config.accelerate
            )
            if best is None or run[0].objective < best[0].objective:
                best = run
    state, n_iter, converged = best
    # A canonical order (lexicographic in the centres' coordinates, so by time for a
    # time input) makes the result independent of the seeding's cluster order.
    order = np.lexsort(state.centers.T[::-1])
    state = _State(*(field[order] for field in state[:4]), state.objective)
    if standardised:
        centers, covariances, norm_matrices = state[:3]
        objective = state.objective
    else:
        centers, covariances, norm_matrices, objective = _in_data_units(
            state, mean, scale
        )
    return GKResult(
        centers=centers,
        covariances=covariances,
        norm_matrices=norm_matrices,
        memberships=np.ascontiguousarray(state.memberships.T),
        objective=objective,
        n_iter=n_iter,
        converged=converged,
    )


def gustafson_kessel(
    X, n_clusters=8, *, sample_weight=None, random_state=None, **params
):
    """Gustafson-Kessel fuzzy clustering of ``X``, Eqs. (4)-(7).

    The clustering of :class:`GKClustering` as a function of arrays: the parameters
    are validated, the data are not (finite 2-D float input), no warning is given
    and nothing is kept.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Finite data, ``n_samples >= n_clusters``.
    n_clusters : int, default=8
        Number of clusters ``L``.
    sample_weight : ndarray of shape (n_samples,), default=None
        Non-negative weights of the samples in Eqs. (4) and (7).
    random_state : int, RandomState instance or None, default=None
        Seeds the initialisation.
    **params : dict
        The other parameters of :class:`GKClustering` (``fuzzifier``, ``max_iter``,
        ``tol``, ``init``, ``n_init``, ``cluster_volume``, ``covariance_blend``,
        ``max_condition``, ``accelerate``), with its defaults.

    Returns
    -------
    result : GKResult
        Centres, covariances, norm matrices and memberships in the units of ``X``, the
        objective ``J``, the iteration count and the convergence flag of the best run.
        Clusters are ordered lexicographically by their centres (by the first
        feature, then the second, ...).

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import gustafson_kessel
    >>> X = np.r_[np.zeros((20, 2)), np.ones((20, 2))] + 0.01 * np.arange(40)[:, None]
    >>> result = gustafson_kessel(X, 2, random_state=0)
    >>> result.memberships.sum(axis=1)[:3], result.converged
    (array([1., 1., 1.]), True)
    """
    config = GKClustering(n_clusters, **params).configured(n_clusters)
    return _partition(X, config, sample_weight, random_state)


class GKClustering(
    ClassNamePrefixFeaturesOutMixin, TransformerMixin, ClusterMixin, BaseEstimator
):
    """Gustafson-Kessel fuzzy clustering.

    Minimises ``J = Σ_k Σ_l μ_kl^m ‖x_k - c_l‖²_{A_l}`` (Eq. (4) of [1]) by
    alternating memberships (Eq. (5)), centres, fuzzy covariances (Eq. (7)) and
    norm-inducing matrices ``A_l = (ρ det F_l)^(1/d) F_l^(-1)`` (Eq. (6)). Covariances
    are regularised as in [3] (condition-number limit, optional blend with a scaled
    identity), so flat, collinear or duplicated data give finite results.

    It is also the ``clusterer`` of :class:`~t2fmp_sklearn.Type2FuzzyRegressor`
    and :class:`~t2fmp_sklearn.environment.EnvironmentClassifier`: they set its
    ``n_clusters`` and ``random_state`` and run it on their own data, so that every
    G-K parameter, its default and its check are stated here once.

    Parameters
    ----------
    n_clusters : int, default=8
        Number of clusters ``L``.
    fuzzifier : float, default=2.0
        The fuzzifier ``m > 1``; larger values give fuzzier partitions.
    max_iter : int, default=300
        Iteration limit of each run; reaching it raises a ``ConvergenceWarning``.
    tol : float, default=1e-4
        Convergence threshold on the largest change of any membership between two
        iterations.
    init : {"k-means++", "random"} or array-like of shape (n_clusters, n_features), \
            default="k-means++"
        Initialisation: scikit-learn's k-means++ seeding (on the standardised data),
        random memberships, or given initial centres.
    n_init : int, default=1
        Number of runs from different seeds; the one of lowest ``J`` is kept.
    cluster_volume : float, default=1.0
        The cluster volume ``ρ = det A_l`` of Eq. (6). With a common volume the
        memberships do not depend on it; it scales ``J``.
    covariance_blend : float, default=0.0
        Weight ``γ`` in [0, 1] of ``det(F0)^(1/d) I`` blended into each covariance
        (``F0``: covariance of the whole standardised data set) [3].
    max_condition : float, default=1e15
        Condition-number limit ``β`` of each covariance [3].
    accelerate : bool, default=True
        Accelerate the alternating optimisation with SQUAREM [4]: two plain G-K
        steps, an extrapolation along them, kept only if it lowers ``J``. Same fixed
        points as plain G-K in about half the iterations; ``False`` runs the plain
        iteration of [2] (``J`` then decreases at every iteration).
    random_state : int, RandomState instance or None, default=None
        Seeds the initialisation.

    Attributes
    ----------
    cluster_centers_ : ndarray of shape (n_clusters, n_features)
        Centres ``c_l``, ordered lexicographically (by the first feature, then the
        second, ...), so that the labelling does not depend on the seeding.
    covariances_ : ndarray of shape (n_clusters, n_features, n_features)
        Regularised fuzzy covariances ``F_l``.
    norm_matrices_ : ndarray of shape (n_clusters, n_features, n_features)
        Norm-inducing matrices ``A_l`` (determinant ``ρ``).
    labels_ : ndarray of shape (n_samples,)
        Cluster of largest membership of each training sample.
    memberships_ : ndarray of shape (n_samples, n_clusters)
        Memberships of the training samples.
    objective_ : float
        ``J`` at the fitted partition (equals ``-score(X_train)``).
    n_iter_ : int
        Iterations of the best run.
    converged_ : bool
        Whether the best run met ``tol`` before ``max_iter``.
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of features seen during fit, when ``X`` has string column names.

    See Also
    --------
    sklearn.cluster.KMeans : Crisp clustering with a common Euclidean norm.
    sklearn.mixture.GaussianMixture : Probabilistic clustering with full covariances.

    References
    ----------
    .. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives
       for Imitation Learning", IEEE Transactions on Robotics.
    .. [2] D. E. Gustafson, W. C. Kessel, "Fuzzy clustering with a fuzzy covariance
       matrix", IEEE CDC 1978.
    .. [3] R. Babuška, P. J. van der Veen, U. Kaymak, "Improved covariance estimation
       for Gustafson-Kessel clustering", FUZZ-IEEE 2002.
    .. [4] R. Varadhan, C. Roland, "Simple and globally convergent methods for
       accelerating the convergence of any EM algorithm", Scandinavian Journal of
       Statistics 35(2), 2008.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn import GKClustering
    >>> rng = np.random.RandomState(0)
    >>> X = np.vstack([rng.normal(0, [3.0, 0.2], (50, 2)),
    ...                rng.normal(5, [0.2, 3.0], (50, 2))])
    >>> gk = GKClustering(n_clusters=2, random_state=0).fit(X)
    >>> gk.transform(X[:2]).sum(axis=1)
    array([1., 1.])
    >>> np.bincount(gk.labels_)
    array([50, 50])
    """

    _parameter_constraints: dict = {
        "n_clusters": [Interval(Integral, 1, None, closed="left")],
        "fuzzifier": [Interval(Real, 1.0, None, closed="neither")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0.0, None, closed="left")],
        "init": [StrOptions({"k-means++", "random"}), "array-like"],
        "n_init": [Interval(Integral, 1, None, closed="left")],
        "cluster_volume": [Interval(Real, 0.0, None, closed="neither")],
        "covariance_blend": [Interval(Real, 0.0, 1.0, closed="both")],
        "max_condition": [Interval(Real, 1.0, None, closed="neither")],
        "accelerate": ["boolean"],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_clusters=8,
        *,
        fuzzifier=2.0,
        max_iter=300,
        tol=1e-4,
        init="k-means++",
        n_init=1,
        cluster_volume=1.0,
        covariance_blend=0.0,
        max_condition=1e15,
        accelerate=True,
        random_state=None,
    ):
        self.n_clusters = n_clusters
        self.fuzzifier = fuzzifier
        self.max_iter = max_iter
        self.tol = tol
        self.init = init
        self.n_init = n_init
        self.cluster_volume = cluster_volume
        self.covariance_blend = covariance_blend
        self.max_condition = max_condition
        self.accelerate = accelerate
        self.random_state = random_state

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None, sample_weight=None):
        """Cluster ``X``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training data; ``n_samples >= n_clusters``.
        y : Ignored
            Not used, present for API consistency.
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative sample weights.

        Returns
        -------
        self : GKClustering
            The fitted estimator.
        """
        X = validate_data(self, X, dtype=np.float64)
        sample_weight = check_clustering_samples(X, sample_weight, self.n_clusters)
        self.check_init(X.shape[1])
        result = self.partition(X, sample_weight, self.random_state)
        self.cluster_centers_ = result.centers
        self.covariances_ = result.covariances
        self.norm_matrices_ = result.norm_matrices
        self.memberships_ = result.memberships
        self.labels_ = np.argmax(result.memberships, axis=1)
        self.objective_ = result.objective
        self.n_iter_ = result.n_iter
        self.converged_ = result.converged
        self._n_features_out = self.n_clusters
        return self

    def configured(self, n_clusters):
        """A copy of this configuration, validated, with ``n_clusters`` clusters.

        For the estimators that take a GKClustering as their ``clusterer``
        parameter (their sub-estimator): the number of clusters is theirs (their
        main parameter, which they validate), the rest of the configuration is
        validated here once, and the copy runs on their data with
        :meth:`partition`. This estimator is not changed.

        Parameters
        ----------
        n_clusters : int

        Returns
        -------
        clusterer : GKClustering
            Unfitted.
        """
        self._validate_params()
        return clone(self).set_params(n_clusters=n_clusters)

    def check_init(self, n_features):
        """Raise a ValueError if given initial centres do not fit the data."""
        if isinstance(self.init, str):
            return
        shape = np.shape(self.init)
        if shape != (self.n_clusters, n_features):
            raise ValueError(
                f"init centres must have shape ({self.n_clusters}, {n_features}), "
                f"got {shape}."
            )

    def partition(
        self,
        X,
        sample_weight=None,
        random_state=None,
        *,
        subject=None,
        standardised=False,
    ):
        """The G-K partition of validated data with this configuration.

        Runs the alternating optimisation with every parameter of this estimator
        (``random_state`` given, not the parameter's) without validating them or
        the data, and gives the ``ConvergenceWarning`` of a run that stopped at
        ``max_iter``. This estimator is not changed.

        Parameters
        ----------
        X : ndarray of shape (n_samples, n_features)
            Finite data, ``n_samples >= n_clusters``.
        sample_weight : ndarray of shape (n_samples,), default=None
            Non-negative weights, at least ``n_clusters`` of them positive.
        random_state : int, RandomState instance or None, default=None
            Seeds the initialisation.
        subject : str, default=None
            What the clustering is for, named in the warning (``"output 1 of
            Type2FuzzyRegressor"``); None for this estimator's own fit.
        standardised : bool, default=False
            ``X`` is already standardised by the caller (the fuzzy regressor
            standardises its data once, for every step of the identification):
            the optimisation runs on it as it is and the partition is returned
            in its units. Otherwise ``X`` is standardised here and the partition
            returned in the units of ``X``.

        Returns
        -------
        result : GKResult
        """
        result = _partition(X, self, sample_weight, random_state, standardised)
        if not result.converged:
            what = "GKClustering" if subject is None else f"The clustering of {subject}"
            warnings.warn(
                f"{what} did not converge in max_iter={self.max_iter} iterations "
                f"(tol={self.tol}); increase max_iter or tol.",
                ConvergenceWarning,
                stacklevel=3,
            )
        return result

    def _memberships(self, X):
        """Memberships (n_clusters, n_samples) and distances of validated ``X``."""
        distances = cluster_distances(X, self.cluster_centers_, self.norm_matrices_)
        if np.any(distances >= DISTANCE_LIMIT):  # the ratios of Eq. (5) are lost
            raise ValueError(
                "X holds points so far from the clusters (up to "
                f"{float(np.max(np.abs(X))):.3g}) that their squared distances "
                "overflow float64."
            )
        return cluster_memberships(distances, self.fuzzifier), distances

    def transform(self, X):
        """Fuzzy memberships of ``X`` in each cluster, Eq. (5).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Points, in the units of the training data.

        Returns
        -------
        memberships : ndarray of shape (n_samples, n_clusters)
            Rows sum to one.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return np.ascontiguousarray(self._memberships(X)[0].T)

    def fit_transform(self, X, y=None, sample_weight=None):
        """Fit, then return the memberships of the training samples.

        Parameters
        ----------
        X, y, sample_weight
            As for :meth:`fit`.

        Returns
        -------
        memberships : ndarray of shape (n_samples, n_clusters)
            Rows sum to one.
        """
        return self.fit(X, sample_weight=sample_weight).memberships_.copy()

    def predict(self, X):
        """Cluster of largest membership (smallest norm-induced distance).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Points, as for :meth:`transform`.

        Returns
        -------
        labels : ndarray of shape (n_samples,)
            Cluster index of each point.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return np.argmax(self._memberships(X)[0], axis=0)

    def score(self, X, y=None, sample_weight=None):
        """Minus the objective ``J`` of Eq. (4) on ``X`` (higher is better).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Points at which the objective is taken.
        y : None
            Ignored (the scikit-learn signature).
        sample_weight : array-like of shape (n_samples,), default=None
            The weights ``w_k`` of the points, non-negative.

        Returns
        -------
        score : float
            ``-Σ_k w_k Σ_l μ_kl^m ‖x_k - c_l‖²_{A_l}``.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        memberships, distances = self._memberships(X)
        losses = np.sum(fast_power(memberships, self.fuzzifier) * distances, axis=0)
        if sample_weight is not None:
            sample_weight = _check_sample_weight(
                sample_weight, X, ensure_non_negative=True
            )
            losses = losses * sample_weight
        return -float(np.sum(losses))

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.transformer_tags.preserves_dtype = ["float64"]
        return tags
