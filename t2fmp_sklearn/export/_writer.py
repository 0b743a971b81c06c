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
from ._header import CHART_KIND


def _single_output(estimator):
    """Whether the estimator's ``predict`` returns 1-D outputs."""
    return bool(estimator.output_ndim_ == 1)


def _rules_content(rules, output_ndim):
    """Header entries and arrays of a rule set (of an estimator fitted on a
    ``y`` of ``output_ndim`` dimensions)."""
    models, arrays = rules_to_arrays(rules)
    units = rules.input_units
    if units is not None:
        arrays["input_units/mean"], arrays["input_units/scale"] = units
    header = {
        "kind": "rules",
        "n_features_in": int(rules.n_inputs),
        "n_outputs": int(rules.n_outputs),
        "single_output": output_ndim == 1,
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


def _chart_content(estimator, transformer, n_outputs):
    """The header entry and arrays of a pose primitive's chart."""
    from ..orientation import QuaternionTangentSpace

    if not isinstance(transformer, QuaternionTangentSpace):
        raise TypeError(
            f"This {type(estimator).__name__} maps its rules' outputs through a "
            f"{type(transformer).__name__}, which a model file does not hold (only "
            "QuaternionTangentSpace): evaluate the estimator itself."
        )
    if transformer.n_features_in_ != n_outputs + 1:
        raise TypeError(
            f"The QuaternionTangentSpace of this {type(estimator).__name__} maps "
            f"{transformer.n_features_out_} outputs, its rules have {n_outputs}."
        )
    chart = {
        "kind": CHART_KIND,
        "quaternion_columns": [int(c) for c in transformer.quaternion_columns],
        "scalar_first": bool(transformer.scalar_first),
    }
    # The quaternion of the reference as the transformer composes with it.
    return chart, {"chart/reference": transformer.reference_.as_quat()}


def _pose_parts(estimator):
    """A pose primitive's rule set and transformer, or (None, None)."""
    from sklearn.compose import TransformedTargetRegressor

    from ..orientation import pose_primitive_parts

    if not isinstance(estimator, TransformedTargetRegressor):
        return None, None
    check_is_fitted(estimator)
    return pose_primitive_parts(estimator)


def _content(estimator):
    """The header and arrays of a supported fitted estimator.

    A rule-based estimator (:class:`~t2fmp_sklearn.fuzzy.RuleBasedRegressor`) is
    written by its model, ``rules_``: a rule set, or a superposition of rule sets;
    a pose primitive also by its chart, ``transformer_``.
    """
    from ..baselines import GMRRegressor
    from ..primitives import Superposition

    rules, transformer = _pose_parts(estimator)
    if rules is not None:
        header, arrays = _rules_content(rules, output_ndim=2)
    elif isinstance(estimator, RuleBasedRegressor):
        check_is_fitted(estimator, "rules_")
        transformer = estimator.transformer_
        if isinstance(estimator.rules_, Superposition):
            header, arrays = _superposition_content(estimator)
        else:
            header, arrays = _rules_content(estimator.rules_, estimator.output_ndim_)
    elif isinstance(estimator, GMRRegressor):
        check_is_fitted(estimator)
        return _gmr_content(estimator)
    else:
        raise TypeError(
            "estimator must be a fitted Type2FuzzyRegressor, TrajectoryModulator, "
            "FMPEC, TrajectorySuperposition, GMRRegressor, or a pose primitive (a "
            "TransformedTargetRegressor of a T2FMP and a QuaternionTangentSpace); "
            f"got {type(estimator).__name__}."
        )
    if transformer is not None:
        header["chart"], chart_arrays = _chart_content(
            estimator, transformer, header["n_outputs"]
        )
        header["single_output"] = False
        arrays.update(chart_arrays)
    return header, arrays


def export_model(estimator, path, *, metadata=None):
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
        (of candidates with fitted ``rules_``),
        :class:`~t2fmp_sklearn.baselines.GMRRegressor`, or a pose primitive (a
        ``TransformedTargetRegressor`` of a T2FMP and a
        :class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`) and any of the
        wrappers above around one: the file then holds the chart, and its
        evaluator's ``predict`` returns the quaternions as ``predict`` does.
    path : str or path-like or file object
        Where to write; ``numpy.savez`` adds ``.npz`` to a name without it.
    metadata : dict or None, default=None
        JSON-serialisable entries about the model (column names, units, the
        input range), stored in the header under ``"metadata"`` and read back as
        ``load_evaluator(path).header["metadata"]``; the evaluation ignores them.

    Raises
    ------
    TypeError
        If ``estimator`` is none of these, or ``metadata`` is not a dict of
        JSON-serialisable values.
    sklearn.exceptions.NotFittedError
        If it is not fitted.
    """
    header, arrays = _content(estimator)
    if metadata is not None:
        if not isinstance(metadata, dict):
            raise TypeError(f"metadata must be a dict, got {type(metadata).__name__}.")
        header["metadata"] = metadata  # serialised (or refused) with the header
    header["estimator"] = type(estimator).__name__
    header["package_version"] = __version__
    write_model_file(path, header, {k: np.asarray(v) for k, v in arrays.items()})
