"""The parts of a fitted pose primitive: the rules it learnt and its transformer.

A pose primitive is a fitted :class:`~sklearn.compose.TransformedTargetRegressor`
whose regressor has fitted rules (``rules_``, a
:class:`~t2fmp_sklearn.fuzzy.RuleSet`) learnt on the outputs of its transformer (a
:class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`). The wrappers modulate,
blend and regulate those rules in the tangent space and map the result back to poses
through the transformer; this module is the one place that knows the layout.
"""

from ..fuzzy import RuleSet


def pose_primitive_parts(estimator):
    """The rule set that a fitted primitive reproduces and its output transformer.

    Parameters
    ----------
    estimator : fitted estimator
        A T2FMP or a wrapper with ``rules_`` (and, for a wrapper around a pose
        primitive, ``transformer_``), or a fitted ``TransformedTargetRegressor``
        around one (also behind a ``FrozenEstimator``).

    Returns
    -------
    rules : RuleSet or None
        The rules, on the transformed outputs when ``transformer`` is not None;
        None if the estimator has none.
    transformer : fitted transformer or None
        Maps the rules' outputs back to the estimator's (``inverse_transform``);
        None when the rules predict the outputs themselves.

    Examples
    --------
    >>> from sklearn.compose import TransformedTargetRegressor
    >>> from t2fmp_sklearn import Type2FuzzyRegressor
    >>> from t2fmp_sklearn.datasets import make_pose_demos
    >>> from t2fmp_sklearn.orientation import (
    ...     QuaternionTangentSpace, pose_primitive_parts)
    >>> X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    >>> primitive = TransformedTargetRegressor(
    ...     Type2FuzzyRegressor(6, random_state=0),
    ...     transformer=QuaternionTangentSpace([3, 4, 5, 6]), check_inverse=False,
    ... ).fit(X, Y, groups=groups)
    >>> rules, transformer = pose_primitive_parts(primitive)
    >>> rules.n_outputs, type(transformer).__name__
    (6, 'QuaternionTangentSpace')
    """
    rules = getattr(estimator, "rules_", None)
    if isinstance(rules, RuleSet):
        return rules, getattr(estimator, "transformer_", None)
    inner = getattr(getattr(estimator, "regressor_", None), "rules_", None)
    transformer = getattr(estimator, "transformer_", None)
    if isinstance(inner, RuleSet) and hasattr(transformer, "inverse_transform"):
        return inner, transformer
    return None, None
