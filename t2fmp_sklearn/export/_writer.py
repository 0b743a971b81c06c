"""Writing fitted estimators to the pickle-free model file.

:func:`export_model` states a fitted estimator as the plain arrays of
:mod:`~t2fmp_sklearn.export._format`: a T2FMP or a trajectory modulator (modulated
or not) and FMPEC by their fitted ``rules_`` (the rules protocol), a trajectory
superposition by its candidates' rules and keypoints, a GMR by its conditioned
mixture.
"""

import numpy as np
from sklearn.utils.validation import check_is_fitted

from .. import __version__
from ..fuzzy import RuleBasedRegressor, RuleSet
from ._format import GMR_FIELDS, rules_to_arrays, write_model_file


def _single_output(estimator):
    """Whether the estimator's ``predict`` returns 1-D outputs."""
    return bool(estimator.output_ndim_ == 1)


def _rules_content(estimator):
    """Header entries and arrays of an estimator whose model is a rule set."""
    rules = estimator.rules_
    models, arrays = rules_to_arrays(rules)
    units = rules.input_units
    if units is not None:
        arrays["input_units/mean"], arrays["input_units/scale"] = units
    header = {
        "kind": "rules",
        "n_features_in": int(rules.n_inputs),
        "n_outputs": int(rules.n_outputs),
        "single_output": _single_output(estimator),
        "input_units": units is not None,
        "models": models,
    }
    return header, arrays


def _superposition_content(estimator):
    """Header entries and arrays of a superposition of rule-set candidates."""
    model = estimator.rules_
    candidates = model.candidates
    if not isinstance(candidates, RuleSet):
        raise TypeError(
            "Only a TrajectorySuperposition whose candidates all have fitted rules "
            "(rules_: T2FMPs, trajectory modulators, FMPEC) can be exported; a "
            "candidate of this one predicts by another method."
        )
    models, arrays = rules_to_arrays(candidates)
    units = candidates.input_units
    if units is not None:
        arrays["input_units/mean"], arrays["input_units/scale"] = units
    arrays["keypoint_inputs"] = model.keypoint_inputs
    arrays["keypoint_outputs"] = model.keypoint_outputs
    header = {
        "kind": "superposition",
        "n_features_in": int(estimator.n_features_in_),
        "n_outputs": int(model.n_outputs),
        "single_output": _single_output(estimator),
        "input_units": units is not None,
        "n_candidates": model.n_candidates,
        "n_keypoints": len(model.keypoint_inputs),
        "input_scale": model.input_scale,
        "fuzzifier": model.fuzzifier,
        "models": models,
    }
    return header, arrays


def _gmr_content(gmr):
    """Header entries and arrays of a Gaussian mixture regression."""
    conditional = gmr.conditional_
    arrays = {f"gmr/{field}": getattr(conditional, field) for field in GMR_FIELDS}
    header = {
        "kind": "gmr",
        "n_features_in": int(gmr.n_features_in_),
        "n_outputs": int(gmr.n_outputs_),
        "single_output": _single_output(gmr),
        "n_components": int(conditional.log_weights.shape[0]),
    }
    return header, arrays


def _content(estimator):
    """The header and arrays of a supported fitted estimator.

    A rule-based estimator (:class:`~t2fmp_sklearn.fuzzy.RuleBasedRegressor`) is
    written by its model, ``rules_``: a rule set, or a superposition of rule sets.
    """
    from ..baselines import GMRRegressor
    from ..primitives import Superposition

    if isinstance(estimator, RuleBasedRegressor):
        check_is_fitted(estimator, "rules_")
        if estimator.transformer_ is not None:
            raise TypeError(
                f"This {type(estimator).__name__} reproduces a pose primitive's "
                "rules through its transformer (rotation vectors to quaternions), "
                "which a model file does not hold: export the position primitive, "
                "or evaluate the estimator itself."
            )
        if isinstance(estimator.rules_, Superposition):
            return _superposition_content(estimator)
        return _rules_content(estimator)
    if isinstance(estimator, GMRRegressor):
        check_is_fitted(estimator)
        return _gmr_content(estimator)
    raise TypeError(
        "estimator must be a fitted Type2FuzzyRegressor, TrajectoryModulator, FMPEC, "
        f"TrajectorySuperposition or GMRRegressor; got {type(estimator).__name__}."
    )


def export_model(estimator, path):
    """Write a fitted estimator to a versioned, pickle-free model file.

    The file is a NumPy ``.npz`` archive of numeric arrays and a JSON header
    (``docs/user_guide/deployment.rst`` documents every field); it is read by
    :func:`load_evaluator` with NumPy alone, or by ``numpy.load(path,
    allow_pickle=False)`` in any program.

    Parameters
    ----------
    estimator : estimator
        A fitted :class:`~t2fmp_sklearn.Type2FuzzyRegressor`,
        :class:`~t2fmp_sklearn.TrajectoryModulator` (modulated or not),
        :class:`~t2fmp_sklearn.FMPEC`, :class:`~t2fmp_sklearn.TrajectorySuperposition`
        (of candidates with fitted ``rules_``) or
        :class:`~t2fmp_sklearn.baselines.GMRRegressor`.
    path : str or path-like or file object
        Where to write; ``numpy.savez`` adds ``.npz`` to a name without it.

    Raises
    ------
    TypeError
        If ``estimator`` is none of these.
    sklearn.exceptions.NotFittedError
        If it is not fitted.
    """
    header, arrays = _content(estimator)
    header["estimator"] = type(estimator).__name__
    header["package_version"] = __version__
    write_model_file(path, header, {k: np.asarray(v) for k, v in arrays.items()})
