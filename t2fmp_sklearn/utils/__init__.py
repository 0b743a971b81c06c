"""Utilities shared by the subpackages: scikit-learn internals, the BLAS thread limit
and input checks."""

from ._sklearn import (
    HasMethods,
    Interval,
    StrOptions,
    _BaseComposition,
    _check_sample_weight,
    _fit_context,
    validate_params,
)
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
