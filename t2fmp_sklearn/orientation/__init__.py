"""Orientation: unit quaternions learnt as rotation vectors in a tangent space.

:class:`QuaternionTangentSpace` is a target transformer for scikit-learn's
:class:`~sklearn.compose.TransformedTargetRegressor`: a T2FMP learns positions and
the rotation vectors of the orientations at their mean rotation, and predicts unit
quaternions. :func:`pose_primitive_parts` unwraps such a fitted primitive into the
rule set that the wrappers modulate and the transformer that maps it back to poses.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._tangent": ["QuaternionTangentSpace"],
        "._wrapped": [
            "common_transformer",
            "fit_pose_primitive",
            "join_pose_rules",
            "model_outputs",
            "pose_primitive_parts",
        ],
    },
)
