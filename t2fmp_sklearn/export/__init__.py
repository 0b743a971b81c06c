"""Deployment: fitted models as pickle-free files, evaluated with NumPy alone.

:func:`export_model` writes a fitted T2FMP, trajectory modulator, FMPEC,
superposition or GMR to a versioned NPZ file of plain arrays;
:func:`load_evaluator` reads it (never unpickling) into an evaluator with
``predict`` and ``predict_derivatives``. Importing this package and evaluating
loads NumPy alone (not scikit-learn, SciPy, cvxpy nor pandas), for the control
loop of a robot. A damaged or inconsistent file raises :class:`ModelFileError`.

:func:`load_estimator` loads a whole fitted estimator from a skops file, trusting
the package's own classes (:func:`trusted_types`) and never a function.
"""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._evaluator": [
            "Evaluator",
            "GMREvaluator",
            "RulesEvaluator",
            "SuperpositionEvaluator",
            "load_evaluator",
        ],
        "._errors": ["ModelFileError"],
        "._format": ["FORMAT_VERSION"],
        "._persistence": ["load_estimator", "trusted_types"],
        "._writer": ["export_model"],
    },
)
