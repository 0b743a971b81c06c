"""Fuzzy cluster-based environment classification, Eqs. (26)-(29).

A point cloud ``P = {p_j}`` (a depth scan, an occupancy map) is clustered by
Gustafson-Kessel clustering into ``N_E`` clusters with centres ``e_i`` and
norm-inducing matrices ``A_i`` (Eq. (26)). The distance loss of any position ``p``,

    ``J(p) = Σ_i μ_i(p)^m ‖p - e_i‖²_{A_i}``  (Eq. (28)),

weighs its distances to the centres by its memberships (Eq. (5)); its mean over the
cloud is the dispersion index ``η² = J(P) / N_P`` (Eq. (27)). A position is in the
collision area when its loss is small compared with the cloud's own:

    ``Γ(p) = J(p) / (λ η²)``: ``< 1`` collision, ``= 1`` boundary, ``> 1`` free
    (Eq. (29)), with the gain ``λ`` (2 in the paper) enlarging the collision area.

With the memberships of Eq. (5) the loss has the closed form
``J(p) = (Σ_i D_i^(-1/(m-1)))^(-(m-1))`` with ``D_i = ‖p - e_i‖²_{A_i}`` (a power
mean of the distances, dominated by the nearest cluster), which is what is computed:
it needs no membership array and is exactly zero on a centre.

References
----------
.. [1] R. Babuška, P. J. van der Veen, U. Kaymak, "Improved covariance estimation for
   Gustafson-Kessel clustering", FUZZ-IEEE 2002.
"""

from numbers import Integral, Real

import numpy as np
from sklearn.base import (
    BaseEstimator,
    ClassNamePrefixFeaturesOutMixin,
    TransformerMixin,
)
from sklearn.utils import check_random_state, gen_batches
from sklearn.utils.validation import check_is_fitted, validate_data

from .._fuzzy_math import TINY, cluster_distances, cluster_memberships, fast_power
from ..cluster import GKClustering
from ..utils import (
    Interval,
    StrOptions,
    _check_sample_weight,
    _fit_context,
    single_blas_thread,
)

# Working memory of one chunk of the point-wise computations (distances to every
# cluster and their whitened coordinates): a few MiB keeps the arrays in cache and
# the memory of a 10^6-point cloud linear in the cloud, not in clusters x points.
_CHUNK_BYTES = 4 * 2**20

# Points per cluster that max_samples="auto" clusters (see the class docstring).
_SAMPLES_PER_CLUSTER = 250


def _batches(n_samples, n_clusters, n_features):
    """Row slices of chunks whose cluster-by-point arrays fit in ``_CHUNK_BYTES``."""
    row_bytes = 8 * n_clusters * (n_features + 2)
    return gen_batches(n_samples, max(1, _CHUNK_BYTES // row_bytes))


def loss_from_distances(distances, fuzzifier, axis=-1, overwrite=False):
    """Distance loss ``J = Σ_i μ_i^m D_i`` of Eq. (28) from squared distances.

    With the memberships of Eq. (5) the sum has the closed form ``J = (Σ_i
    D_i^(-q))^(-(m-1))``, ``q = 1/(m-1)``, computed as ``D_min (Σ_i (D_min /
    D_i)^q)^(1-m)``: the ratios lie in (0, 1], so nothing overflows, and a zero
    distance gives ``J = 0`` exactly. The one implementation of the loss, for the
    classifier and for the certification of FMPEC's paths.

    Parameters
    ----------
    distances : ndarray
        Squared norm-induced distances ``D_i``, non-negative, the clusters along
        ``axis``.
    fuzzifier : float
        ``m > 1``.
    axis : int, default=-1
        The axis of the clusters.
    overwrite : bool, default=False
        Work in place in ``distances``.

    Returns
    -------
    loss : ndarray
        The shape of ``distances`` without ``axis``: non-negative losses, at most
        the smallest distance.
    """
    smallest = distances.min(axis=axis, keepdims=True)
    ratio = np.maximum(distances, TINY, out=distances if overwrite else None)
    np.divide(np.maximum(smallest, TINY), ratio, out=ratio)
    exponent = 1.0 / (fuzzifier - 1.0)
    if exponent != 1.0:
        ratio = fast_power(ratio, exponent)
    total = fast_power(ratio.sum(axis=axis), 1.0 - fuzzifier)
    return np.squeeze(smallest, axis=axis) * total


def distance_losses(X, centers, norm_matrices, fuzzifier=2.0):
    """Distance loss ``J(p)`` of Eqs. (26) and (28) for every point.

    ``J(p) = Σ_i μ_i(p)^m ‖p - e_i‖²_{A_i}`` with the memberships ``μ_i`` of
    Eq. (5), computed in chunks so that the memory stays linear in ``n_samples``.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Positions ``p``.
    centers : ndarray of shape (n_clusters, n_features)
        Cluster centres ``e_i``.
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Norm-inducing matrices ``A_i``.
    fuzzifier : float, default=2.0
        ``m > 1``.

    Returns
    -------
    loss : ndarray of shape (n_samples,)
        Non-negative losses; zero exactly on a centre.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.environment import distance_losses
    >>> centers = np.array([[0.0, 0.0], [4.0, 0.0]])
    >>> A = np.stack([np.eye(2), np.eye(2)])
    >>> distance_losses(np.array([[0.0, 0.0], [2.0, 0.0]]), centers, A)
    array([0., 2.])
    """
    n_clusters, n_features = centers.shape
    loss = np.empty(X.shape[0])
    with single_blas_thread():
        for rows in _batches(X.shape[0], n_clusters, n_features):
            distances = cluster_distances(X[rows], centers, norm_matrices)
            loss[rows] = loss_from_distances(
                distances, fuzzifier, axis=0, overwrite=True
            )
    return loss


def _loss_floor(X, n_features, cluster_volume):
    """Smallest ``η²`` used: a cloud of coincident points has ``J(P) = 0``.

    The floor is the squared round-off of the coordinates, ``(1e-12 s)²`` with ``s``
    the largest absolute coordinate, times the unit of the norms (``ρ^(1/d)``), so
    that ``Γ`` stays finite and the collision area shrinks to the points themselves.
    """
    # Column extremes, not |X|: no temporary of the cloud's size.
    scale = max(float(np.max(np.abs(X.min(axis=0)))), float(np.max(X.max(axis=0))))
    scale = scale if scale > 0.0 else 1.0
    return (1e-12 * scale) ** 2 * cluster_volume ** (1.0 / n_features)


def _default_clusterer():
    """The clustering of ``clusterer=None``: ``GKClustering(tol=1e-3,
    max_condition=100)``.

    ``tol``: the decisions of the classifier are the same as with
    :class:`~t2fmp_sklearn.GKClustering`'s ``1e-4``, in about half the iterations.
    ``max_condition``: a cluster is at least ``1 / sqrt(100)`` (a tenth) as thick
    as it is long, so that a flat surface (a wall, a table top, the faces of a
    box) gets a collision slab of thickness proportional to the cluster size;
    with plain G-K's limit (``1e15``) its collision area would be the plane
    itself. Curved surfaces and 2-D regions, whose clusters are rounder, are
    unaffected. ``covariance_blend`` stays 0: it would round every cluster
    towards a sphere of the whole cloud's size.
    """
    return GKClustering(tol=1e-3, max_condition=100.0)


class EnvironmentClassifier(
    ClassNamePrefixFeaturesOutMixin, TransformerMixin, BaseEstimator
):
    """Collision / free classification of positions around a point cloud.

    The fuzzy cluster-based environment classifier of Section III-C of [1]: a
    Gustafson-Kessel clustering of the cloud (Eq. (26)), its mean distance loss
    ``η²`` (Eq. (27)), and for any position ``p̂`` the index
    ``Γ(p̂) = J(p̂) / (λ η²)`` (Eqs. (28)-(29)): below 1 in the collision area, 1 on
    the boundary, above 1 in the free area. Non-convex shapes are followed cluster by
    cluster, and outliers, which are sparser than the cloud, mostly leave the centres
    on the shape.
    Intended for 2-D and 3-D clouds (any dimension works).

    **Sign convention: +1 is free, -1 is collision.** :meth:`predict` returns +1
    where ``Γ >= 1`` (free space, boundary included) and -1 where ``Γ < 1``
    (collision); :meth:`score_samples` returns ``Γ`` (higher is freer) and
    :meth:`decision_function` ``Γ - 1`` (positive in free space). This is the
    *reverse* of scikit-learn's outlier detectors, whose +1 and higher scores mean
    "like the training data" (an inlier). Here the training data is the obstacle,
    and the question asked is whether a robot may go to a position, so "positive"
    means "free". The estimator is therefore not declared an outlier detector
    (no ``OutlierMixin``): it is a transformer (:meth:`transform` gives the fuzzy
    memberships) with ``predict``, ``score_samples`` and ``decision_function``.

    Parameters
    ----------
    n_clusters : int, default=20
        Number of fuzzy clusters ``N_E`` (20 in [1]). More clusters follow the shape
        more closely (thinner collision area around fine detail) at a linear cost.
    clusterer : GKClustering or None, default=None
        The Gustafson-Kessel clustering of the cloud (Eq. (26)); its
        ``fuzzifier`` is the ``m > 1`` of Eqs. (5) and (28), and its
        ``cluster_volume`` scales ``J`` and ``η²`` alike, so that ``Γ`` does not
        depend on it. Its ``n_clusters`` and ``random_state`` are replaced by this
        estimator's. None: ``GKClustering(tol=1e-3, max_condition=100)`` (see
        Notes); a clusterer given here is cloned, never changed, and its
        parameters are searched as ``clusterer__max_condition``, ...
    gain : float, default=2.0
        The gain ``λ > 0`` of Eq. (29) (2 in [1]). The collision area grows with it:
        the boundary is the level set ``J = λ η²``. ``fit`` refuses a gain so
        small (e.g. 5e-324) or so large that ``Γ`` of the cloud's own points
        would overflow or vanish in floating point.
    max_samples : "auto", int or None, default="auto"
        The clustering uses at most this many points, drawn uniformly without
        replacement (with ``random_state``); ``η²`` and every prediction still use
        the whole cloud, in chunks, so memory stays linear in the cloud. ``"auto"``
        is ``250 * n_clusters`` (5000 with the default 20 clusters): a few hundred
        points per cluster fix its centre and covariance. On 50 000-point clouds
        with outliers the free fractions then stay within 2 points of those of a
        clustering of the whole cloud, fitted 6 to 20 times faster. ``None``
        clusters the whole cloud.
    random_state : int, RandomState instance or None, default=None
        Seeds the subsampling and the initialisation of the clustering (one
        random stream, drawn first by the subsampling).

    Attributes
    ----------
    cluster_centers_ : ndarray of shape (n_clusters, n_features)
        Cluster centres ``e_i``, in lexicographic order.
    covariances_ : ndarray of shape (n_clusters, n_features, n_features)
        Regularised fuzzy covariances of the clusters.
    norm_matrices_ : ndarray of shape (n_clusters, n_features, n_features)
        Norm-inducing matrices ``A_i`` of Eq. (26).
    eta2_ : float
        ``η²`` of Eq. (27): the (sample-weighted) mean distance loss of the whole
        training cloud.
    threshold_ : float
        ``λ η²``, the distance loss on the collision boundary.
    max_samples_ : int
        Number of points the clustering used.
    n_iter_ : int
        Iterations of the clustering.
    converged_ : bool
        Whether the clustering met its ``tol`` before its ``max_iter``.
    fuzzifier_ : float
        ``m`` of Eqs. (5) and (28): the clusterer's fuzzifier.
    n_features_in_ : int
        Number of features (dimensions) seen during fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of features seen during fit, when ``X`` has string column names.

    See Also
    --------
    t2fmp_sklearn.GKClustering : The clustering behind the classifier.
    sklearn.mixture.GaussianMixture : A Gaussian-mixture occupancy model.

    Notes
    -----
    The default clusterer (:func:`_default_clusterer`) departs from
    :class:`~t2fmp_sklearn.GKClustering`'s defaults in two settings: a looser
    ``tol`` (the decisions are those of ``1e-4`` in about half the iterations),
    and a condition-number limit ``max_condition=100`` (``β`` of [2]) that keeps
    every cluster at least a tenth as thick as it is long, so that a flat surface
    gets a collision slab, not a collision plane.

    References
    ----------
    .. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives
       for Imitation Learning", IEEE Transactions on Robotics.
    .. [2] R. Babuška, P. J. van der Veen, U. Kaymak, "Improved covariance estimation
       for Gustafson-Kessel clustering", FUZZ-IEEE 2002.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.datasets import make_point_cloud
    >>> from t2fmp_sklearn.environment import EnvironmentClassifier
    >>> cloud = make_point_cloud("ring", 2000, random_state=0)
    >>> env = EnvironmentClassifier(n_clusters=12, random_state=0).fit(cloud)
    >>> env.predict([[0.85, 0.0], [0.0, 0.0], [1.5, 1.5]])  # on the ring, hole, out
    array([-1,  1,  1])
    >>> bool(env.score_samples([[0.85, 0.0]])[0] < 1.0)
    True
    """

    _parameter_constraints: dict = {
        "n_clusters": [Interval(Integral, 1, None, closed="left")],
        "clusterer": [GKClustering, None],
        "gain": [Interval(Real, 0.0, None, closed="neither")],
        "max_samples": [
            StrOptions({"auto"}),
            Interval(Integral, 1, None, closed="left"),
            None,
        ],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_clusters=20,
        *,
        clusterer=None,
        gain=2.0,
        max_samples="auto",
        random_state=None,
    ):
        self.n_clusters = n_clusters
        self.clusterer = clusterer
        self.gain = gain
        self.max_samples = max_samples
        self.random_state = random_state

    def _subsample(self, X, sample_weight, random_state):
        """Points (and weights) the clustering uses: positive weight, at most
        ``max_samples`` of them, drawn uniformly without replacement."""
        index = np.arange(X.shape[0])
        if sample_weight is not None:
            index = np.flatnonzero(sample_weight > 0)  # weight 0 changes nothing
        if index.size < self.n_clusters:
            counted = "" if sample_weight is None else " with positive weight"
            raise ValueError(
                f"n_samples={index.size}{counted} should be >= "
                f"n_clusters={self.n_clusters}."
            )
        max_samples = self.max_samples
        if max_samples == "auto":
            max_samples = _SAMPLES_PER_CLUSTER * self.n_clusters
        if max_samples is not None and index.size > max_samples:
            if max_samples < self.n_clusters:
                raise ValueError(
                    f"max_samples={max_samples} should be >= "
                    f"n_clusters={self.n_clusters}."
                )
            index = np.sort(random_state.choice(index, max_samples, replace=False))
        weights = None if sample_weight is None else sample_weight[index]
        return X[index], weights

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None, sample_weight=None):
        """Cluster the point cloud and compute ``η²``, Eqs. (26)-(27).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            The point cloud, one point per row (2-D or 3-D coordinates); at least
            ``n_clusters`` points.
        y : Ignored
            Not used, present for API consistency.
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative weights of the points in the clustering and in ``η²``.

        Returns
        -------
        self : EnvironmentClassifier
            The fitted classifier.
        """
        X = validate_data(self, X, dtype=np.float64)
        if sample_weight is not None:
            sample_weight = _check_sample_weight(
                sample_weight, X, ensure_non_negative=True
            )
        base = _default_clusterer() if self.clusterer is None else self.clusterer
        clusterer = base.configured(self.n_clusters)
        clusterer.check_init(X.shape[1])
        random_state = check_random_state(self.random_state)
        X_fit, weight_fit = self._subsample(X, sample_weight, random_state)
        result = clusterer.partition(
            X_fit, weight_fit, random_state, subject="EnvironmentClassifier"
        )
        self.cluster_centers_ = result.centers
        self.covariances_ = result.covariances
        self.norm_matrices_ = result.norm_matrices
        self.n_iter_ = result.n_iter
        self.converged_ = result.converged
        self.max_samples_ = X_fit.shape[0]
        self.fuzzifier_ = float(clusterer.fuzzifier)
        # Eq. (27) over the whole cloud, not only the clustered subsample.
        losses = distance_losses(
            X, result.centers, result.norm_matrices, self.fuzzifier_
        )
        eta2 = float(np.average(losses, weights=sample_weight))
        floor = _loss_floor(X, X.shape[1], clusterer.cluster_volume)
        self.eta2_ = max(eta2, floor)
        self.threshold_ = self.gain * self.eta2_
        self._check_threshold(float(np.max(losses)))
        self._n_features_out = self.n_clusters
        return self

    def _check_threshold(self, largest_loss):
        """Refuse a gain for which ``Γ`` of the cloud itself leaves the float range.

        ``Γ = J / (λ η²)``: a ``λ η²`` below the smallest normal float, or for
        which the largest loss of the cloud divided by it overflows, would give
        infinite (free) scores to the cloud's own points; an infinite ``λ η²``
        zero scores everywhere.
        """
        threshold = np.float64(self.threshold_)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            cloud_score = np.float64(largest_loss) / threshold
        if not (np.finfo(np.float64).tiny <= threshold < np.inf) or not np.isfinite(
            cloud_score
        ):
            raise ValueError(
                f"gain={self.gain!r} is out of range for this cloud (η² = "
                f"{self.eta2_:.3g}): the threshold gain * η² = {threshold:.3g} makes "
                "Γ = J / (gain * η²) overflow or vanish on the cloud itself. Use a "
                "gain nearer 1 (the paper's is 2)."
            )

    def _validate_positions(self, X):
        check_is_fitted(self)
        return validate_data(self, X, dtype=np.float64, reset=False)

    def distance_loss(self, X):
        """Distance loss ``J(p̂)`` of each position, Eq. (28).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Positions ``p̂``, in the units of the cloud.

        Returns
        -------
        loss : ndarray of shape (n_samples,)
            ``Σ_i μ_i(p̂)^m ‖p̂ - e_i‖²_{A_i}``, non-negative.
        """
        X = self._validate_positions(X)
        return distance_losses(
            X, self.cluster_centers_, self.norm_matrices_, self.fuzzifier_
        )

    def score_samples(self, X):
        """The classifier ``Γ(p̂) = J(p̂) / (λ η²)`` of Eq. (29); higher is freer.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Positions at which the classifier is evaluated.

        Returns
        -------
        gamma : ndarray of shape (n_samples,)
            ``< 1`` in the collision area, ``1`` on the boundary, ``> 1`` in the
            free area.
        """
        return self.distance_loss(X) / self.threshold_

    def decision_function(self, X):
        """``Γ(p̂) - 1``: negative in the collision area, positive in free space.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Positions, as for :meth:`score_samples`.

        Returns
        -------
        decision : ndarray of shape (n_samples,)
            Zero on the boundary of Eq. (29).
        """
        return self.score_samples(X) - 1.0

    def predict(self, X):
        """Free (+1) or collision (-1) for each position, Eq. (29).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Positions to label.

        Returns
        -------
        labels : ndarray of shape (n_samples,)
            +1 where ``Γ >= 1`` (free area or boundary), -1 where ``Γ < 1``
            (collision area).
        """
        return np.where(self.score_samples(X) >= 1.0, 1, -1)

    def transform(self, X):
        """Fuzzy memberships of each position in the clusters, Eq. (5).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Positions (memberships in the clusters of the fitted cloud).

        Returns
        -------
        memberships : ndarray of shape (n_samples, n_clusters)
            Rows sum to one.
        """
        X = self._validate_positions(X)
        memberships = np.empty((X.shape[0], self.n_clusters))
        with single_blas_thread():
            for rows in _batches(X.shape[0], self.n_clusters, X.shape[1]):
                distances = cluster_distances(
                    X[rows], self.cluster_centers_, self.norm_matrices_
                )
                memberships[rows] = cluster_memberships(distances, self.fuzzifier_).T
        return memberships

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.transformer_tags.preserves_dtype = ["float64"]
        return tags
