"""The parts of a fitted pose primitive: the rules it learnt and its transformer.

A pose primitive is a fitted :class:`~sklearn.compose.TransformedTargetRegressor`
whose regressor has fitted rules (``rules_``, a
:class:`~t2fmp_sklearn.fuzzy.RuleSet`) learnt on the outputs of its transformer (a
:class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`). The wrappers modulate,
blend and regulate those rules in the tangent space and map the result back to poses
through the transformer; this module is the one place that knows the layout.
"""

import numpy as np
from sklearn.base import clone
from sklearn.compose import TransformedTargetRegressor

from ..fuzzy import RuleSet, fitted_rules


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
    rules, transformer = fitted_rules(estimator)
    if rules is not None:
        return rules, transformer
    inner = getattr(getattr(estimator, "regressor_", None), "rules_", None)
    transformer = getattr(estimator, "transformer_", None)
    if isinstance(inner, RuleSet) and hasattr(transformer, "inverse_transform"):
        return inner, transformer
    return None, None


def model_outputs(transformer, outputs):
    """Outputs (via-points, keypoints; NaN = free) in the space of the rules.

    Parameters
    ----------
    transformer : fitted transformer or None
        From :func:`pose_primitive_parts`; None leaves the outputs as they are.
    outputs : ndarray of shape (n_points, n_outputs)
        Poses, NaN where a coordinate is free (a quaternion free whole).

    Returns
    -------
    model_outputs : ndarray of shape (n_points, n_model_outputs)
        For a :class:`QuaternionTangentSpace`, the positions and the rotation
        vectors that the rules must meet for the poses to be met exactly.
    """
    if transformer is None or len(outputs) == 0:
        return outputs if transformer is None else np.empty((0, _width(transformer)))
    partial = getattr(transformer, "transform_partial", None)
    if partial is not None:
        return partial(outputs)
    if np.isnan(outputs).any():
        raise ValueError(
            f"{type(transformer).__name__} cannot leave coordinates free: give "
            "every coordinate of the via-points."
        )
    return transformer.transform(outputs)


def _width(transformer):
    """Number of outputs of the rules behind a transformer."""
    return int(transformer.n_features_out_)


def common_transformer(candidates, y):
    """The transformer that every candidate's rules share, or None for none.

    Candidates blended by a superposition must predict their rules' outputs in
    one space: either none has a transformer, or all have one that maps the
    training outputs ``y`` alike (for :class:`QuaternionTangentSpace`, the same
    reference rotation).

    Parameters
    ----------
    candidates : list of fitted estimators
    y : ndarray of shape (n_samples, n_outputs)
        The training outputs.

    Returns
    -------
    transformer : fitted transformer or None

    Raises
    ------
    ValueError
        If some candidates have a transformer and others not, or they differ.
    """
    transformers = [pose_primitive_parts(c)[1] for c in candidates]
    if all(t is None for t in transformers):
        return None
    if any(t is None for t in transformers):
        raise ValueError(
            "Either every candidate predicts poses through a transformer (a "
            "TransformedTargetRegressor, or a wrapper around one) or none does."
        )
    first = transformers[0].transform(y)
    for transformer in transformers[1:]:
        if not np.allclose(transformer.transform(y), first, rtol=0.0, atol=1e-12):
            raise ValueError(
                "The candidates' transformers map the outputs differently (for "
                "QuaternionTangentSpace: other reference rotations); fit them on "
                "the same demonstrations."
            )
    return transformers[0]


def fit_pose_primitive(estimator, X, y, groups):
    """Fit a pose primitive and split off its position columns (for FMPEC).

    Parameters
    ----------
    estimator : estimator
        A ``TransformedTargetRegressor`` around a T2FMP with a
        :class:`QuaternionTangentSpace` (anything else is returned as it is).
    X, y, groups : the demonstrations, ``y`` the pose table.

    Returns
    -------
    primitive : fitted TransformedTargetRegressor or None
        None when ``estimator`` is not a pose primitive.
    regressor : estimator
        The estimator that learns the positions (the pose primitive's regressor).
    positions : ndarray of shape (n_samples, n_positions)
        The position columns of ``y`` (``y`` itself for no pose primitive).
    """
    if not isinstance(estimator, TransformedTargetRegressor):
        return None, estimator, y
    primitive = clone(estimator).fit(X, y, groups=groups)
    columns = getattr(primitive.transformer_, "passthrough_columns_", None)
    if columns is None:
        raise TypeError(
            "A pose primitive's transformer must name its position columns "
            "(passthrough_columns_), as QuaternionTangentSpace does; got "
            f"{type(primitive.transformer_).__name__}."
        )
    return primitive, estimator.regressor, np.asarray(y, dtype=float)[:, columns]


def join_pose_rules(primitive, position_rules):
    """The pose primitive's rules with new rules of its position columns.

    Parameters
    ----------
    primitive : fitted TransformedTargetRegressor
        From :func:`fit_pose_primitive`.
    position_rules : RuleSet
        One model per position column (regulated, say), in order.

    Returns
    -------
    rules : RuleSet
        The rules of the transformer's outputs: the given position models and the
        learnt rotation-vector models.
    """
    transformer = primitive.transformer_
    models = list(primitive.regressor_.rules_.models)
    positions = np.setdiff1d(np.arange(len(models)), transformer.tangent_columns_)
    for model, column in zip(position_rules.models, positions, strict=True):
        models[column] = model
    return primitive.regressor_.rules_.with_models(models)
