"""KMP superposition: several databases fused with priorities, [1].

``Σ(s) = (Σ_u (Σ_u / γ_u)^-1)^-1`` and ``μ(s) = Σ(s) Σ_u (Σ_u / γ_u)^-1 μ_u`` with
priorities ``γ_u(s)`` summing to 1 ([1], "Trajectory superposition"); then a KMP on
the fused database.

References
----------
.. [1] Y. Huang, L. Rozo, J. Silvério, D. G. Caldwell, "Kernelized movement
   primitives", The International Journal of Robotics Research 38(7),
   833-852, 2019.
"""


import numpy as np
from sklearn.utils.validation import check_array, check_is_fitted

from ._kmp import KMPRegressor
from ._kmp_math import _stable_precisions

# Priorities of a superposition must sum to 1 within this tolerance.
_PRIORITY_SUM_ATOL = 1e-6


def _check_priorities(priorities, X, n_estimators):
    """Priorities ``γ_u(s)`` at the inputs, validated.

    Parameters
    ----------
    priorities : callable or array-like
        ``priorities(X)`` or the values themselves.
    X : ndarray of shape (n_samples, n_features)
        Inputs of the fused database.
    n_estimators : int
        Number U of superposed estimators.

    Returns
    -------
    priorities : ndarray of shape (n_samples, n_estimators)
        Non-negative, each row summing to 1.
    """
    values = priorities(X) if callable(priorities) else priorities
    values = check_array(values, dtype=np.float64, input_name="priorities")
    if values.shape != (X.shape[0], n_estimators):
        raise ValueError(
            f"priorities must have shape ({X.shape[0]}, {n_estimators}) (one row "
            f"per input, one column per estimator), got {values.shape}."
        )
    if np.any(values < 0):
        raise ValueError("priorities must be non-negative.")
    if not np.allclose(values.sum(axis=1), 1.0, rtol=0.0, atol=_PRIORITY_SUM_ATOL):
        raise ValueError("priorities must sum to 1 over the estimators at every input.")
    return values


def kmp_superpose(estimators, priorities, X):
    """Superpose several fitted KMPs with priority functions.

    At every input ``s`` of ``X`` each estimator u predicts a mean ``μ_u(s)``
    and a covariance ``Σ_u(s)`` (its KMP prediction). They are fused with the
    priorities ``γ_u(s)`` (non-negative, summing to 1 over u) into
    ``Σ(s) = (Σ_u (Σ_u/γ_u)^-1)^-1`` and ``μ(s) = Σ(s) Σ_u (Σ_u/γ_u)^-1 μ_u``
    ([1]_, "Trajectory superposition"): a product of Gaussians whose precisions
    are scaled by the priorities, so that where ``γ_u = 1`` the fused reference
    is that of estimator u. A KMP is then fitted on the fused database
    ``{s, μ(s), Σ(s)}``.

    Parameters
    ----------
    estimators : sequence of KMPRegressor
        Fitted estimators with the same inputs and outputs, e.g. the results
        of :meth:`KMPRegressor.modulate` with different via-points.
    priorities : callable or array-like of shape (n_samples, n_estimators)
        ``γ_u(s)``: the values at the rows of ``X``, or a function mapping
        ``X`` to them. Hand-set, as in [1]_.
    X : array-like of shape (n_samples, n_features)
        Inputs of the fused database (e.g. the time grid).

    Returns
    -------
    superposed : KMPRegressor
        Fitted on the fused database, with the hyperparameters of
        ``estimators[0]``; its ``reference_model_`` is None. It can be
        modulated and superposed again.

    Raises
    ------
    ValueError
        If no estimator is given, their inputs or outputs differ, or the
        priorities have the wrong shape, are negative or do not sum to 1.
    TypeError
        If an estimator is not a :class:`KMPRegressor`.

    References
    ----------
    .. [1] Huang et al. 2019, the KMP paper cited by :class:`KMPRegressor`.

    Examples
    --------
    >>> import numpy as np
    >>> from t2fmp_sklearn.baselines import KMPRegressor, kmp_superpose
    >>> t = np.tile(np.linspace(0, 2, 50), 3)[:, None]
    >>> y = np.hstack([np.sin(t), np.cos(t)])
    >>> low = KMPRegressor(n_components=3, random_state=0).fit(t, y)
    >>> high = KMPRegressor(n_components=3, random_state=0).fit(t, y + 5.0)
    >>> grid = t[:50]
    >>> first_half = (grid[:, 0] < 1.0).astype(float)
    >>> both = kmp_superpose([low, high], np.c_[first_half, 1 - first_half], grid)
    >>> start, end = both.predict([[0.2], [1.8]])
    >>> bool(np.allclose(start, low.predict([[0.2]])[0], atol=0.1))
    True
    >>> bool(np.allclose(end, high.predict([[1.8]])[0], atol=0.1))
    True
    """
    estimators = list(estimators)
    if not estimators:
        raise ValueError("kmp_superpose needs at least one estimator.")
    for estimator in estimators:
        if not isinstance(estimator, KMPRegressor):
            raise TypeError(
                f"kmp_superpose superposes KMPRegressor instances, got "
                f"{type(estimator).__name__}."
            )
        check_is_fitted(estimator)
    first = estimators[0]
    shapes = {(est.n_features_in_, est.n_outputs_) for est in estimators}
    if len(shapes) > 1:
        raise ValueError(
            "All estimators must have the same numbers of input features and "
            f"outputs, got (n_features, n_outputs) in {sorted(shapes)}."
        )
    X = check_array(X, dtype=np.float64, input_name="X")
    if X.shape[1] != first.n_features_in_:
        raise ValueError(
            f"X has {X.shape[1]} features, but the estimators were fitted with "
            f"{first.n_features_in_}."
        )
    gammas = _check_priorities(priorities, X, len(estimators))
    predictions = [est.predict_distribution(X) for est in estimators]
    means = np.stack([mean for mean, _ in predictions])
    # (Σ_u/γ_u)^-1 = γ_u Σ_u^-1: zero priorities need no division.
    weighted = gammas.T[:, :, None, None] * _stable_precisions(
        np.stack([cov for _, cov in predictions])
    )
    fused_cov = _stable_precisions(weighted.sum(axis=0))
    fused_mean = np.einsum(
        "nop,np->no", fused_cov, np.einsum("unop,unp->no", weighted, means)
    )
    return first.with_database(
        X, fused_mean, 0.5 * (fused_cov + np.swapaxes(fused_cov, 1, 2))
    )
