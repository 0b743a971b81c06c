"""What a model file's header declares, and the checks of its arrays' values.

:func:`declared_arrays` validates the JSON header (types, ranges, consistency of
its sizes) and returns the shape and dtype of every array it declares, so that the
archive is read within those sizes. :func:`check_values` then checks what the
arrays hold: everything finite (NaN only for a free keypoint output), spreads in
``[0, 1]``, variances and softening non-negative, input norms symmetric positive
semi-definite, input scales positive, a GMR's whitening triangular with its
normalisation consistent, a chart's reference a unit quaternion. A field that
fails raises a :class:`~t2fmp_sklearn.export.ModelFileError` naming it.

NumPy alone: this module is imported by the evaluator of a control loop.
"""

import math
from numbers import Real

import numpy as np

from ..fuzzy import INTERVALS

#: The ``kind`` of a chart, the map from a rule set's outputs to ``predict``'s.
CHART_KIND = "quaternion-tangent"


def _integer(archive, header, key, minimum, prefix=""):
    """An integer (not a boolean) of the header, at least ``minimum``; ``prefix``
    names the entry in errors."""
    value = header.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise archive.error(prefix + key, f"{value!r} is not an integer >= {minimum}.")
    return value


def _boolean(archive, header, key, default=None, prefix=""):
    value = header.get(key, default)
    if not isinstance(value, bool):
        raise archive.error(prefix + key, f"{value!r} is not a boolean.")
    return value


def _number(archive, header, key, above, prefix=""):
    """A finite real of the header, greater than ``above``."""
    value = header.get(key)
    if (
        isinstance(value, bool)
        or not isinstance(value, Real)
        or not math.isfinite(value)
        or not value > above
    ):
        raise archive.error(
            prefix + key, f"{value!r} is not a finite number > {above}."
        )
    return float(value)


def _model_arrays(archive, entry, prefix, n_inputs, fields, optional):
    """The arrays of one rule model's header entry: ``{key: (shape, dtype)}``."""
    if not isinstance(entry, dict):
        raise archive.error(prefix, f"a JSON {type(entry).__name__}, not an object.")
    n_rules = _integer(archive, entry, "n_rules", 1, prefix)
    _number(archive, entry, "fuzzifier", 1.0, prefix)
    if entry.get("interval") not in INTERVALS:
        raise archive.error(
            f"{prefix}interval", f"{entry.get('interval')!r} is not one of {INTERVALS}."
        )
    sizes = {"L": n_rules, "I": n_inputs}
    arrays = {}
    for field, spec in fields.items():
        if field in optional and not _boolean(archive, entry, field, False, prefix):
            continue
        dtype = "b" if field == "pinned" else "f"
        arrays[prefix + field] = (shape(spec, sizes), dtype)
    return arrays


def shape(spec, sizes):
    """The shape ``spec`` (symbols such as ``"I+1"``) for the given sizes."""
    return tuple(
        sizes[symbol[:-2]] + 1 if symbol.endswith("+1") else sizes[symbol]
        for symbol in spec
    )


def _chart_arrays(archive, header, n_outputs):
    """The arrays of a chart (a pose primitive's), and its width checked."""
    chart = header["chart"]
    if not isinstance(chart, dict) or chart.get("kind") != CHART_KIND:
        raise archive.error("chart", f"not a chart of kind {CHART_KIND!r}.")
    _boolean(archive, chart, "scalar_first", prefix="chart/")
    columns = chart.get("quaternion_columns")
    width = n_outputs + 1
    if (
        not isinstance(columns, list)
        or len(columns) != 4
        or not all(isinstance(c, int) and not isinstance(c, bool) for c in columns)
        or len(set(columns)) != 4
        or min(columns) < 0
        or max(columns) >= width
    ):
        raise archive.error(
            "chart",
            f"quaternion_columns {columns!r} are not 4 distinct columns of the "
            f"{width} of a pose (n_outputs {n_outputs} rotation-vector outputs + 1).",
        )
    if header["single_output"]:
        raise archive.error("single_output", "true for a pose primitive.")
    return {"chart/reference": ((4,), "f")}


def declared_arrays(archive, header, fields, optional, gmr_fields, keypoint_fields):
    """Validate the header; the ``{key: (shape, dtype)}`` of the arrays it declares.

    Parameters
    ----------
    archive : Archive
        For the errors.
    header : dict
        The JSON header, its ``format``, ``version`` and ``kind`` checked.
    fields, optional, gmr_fields, keypoint_fields
        The array specs of :mod:`~t2fmp_sklearn.export._format`.
    """
    for key in ("estimator", "package_version"):
        if key in header and not isinstance(header[key], str):
            raise archive.error(key, f"{header[key]!r} is not a string.")
    if "metadata" in header and not isinstance(header["metadata"], dict):
        raise archive.error("metadata", "not a JSON object.")
    n_inputs = _integer(archive, header, "n_features_in", 1)
    n_outputs = _integer(archive, header, "n_outputs", 1)
    if _boolean(archive, header, "single_output") and n_outputs != 1:
        raise archive.error(
            "single_output", f"true for a model of n_outputs={n_outputs} outputs."
        )
    kind = header["kind"]
    if kind == "gmr":
        sizes = {
            "C": _integer(archive, header, "n_components", 1),
            "I": n_inputs,
            "O": n_outputs,
        }
        return {
            f"gmr/{field}": (shape(spec, sizes), "f")
            for field, spec in gmr_fields.items()
        }
    arrays = {}
    if _boolean(archive, header, "input_units"):
        arrays["input_units/mean"] = arrays["input_units/scale"] = ((n_inputs,), "f")
    n_models = n_outputs
    if kind == "superposition":
        n_candidates = _integer(archive, header, "n_candidates", 1)
        sizes = {
            "K": _integer(archive, header, "n_keypoints", 0),
            "I": n_inputs,
            "O": n_outputs,
        }
        _number(archive, header, "input_scale", 0.0)
        _number(archive, header, "fuzzifier", 1.0)
        n_models = n_candidates * n_outputs
        for field, spec in keypoint_fields.items():
            arrays[field] = (shape(spec, sizes), "f")
    models = header.get("models")
    if not isinstance(models, list) or len(models) != n_models:
        found = len(models) if isinstance(models, list) else type(models).__name__
        raise archive.error(
            "models", f"{found} entries; the header's sizes declare {n_models}."
        )
    for r, entry in enumerate(models):
        arrays.update(
            _model_arrays(archive, entry, f"rules/{r}/", n_inputs, fields, optional)
        )
    if header.get("chart") is not None:
        if header["version"] < 3:
            raise archive.error("chart", "in a file of version < 3, which has none.")
        arrays.update(_chart_arrays(archive, header, n_outputs))
    return arrays


def _finite(archive, key, array, allow_nan=False):
    values = array[~np.isnan(array)] if allow_nan else array
    if not np.isfinite(values).all():
        what = "infinity" if allow_nan else "NaN or infinity"
        raise archive.error(key, f"holds {what}.")


def _within(archive, key, array, low, high=np.inf):
    if array.size and not (array.min() >= low and array.max() <= high):
        raise archive.error(
            key,
            f"holds values in [{array.min():.6g}, {array.max():.6g}]; expected "
            f"within [{low}, {high}].",
        )


def _diagonal(matrices):
    return np.diagonal(matrices, axis1=-2, axis2=-1)


def _positive_semidefinite(archive, key, matrices):
    """Symmetric positive semi-definite matrices, to rounding."""
    scale = np.max(np.abs(matrices), axis=(1, 2), keepdims=True)
    asymmetry = np.abs(matrices - np.swapaxes(matrices, 1, 2))
    if np.any(asymmetry > 1e-8 * scale):
        raise archive.error(key, "holds matrices that are not symmetric.")
    eigenvalues = np.linalg.eigvalsh(matrices)
    if np.any(eigenvalues < -1e-10 * scale[:, :, 0]):
        raise archive.error(key, "holds matrices that are not positive semi-definite.")


def _gmr_values(archive, arrays):
    weights = arrays["gmr/log_weights"]
    total = np.max(weights) + np.log(np.sum(np.exp(weights - np.max(weights))))
    if abs(total) > 1e-9:
        raise archive.error("gmr/log_weights", f"weights that sum to {np.exp(total)}.")
    whitening = arrays["gmr/input_whitening"]
    diagonal = _diagonal(whitening)
    upper = np.triu(whitening, 1)
    if np.any(diagonal <= 0.0) or np.any(
        np.abs(upper) > 1e-12 * np.max(np.abs(whitening))
    ):
        raise archive.error(
            "gmr/input_whitening",
            "not lower triangular with a positive diagonal (an inverse Cholesky "
            "factor).",
        )
    n_inputs = whitening.shape[1]
    norm = 0.5 * n_inputs * np.log(2.0 * np.pi) - np.sum(np.log(diagonal), axis=1)
    stored = arrays["gmr/input_log_norm"]
    if np.any(np.abs(stored - norm) > 1e-8 * (1.0 + np.abs(norm))):
        raise archive.error(
            "gmr/input_log_norm", "inconsistent with gmr/input_whitening."
        )
    _within(archive, "gmr/covariances", _diagonal(arrays["gmr/covariances"]), 0.0)


#: Bounds of the rule models' fields (inclusive), beyond finiteness.
_RANGES = {
    "membership_spread": (0.0, 1.0),
    "softening": (0.0, np.inf),
    "band_coef": (0.0, np.inf),
}


def check_values(archive, header, arrays):
    """Refuse arrays whose values no fitted model has (see the module)."""
    with np.errstate(all="ignore"):  # huge finite values may overflow the checks
        _check_values(archive, header, arrays)


def _check_values(archive, header, arrays):
    for key, array in arrays.items():
        if array.dtype == bool:
            continue
        _finite(archive, key, array, allow_nan=key == "keypoint_outputs")
        field = key.rsplit("/", 1)[-1]
        if field in _RANGES:
            _within(archive, key, array, *_RANGES[field])
        elif field == "covariances" and key.startswith("rules/"):
            _within(archive, key, _diagonal(array), 0.0)
        elif field == "input_norms":
            _positive_semidefinite(archive, key, array)
    if "input_units/scale" in arrays:
        scale = arrays["input_units/scale"]
        if not np.all(scale > 0.0):
            raise archive.error("input_units/scale", "holds a scale that is not > 0.")
    if header["kind"] == "gmr":
        _gmr_values(archive, arrays)
    if "chart/reference" in arrays:
        norm = float(np.linalg.norm(arrays["chart/reference"]))
        if abs(norm - 1.0) > 1e-9:
            raise archive.error(
                "chart/reference", f"a quaternion of norm {norm:.6g}, not a unit one."
            )
