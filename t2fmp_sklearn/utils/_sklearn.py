"""The scikit-learn internals the estimators build on, imported in this one place.

Parameter validation (``_fit_context``, ``validate_params`` and the constraint
classes), the sample-weight
check and the composition base class are private in scikit-learn (>= 1.6); should
their home change, this module is the only one to adapt.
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

__all__ = [
    "HasMethods",
    "Interval",
    "StrOptions",
    "_BaseComposition",
    "_check_sample_weight",
    "_fit_context",
    "validate_params",
]
