"""Fuzzy-clustering mathematics shared by the clustering, the models and the classifier.

The Gustafson-Kessel (G-K) clustering of Eqs. (4)-(7)
(:mod:`t2fmp_sklearn.cluster`), the reproduction of the type-2 fuzzy model
(Eq. (15), :mod:`t2fmp_sklearn.fuzzy`) and the environment classifier
(Eqs. (26)-(29), :mod:`t2fmp_sklearn.environment`) rest on the same operations,
implemented here once, vectorised over samples and clusters, with NumPy alone:

- the standardisation of the data and the check that its units are representable;
- squared norm-induced distances ``D[k, l] = (x_k - c_l)ᵀ A_l (x_k - c_l)``;
- fuzzy memberships from distances, Eq. (5);
- fuzzy covariance matrices, Eq. (7), and their regularisation [1];
- norm-inducing matrices, Eq. (6).

Notation: ``n`` samples of dimension ``d``, ``L`` clusters, fuzzifier ``m > 1``.

Layout. Points enter as ``(n_samples, n_features)``. The public functions return the
usual ``(n_samples, n_clusters)`` layout; every other function works cluster-major,
samples last (``(n_clusters, n_samples)``, or ``(..., n_clusters, n_samples)`` for
several sets of clusters, as :class:`~t2fmp_sklearn.fuzzy.ModelStack` packs its
rules), so that reductions over clusters run along contiguous memory.

Implementation note: a squared distance is a quadratic polynomial of the point, so the
distances of all samples to all clusters are one matrix product between the samples'
quadratic features ``φ(x) = [x_i x_j (i <= j), x_i, 1]`` and per-cluster coefficients;
likewise the weighted moments that give every centre and covariance are one product.

References
----------
.. [1] R. Babuška, P. J. van der Veen, U. Kaymak, "Improved covariance estimation for
   Gustafson-Kessel clustering", FUZZ-IEEE 2002.
"""

from functools import lru_cache

import numpy as np

#: The smallest positive normal float64 (a floor of ratios and totals).
TINY = np.finfo(np.float64).tiny

#: The largest squared distance represented (the largest float64).
DISTANCE_LIMIT = np.finfo(np.float64).max


def standardization(X, sample_weight=None):
    """Weighted mean and scale per feature; constant features get scale one.

    Computed on the data divided by each column's largest magnitude, so that the
    squares of neither tiny (1e-150) nor huge (1e150) values leave float64. A
    feature whose spread is below round-off of its magnitude (``1e-12 |mean|``) is
    constant and left unscaled.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
    sample_weight : ndarray of shape (n_samples,), default=None

    Returns
    -------
    mean : ndarray of shape (n_features,)
    scale : ndarray of shape (n_features,)
        Positive standard deviations.
    """
    peak = np.max(np.abs(X), axis=0)
    peak = np.where(peak > 0.0, peak, 1.0)
    unit = X / peak
    mean = np.average(unit, axis=0, weights=sample_weight)
    spread = np.sqrt(np.average((unit - mean) ** 2, axis=0, weights=sample_weight))
    constant = spread <= 1e-12 * np.abs(mean)
    return mean * peak, np.where(constant, 1.0, spread * peak)


def log_gain(scale):
    """``log det(S)^(2/d)`` of the diagonal ``S = diag(scale)``, overflow-free.

    The one gain of a change of units: squared distances in a norm of determinant
    ``ρ`` (Eq. (6)) scale by ``det(S)^(2/d)`` when the data are divided by ``S``.
    """
    return 2.0 * float(np.mean(np.log(scale)))


def check_representable(scale, what):
    """Raise a ValueError if a feature's spread has no normal float64 square.

    The squared spread is the unit of the covariances of Eq. (7) and of the
    squared distances of Eqs. (4), (15) and (28) in the units of the data; the
    model cannot be stated in those units when it over- or underflows.

    Parameters
    ----------
    scale : ndarray of shape (n_features,)
        Spreads from :func:`standardization`.
    what : str
        The data named in the message ("X", "y").
    """
    info = np.finfo(np.float64)
    with np.errstate(over="ignore", under="ignore"):
        square = scale * scale
    bad = np.flatnonzero(~((square >= info.tiny) & (square <= info.max)))
    if bad.size:
        raise ValueError(
            f"{what} column(s) {bad.tolist()} have a spread (standard deviation) of "
            f"{[float(f'{v:.3g}') for v in scale[bad]]}, whose square (the unit of "
            "the covariances and squared distances of Eqs. (4)-(7)) is not "
            "representable in float64 (spreads from about 1.5e-154 to 1.3e154 "
            f"are); express {what} in other units."
        )


@lru_cache(maxsize=16)
def _triu_layout(n_features):
    """Row and column indices of the upper triangle, and the quadratic-form weights."""
    rows, cols = np.triu_indices(n_features)
    # Off-diagonal products appear twice in a quadratic form.
    weights = np.where(rows == cols, 1.0, 2.0)
    for a in (rows, cols, weights):
        a.setflags(write=False)
    return rows, cols, weights


def fast_power(values, exponent):
    """``values ** exponent`` for non-negative values, with fast paths.

    ``np.power`` costs about ten times a multiplication; the exponents that the
    common fuzzifiers produce (1, 2, 1.5, 0.5, 3) are computed with products and
    square roots instead.

    Parameters
    ----------
    values : ndarray
        Non-negative values.
    exponent : float
        The power.

    Returns
    -------
    power : ndarray
        A new array of the same shape.
    """
    if exponent == 1.0:
        return values.copy()
    if exponent == 2.0:
        return values * values
    if exponent == 0.5:
        return np.sqrt(values)
    if exponent == 1.5:
        return values * np.sqrt(values)
    if exponent == 3.0:
        return values * values * values
    return np.power(values, exponent)


def quadratic_features(X):
    """Quadratic features ``φ(x) = [x_i x_j (i <= j), x_i, 1]``, sample-minor.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Points, preferably centred (the expansion trades a little precision for speed
        when points lie far from the origin relative to the clusters' extent).

    Returns
    -------
    features : ndarray of shape (n_quadratic, n_samples)
        ``n_quadratic = d (d + 1) / 2 + d + 1`` rows: the products in the order of
        ``np.triu_indices(d)``, then the coordinates, then ones.
    """
    n_samples, n_features = X.shape
    rows, cols, _ = _triu_layout(n_features)
    XT = np.ascontiguousarray(X.T)
    features = np.empty((rows.size + n_features + 1, n_samples))
    np.multiply(XT[rows], XT[cols], out=features[: rows.size])
    features[rows.size : rows.size + n_features] = XT
    features[-1] = 1.0
    return features


def quadratic_coefficients(centers, norm_matrices):
    """Coefficients ``q_l`` with ``‖x - c_l‖²_{A_l} = q_l · φ(x)``.

    Parameters
    ----------
    centers : ndarray of shape (n_clusters, n_features)
        Cluster centres, in the coordinates of the features.
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric norm-inducing matrices.

    Returns
    -------
    coefficients : ndarray of shape (n_clusters, n_quadratic)
        Matches :func:`quadratic_features`.
    """
    n_clusters, n_features = centers.shape
    rows, cols, weights = _triu_layout(n_features)
    n_products = rows.size
    coefficients = np.empty((n_clusters, n_products + n_features + 1))
    np.multiply(norm_matrices[:, rows, cols], weights, out=coefficients[:, :n_products])
    Ac = np.einsum("lij,lj->li", norm_matrices, centers)
    np.multiply(Ac, -2.0, out=coefficients[:, n_products:-1])
    coefficients[:, -1] = np.einsum("li,li->l", Ac, centers)
    return coefficients


def moments_to_covariances(moments, n_features):
    """Centres and covariances from weighted moments ``Σ_k w_kl φ(x_k)``.

    ``c_l = Σ w x / Σ w`` (the G-K centre update) and Eq. (7),
    ``F_l = Σ w x xᵀ / Σ w - c_l c_lᵀ``.

    Parameters
    ----------
    moments : ndarray of shape (n_clusters, n_quadratic)
        ``W φᵀ`` for weights ``W`` of shape (n_clusters, n_samples).
    n_features : int
        The dimension ``d``.

    Returns
    -------
    centers : ndarray of shape (n_clusters, n_features)
    covariances : ndarray of shape (n_clusters, n_features, n_features)
    totals : ndarray of shape (n_clusters,)
        ``Σ_k w_kl``.
    """
    rows, cols, _ = _triu_layout(n_features)
    n_products = rows.size
    totals = np.maximum(moments[:, -1], TINY)
    centers = moments[:, n_products : n_products + n_features] / totals[:, None]
    second = np.empty((moments.shape[0], n_features, n_features))
    second[:, rows, cols] = moments[:, :n_products] / totals[:, None]
    second[:, cols, rows] = second[:, rows, cols]
    covariances = second - centers[:, :, None] * centers[:, None, :]
    return centers, covariances, totals


def squared_norm_distances(X, centers, norm_matrices):
    """Squared distances induced by one norm matrix per cluster.

    ``D[k, l] = (x_k - c_l)ᵀ A_l (x_k - c_l)``, the distance of Eqs. (4), (15) and
    (28).

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Points.
    centers : ndarray of shape (n_clusters, n_features)
        Cluster centres ``c_l``.
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric positive (semi-)definite matrices ``A_l``.

    Returns
    -------
    distances : ndarray of shape (n_samples, n_clusters)
        Non-negative squared distances, at most the largest float64.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import squared_norm_distances
    >>> X = np.array([[0.0, 0.0], [1.0, 2.0]])
    >>> A = np.stack([np.eye(2), np.diag([4.0, 1.0])])
    >>> squared_norm_distances(X, np.zeros((2, 2)), A)
    array([[0., 0.],
           [5., 8.]])
    """
    return cluster_distances(X, centers, norm_matrices).T


def cluster_distances(X, centers, norm_matrices):
    """:func:`squared_norm_distances` in the cluster-major layout (n_clusters, n).

    Points and centres are first taken relative to the centres' mean: far from the
    origin (a time stamp of 1.7e9 s, coordinates in a world frame), whitening the
    raw coordinates would cancel most of their digits. Distances beyond the largest
    float64 are returned as that largest value (:data:`DISTANCE_LIMIT`), not as
    infinity, so that ratios of them stay defined.
    """
    origin = centers.mean(axis=0)
    with np.errstate(over="ignore"):
        distances = whitened_distances(
            X - origin, centers - origin, norm_factors(norm_matrices)
        )
    return np.minimum(distances, DISTANCE_LIMIT, out=distances)


def norm_factors(norm_matrices):
    """Factors ``W_l`` with ``A_l = W_l W_lᵀ`` (Cholesky, or eigen for singular ``A``).

    Parameters
    ----------
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric positive semi-definite matrices.

    Returns
    -------
    factors : ndarray of shape (n_clusters, n_features, n_features)
    """
    try:
        return np.linalg.cholesky(norm_matrices)
    except np.linalg.LinAlgError:
        eigenvalues, eigenvectors = np.linalg.eigh(norm_matrices)
        return eigenvectors * np.sqrt(np.maximum(eigenvalues, 0.0))[:, None, :]


def whitened_distances(X, centers, factors):
    """``‖W_lᵀ (x - c_l)‖²`` for all samples and clusters, cluster-major.

    Each whitened coordinate is formed separately, so that a strongly anisotropic
    norm (condition numbers up to 1e15 for flat clusters) loses no precision, unlike
    an expansion of the quadratic form.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_features)
        Points.
    centers : ndarray of shape (n_clusters, n_features)
        Cluster centres.
    factors : ndarray of shape (n_clusters, n_features, n_features)
        ``W_l`` with ``A_l = W_l W_lᵀ``.

    Returns
    -------
    distances : ndarray of shape (n_clusters, n_samples)
    """
    n_clusters, n_features = centers.shape
    projection = factors.transpose(0, 2, 1).reshape(n_clusters * n_features, n_features)
    offsets = np.einsum("lij,lj->li", factors.transpose(0, 2, 1), centers).reshape(-1)
    whitened = projection @ X.T
    whitened -= offsets[:, None]
    whitened *= whitened
    return whitened.reshape(n_clusters, n_features, -1).sum(axis=1)


def fuzzy_memberships(distances, fuzzifier):
    """Fuzzy memberships from squared distances, Eq. (5).

    ``μ_l = 1 / Σ_j (D_l / D_j)^(1/(m-1))``; a point at distance zero of one cluster has
    membership one there and zero elsewhere, and a point at distance zero of several
    clusters shares its membership equally among them (the limit of the formula).
    The ratios are formed against each row's smallest distance, so that neither zero
    distances nor extreme fuzzifiers overflow.

    Parameters
    ----------
    distances : ndarray of shape (n_samples, n_clusters)
        Squared distances ``D``, non-negative.
    fuzzifier : float
        The fuzzifier ``m > 1`` of Eq. (4).

    Returns
    -------
    memberships : ndarray of shape (n_samples, n_clusters)
        Memberships in [0, 1]; each row sums to one.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import fuzzy_memberships
    >>> fuzzy_memberships(np.array([[1.0, 3.0], [0.0, 2.0]]), fuzzifier=2.0)
    array([[0.75, 0.25],
           [1.  , 0.  ]])
    """
    return cluster_memberships(np.ascontiguousarray(distances.T), fuzzifier).T


def cluster_memberships(distances, fuzzifier):
    """:func:`fuzzy_memberships` in the cluster-major layout (n_clusters, n)."""
    return block_memberships(distances, 1.0 / (fuzzifier - 1.0))


def block_memberships(distances, exponent, positive=False):
    """Eq. (5) over the second-to-last axis, for one or several sets of clusters.

    Memberships are ratios to each sample's smallest distance within its set, raised
    to ``exponent = 1/(m - 1)`` and normalised (:func:`membership_ratios`, then
    :func:`normalize_memberships`); a sample at distance zero of some clusters
    shares its membership among exactly those clusters.

    Parameters
    ----------
    distances : ndarray of shape (n_clusters, n_samples) or \
            (n_sets, n_clusters, n_samples)
        Squared distances, cluster-major; ``+inf`` marks a padding cluster (zero
        membership).
    exponent : float or ndarray broadcastable to ``distances``
        ``1 / (m - 1)`` (per set, e.g. of shape (n_sets, 1, 1)).
    positive : bool, default=False
        Every distance is known to be positive (softened memberships, ``D + δ``
        with ``δ > 0``): the floors and the zero-distance case are skipped.

    Returns
    -------
    memberships : ndarray of the shape of ``distances``
        The memberships of a sample in each set sum to one.
    """
    return normalize_memberships(membership_ratios(distances, exponent, positive))


def membership_ratios(distances, exponent, positive=False, overwrite=False):
    """Eq. (5) before its normalisation: ``(D_min / D_l) ** exponent``.

    Proportional to the memberships of :func:`block_memberships` (a sample's
    ratios in a set, divided by their sum, are its memberships), in [0, 1] with a
    one at each sample's nearest cluster: what a quantity that is a ratio of sums
    of memberships (the blend of Eq. (18)) needs, without the normalisation's two
    passes. Parameters as :func:`block_memberships`; ``overwrite`` lets the
    ratios of positive distances take the place of ``distances`` (one array of
    samples × rules fewer).

    Returns
    -------
    ratios : ndarray of the shape of ``distances``
    """
    smallest = distances.min(axis=-2, keepdims=True)
    if positive:  # no zero distance: three passes fewer over the memberships
        ratio = np.divide(smallest, distances, out=distances if overwrite else None)
    else:
        ratio = np.maximum(distances, TINY)
        np.divide(np.maximum(smallest, TINY), ratio, out=ratio)  # in [0, 1]
    if np.ndim(exponent):
        ratio = np.power(ratio, exponent)
    elif exponent != 1.0:
        ratio = fast_power(ratio, exponent)
    exact = None if positive else smallest == 0.0
    if exact is not None and exact.any():
        # Eq. (5)'s special cases: membership only where the distance is exactly zero.
        ratio = np.where(exact, distances == 0.0, ratio)
    return ratio


def normalize_memberships(ratios):
    """The ratios of :func:`membership_ratios` divided by their sum, in place."""
    # One division per sample, not per membership.
    ratios *= 1.0 / ratios.sum(axis=-2, keepdims=True)
    return ratios


def fuzzy_covariances(X, centers, weights):
    """Fuzzy covariance matrices, Eq. (7).

    ``F_l = Σ_k w_kl (x_k - c_l)(x_k - c_l)ᵀ / Σ_k w_kl`` with ``w_kl = μ_kl^m`` (times
    the sample weights, if any).

    Parameters
    ----------
    X, centers : ndarray
        Points (n_samples, n_features) and cluster centres (n_clusters,
        n_features).
    weights : ndarray of shape (n_samples, n_clusters)
        Non-negative weights of each sample in each cluster.

    Returns
    -------
    covariances : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric positive semi-definite matrices (singular for flat clusters: see
        :func:`regularize_covariances`).

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import fuzzy_covariances
    >>> X = np.array([[-1.0, 0.0], [1.0, 0.0]])
    >>> fuzzy_covariances(X, np.zeros((1, 2)), np.ones((2, 1)))
    array([[[1., 0.],
            [0., 0.]]])
    """
    totals = np.maximum(weights.sum(axis=0), TINY)
    diff = X[None, :, :] - centers[:, None, :]
    weighted = diff * np.ascontiguousarray(weights.T)[:, :, None]
    scatter = np.matmul(weighted.transpose(0, 2, 1), diff)
    return scatter / totals[:, None, None]


def regularize_covariances(
    covariances, *, reference_covariance=None, blend=0.0, max_condition=1e15
):
    """Regularised covariances of Babuška, van der Veen and Kaymak [1].

    Two steps: (1) blend each ``F_l`` with a scaled identity,
    ``F ← (1 - γ) F + γ det(F0)^(1/d) I`` where ``F0`` is the covariance of the whole
    data set (skipped when ``γ = 0``); (2) limit the condition number of every matrix
    to ``β`` by raising its eigenvalues to at least ``λ_max / β``. A zero matrix (a
    cluster of duplicated points) becomes a small multiple of the identity, scaled to
    ``F0``, so that every returned matrix is positive definite.

    Parameters
    ----------
    covariances : ndarray of shape (n_clusters, n_features, n_features)
        Fuzzy covariances ``F_l``.
    reference_covariance : ndarray of shape (n_features, n_features), default=None
        ``F0``; sets the scale of the identity blend and of the floor for zero
        matrices. ``None`` uses the identity.
    blend : float, default=0.0
        The weight ``γ`` in [0, 1] of the scaled identity.
    max_condition : float, default=1e15
        The condition-number limit ``β`` (> 1).

    Returns
    -------
    covariances : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric positive definite matrices with condition number at most ``β``.
    eigenvalues : ndarray of shape (n_clusters, n_features)
        Their eigenvalues, ascending.
    eigenvectors : ndarray of shape (n_clusters, n_features, n_features)
        Their eigenvectors (columns), so that ``F = V diag(λ) Vᵀ``.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import regularize_covariances
    >>> flat = np.array([[[1.0, 0.0], [0.0, 0.0]]])
    >>> cov, eigenvalues, _ = regularize_covariances(flat, max_condition=100.0)
    >>> eigenvalues
    array([[0.01, 1.  ]])
    """
    scale = reference_scale(reference_covariance, max_condition)
    return regularized_spectrum(covariances, scale, blend, max_condition)


def regularized_spectrum(covariances, scale, blend, max_condition):
    """:func:`regularize_covariances` with the reference scale already computed."""
    cov = covariances
    if blend > 0.0:
        cov = (1.0 - blend) * cov + (blend * scale) * np.eye(cov.shape[-1])
    eigenvalues, eigenvectors = np.linalg.eigh(cov)
    # A zero (or numerically negative) spectrum gets a floor scaled to the data; any
    # other spectrum is limited in condition number relative to its largest value.
    floor_abs = 1e-12 * scale
    largest = np.maximum(eigenvalues[:, -1], floor_abs)
    floor = np.maximum(largest / max_condition, floor_abs)
    eigenvalues = np.maximum(eigenvalues, floor[:, None])
    cov = np.einsum("lij,lj,lkj->lik", eigenvectors, eigenvalues, eigenvectors)
    return cov, eigenvalues, eigenvectors


def reference_scale(reference_covariance, max_condition=1e15):
    """``det(F0)^(1/d)`` of the condition-limited reference covariance.

    Parameters
    ----------
    reference_covariance : ndarray of shape (n_features, n_features) or None
        The covariance ``F0`` of the whole data set.
    max_condition : float, default=1e15
        Condition-number limit applied to ``F0`` first, so that flat data still give a
        positive scale.

    Returns
    -------
    scale : float
        Positive; 1 for ``None`` or for a zero matrix (constant data).
    """
    if reference_covariance is None:
        return 1.0
    eig = np.linalg.eigvalsh(reference_covariance)
    if not eig[-1] > 0.0:
        return 1.0
    eig = np.maximum(eig, eig[-1] / max_condition)
    return float(np.exp(np.mean(np.log(eig))))


def norm_inducing_matrices(eigenvalues, eigenvectors, cluster_volume=1.0):
    """Norm-inducing matrices of Eq. (6) from eigen-decomposed covariances.

    ``A_l = (ρ_l det F_l)^(1/d) F_l^(-1)``, computed as ``V diag(g / λ) Vᵀ`` with
    ``g = exp((log ρ + Σ log λ) / d)``, which never overflows. The exponent is ``1/d``
    with ``d`` the data dimension (``I + 1`` in the paper), so that ``det A_l = ρ_l``.

    Parameters
    ----------
    eigenvalues : ndarray of shape (n_clusters, n_features)
        Positive eigenvalues of the covariances (see :func:`regularize_covariances`).
    eigenvectors : ndarray of shape (n_clusters, n_features, n_features)
        Matching eigenvectors (columns).
    cluster_volume : float or ndarray of shape (n_clusters,), default=1.0
        The volumes ``ρ_l``.

    Returns
    -------
    norm_matrices : ndarray of shape (n_clusters, n_features, n_features)
        Symmetric positive definite matrices with determinant ``ρ_l``.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.cluster import norm_inducing_matrices
    >>> A = norm_inducing_matrices(np.array([[1.0, 4.0]]), np.eye(2)[None])
    >>> A
    array([[[2. , 0. ],
            [0. , 0.5]]])
    >>> float(np.linalg.det(A[0]))
    1.0
    """
    scaled = _norm_spectrum(eigenvalues, cluster_volume)
    return np.einsum("lij,lj,lkj->lik", eigenvectors, scaled, eigenvectors)


def _norm_spectrum(eigenvalues, cluster_volume):
    """Eigenvalues ``(ρ det F)^(1/d) / λ`` of the norm-inducing matrices."""
    n_features = eigenvalues.shape[1]
    log_volume = np.log(np.broadcast_to(cluster_volume, eigenvalues.shape[:1]))
    gain = np.exp((log_volume + np.log(eigenvalues).sum(axis=1)) / n_features)
    return gain[:, None] / eigenvalues


def norm_factors_from_eigen(eigenvalues, eigenvectors, cluster_volume=1.0):
    """Factors ``W_l = V diag(sqrt(g / λ))`` with ``W_l W_lᵀ = A_l`` of Eq. (6).

    The parameters are those of :func:`norm_inducing_matrices`, of which this is
    the square root that whitens the distances (:func:`whitened_distances`).

    Returns
    -------
    factors : ndarray of shape (n_clusters, n_features, n_features)
    """
    scaled = _norm_spectrum(eigenvalues, cluster_volume)
    return eigenvectors * np.sqrt(scaled)[:, None, :]
