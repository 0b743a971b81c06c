"""Utilities shared by the subpackages: scikit-learn internals, the BLAS thread limit
and input checks.

Parameter validation (``_fit_context``, ``validate_params`` and the constraint
classes), the sample-weight check and the composition base class are private in
scikit-learn (>= 1.6); the estimators import them from here, so that this is the
one place to adapt should their home change.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "sklearn.base": ["_fit_context"],
        "sklearn.utils._param_validation": [
            "HasMethods",
            "Interval",
            "StrOptions",
            "validate_params",
        ],
        "sklearn.utils.metaestimators": ["_BaseComposition"],
        "sklearn.utils.validation": ["_check_sample_weight"],
        "._threads": ["single_blas_thread"],
        "._validation": [
            "check_groups",
            "check_order",
            "check_clustering_samples",
            "check_via_points",
            "constraint_output",
            "reference_inputs",
        ],
    },
)
