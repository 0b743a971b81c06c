"""Scikit-learn scorers for the trajectory metrics Et, St and Em.

The scorers follow scikit-learn's convention that greater is better: they return
minus the error, so :class:`~sklearn.model_selection.GridSearchCV` maximising the
score minimises Et, St or Em. Split demonstration data with a group splitter
(:class:`~sklearn.model_selection.LeaveOneGroupOut`) so that every test fold holds
whole demonstrations.
"""

import copy

from sklearn.metrics import get_scorer as _sklearn_get_scorer
from sklearn.metrics import make_scorer

from ._trajectory import modulation_error, smoothness, trajectory_error


def _prediction_smoothness(y_true, y_pred):
    """St of the predicted trajectory; ``y_true`` is not used.

    Parameters
    ----------
    y_true : array-like of shape (n_samples, n_outputs)
        Ignored (present for the scorer signature).
    y_pred : array-like of shape (n_samples, n_outputs)
        Predictions for the scored rows, taken as one trajectory in row order.

    Returns
    -------
    st : float
    """
    return smoothness(y_pred)


trajectory_error_scorer = make_scorer(trajectory_error, greater_is_better=False)
trajectory_error_scorer.__doc__ = """Scorer returning minus Et of ``predict(X)``.

The scored rows are compared row by row with ``y_true``, taken as one
demonstration (for demonstrations of equal length this equals Et over several).
"""

smoothness_scorer = make_scorer(_prediction_smoothness, greater_is_better=False)
smoothness_scorer.__doc__ = """Scorer returning minus St of ``predict(X)``.

The scored rows of ``X`` must be one trajectory in time order (one demonstration's
inputs, as in a ``LeaveOneGroupOut`` test fold); ``y_true`` is not used.
"""

_SCORERS = {
    "neg_trajectory_error": trajectory_error_scorer,
    "neg_smoothness": smoothness_scorer,
}


def get_scorer(scoring):
    """Get a scorer by name, including the trajectory scorers of this package.

    Parameters
    ----------
    scoring : str, callable or None
        ``"neg_trajectory_error"`` (minus Et) or ``"neg_smoothness"`` (minus St
        of the predicted trajectory); any other value is passed on to
        :func:`sklearn.metrics.get_scorer`.

    Returns
    -------
    scorer : callable
        The scorer, a fresh copy when ``scoring`` is a name, as in scikit-learn.

    See Also
    --------
    sklearn.metrics.get_scorer : The scikit-learn scorers.

    Notes
    -----
    ``neg_smoothness`` treats the scored rows as one trajectory in time order,
    so use it with splits whose test folds are single, time-ordered
    demonstrations, such as :class:`~sklearn.model_selection.LeaveOneGroupOut`.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.model_selection import LeaveOneGroupOut, cross_val_score
    >>> from sklearn.neighbors import KNeighborsRegressor
    >>> from t2fmp_sklearn.metrics import get_scorer
    >>> t = np.tile(np.linspace(0, 1, 20), 3)[:, None]
    >>> y = np.hstack([t, t ** 2])
    >>> groups = np.repeat([0, 1, 2], 20)
    >>> scores = cross_val_score(KNeighborsRegressor(n_neighbors=2), t, y,
    ...                          groups=groups, cv=LeaveOneGroupOut(),
    ...                          scoring=get_scorer("neg_trajectory_error"))
    >>> bool(np.all(scores <= 0))
    True
    """
    if isinstance(scoring, str) and scoring in _SCORERS:
        return copy.deepcopy(_SCORERS[scoring])
    return _sklearn_get_scorer(scoring)


def _final_modulator(estimator, X):
    """The modulator at the end of ``estimator`` and ``X`` transformed up to it.

    A modulator is recognised by what the score needs of it: its fitted primitive
    (``estimator_``) and its via-points (``via_inputs_``).
    """
    if hasattr(estimator, "steps"):
        X = estimator[:-1].transform(X)
        estimator = estimator[-1]
    if not (hasattr(estimator, "estimator_") and hasattr(estimator, "via_inputs_")):
        raise TypeError(
            "modulation_error_scorer needs a TrajectoryModulator (or a Pipeline "
            f"ending in one), got {type(estimator).__name__}."
        )
    return estimator, X


def modulation_error_scorer(estimator, X, y=None):
    """Minus Em between the modulated and the learned trajectory at ``X``.

    ``-(1/K) Σ_k ‖oξ(k) - mξ(k)‖`` with ``oξ`` the prediction of the fitted primitive
    (``estimator_``) and ``mξ`` the modulator's (section 10 of the paper): greater is
    better, so :class:`~sklearn.model_selection.GridSearchCV` with this scorer finds
    the settings that modulate through the via-points with the least change to the
    learned trajectory. ``y`` is not used (the via-points are met by construction).

    Parameters
    ----------
    estimator : TrajectoryModulator or Pipeline ending in one
        Fitted.
    X : array-like of shape (n_samples, n_features)
        Inputs at which both trajectories are compared.
    y : ignored

    Returns
    -------
    score : float
        ``-Em``, at most 0.

    Examples
    --------
    The via-point at t = 1 s pulls the letter away from its learnt shape, by
    ``Em`` (Eq. (30)):

    >>> from t2fmp_sklearn.datasets import make_letter_demos
    >>> X, y, groups = make_letter_demos("S", n_demos=4, random_state=0)
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.primitives import TrajectoryModulator
    >>> modulator = TrajectoryModulator(
    ...     Type2FuzzyRegressor(6, random_state=0),
    ...     via_inputs=[[1.0]], via_outputs=[[0.0, 0.0]],
    ... ).fit(X, y, groups=groups)
    >>> from t2fmp_sklearn.metrics import modulation_error_scorer
    >>> bool(modulation_error_scorer(modulator, X) < 0)
    True
    """
    modulator, X = _final_modulator(estimator, X)
    original = modulator.estimator_.predict(X)
    return -modulation_error(original, modulator.predict(X))
