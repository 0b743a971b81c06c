"""Interval type-2 Takagi-Sugeno fuzzy models: the T2FMP regressor and its maths."""

from ._consequents import global_consequents, local_consequents
from ._constraints import LinearConstraint, OutputBounds, SlopeBounds, SolverWarning
from ._identification import demonstration_alignment
from ._intervals import INTERVALS, interval_memberships
from ._model import (
    Type2FuzzyModel,
    antecedent_norms,
    membership_softening,
    membership_spread,
    output_spread,
    predict_model,
    type2_weights,
)
from ._regressor import PAPER_PARAMETERS, Type2FuzzyRegressor, refit_consequents
from ._rules import RuleSet, RuleSetMixin
from ._stack import ModelStack

__all__ = [
    "INTERVALS",
    "LinearConstraint",
    "ModelStack",
    "PAPER_PARAMETERS",
    "OutputBounds",
    "RuleSet",
    "RuleSetMixin",
    "SlopeBounds",
    "SolverWarning",
    "Type2FuzzyModel",
    "Type2FuzzyRegressor",
    "antecedent_norms",
    "demonstration_alignment",
    "global_consequents",
    "interval_memberships",
    "local_consequents",
    "membership_softening",
    "membership_spread",
    "output_spread",
    "predict_model",
    "refit_consequents",
    "type2_weights",
]
