"""Interval type-2 Takagi-Sugeno fuzzy models: the T2FMP regressor and its maths."""

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "._band": ["band_variance", "via_conditioning"],
        "._blend": ["blend", "interval_weights"],
        "._consequents": ["global_consequents", "local_consequents"],
        "._constraints": [
            "LinearConstraint",
            "OutputBounds",
            "SlopeBounds",
            "SolverWarning",
        ],
        "._identification": ["demonstration_alignment"],
        "._intervals": ["INTERVALS", "interval_memberships"],
        "._model": [
            "Type2FuzzyModel",
            "antecedent_norms",
            "membership_softening",
            "membership_spread",
            "output_spread",
            "predict_model",
            "type2_weights",
        ],
        "._regressor": [
            "PAPER_PARAMETERS",
            "Type2FuzzyRegressor",
            "leave_one_out_residuals",
            "refit_consequents",
        ],
        "._rules": ["RuleBasedRegressor", "fitted_rules"],
        "._ruleset": ["RuleSet"],
        "._stack": ["ModelStack"],
    },
)
