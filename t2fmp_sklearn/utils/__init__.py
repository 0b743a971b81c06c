"""Utilities shared by the subpackages: scikit-learn internals, the BLAS thread limit
and input checks.

Parameter validation (``_fit_context``, ``validate_params`` and the constraint
classes), the sample-weight check and the composition base class are private in
scikit-learn (>= 1.6); the estimators import them from here, so that this is the
one place to adapt should their home change.
"""

from sklearn.base import _fit_context
from sklearn.utils._param_validation import (
    HasMethods,
    Interval,
    StrOptions,
    validate_params,
)
from sklearn.utils.metaestimators import _BaseComposition
from sklearn.utils.validation import _check_sample_weight

from ._threads import single_blas_thread
from ._validation import (
    check_groups,
    check_order,
    check_positive_weights,
    constraint_output,
)

__all__ = [
    "HasMethods",
    "Interval",
    "StrOptions",
    "_BaseComposition",
    "_check_sample_weight",
    "_fit_context",
    "check_groups",
    "check_order",
    "check_positive_weights",
    "constraint_output",
    "single_blas_thread",
    "validate_params",
]
