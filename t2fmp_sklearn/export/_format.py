"""The model file of :func:`~t2fmp_sklearn.export.export_model`: a versioned NPZ.

A model file is a NumPy ``.npz`` archive of plain numeric arrays and one JSON
header (a 0-d string array), read with ``allow_pickle=False``: loading it runs no
code of the file. The layout, field by field, is documented in
``docs/user_guide/deployment.rst``; :data:`MODEL_FIELDS`, :data:`GMR_FIELDS` and
:data:`SUPERPOSITION_FIELDS` state the shape of every array (symbols ``L`` the
rules of a model, ``I`` the inputs, ``O`` the outputs, ``K`` the keypoints, ``C``
the mixture components), and a file whose arrays do not match them is refused.

NumPy alone: this module is imported by the evaluator of a control loop.
"""

import json

import numpy as np

from ..fuzzy import RuleSet, Type2FuzzyModel


class ModelFileError(ValueError):
    """A file that is no model file, or a damaged or inconsistent one.

    Raised by :func:`~t2fmp_sklearn.export.load_evaluator` (the message names the
    file and the field) and by :func:`~t2fmp_sklearn.export.load_estimator` (the
    types a skops file may not hold). A :class:`ValueError`, so that code catching
    those keeps working.
    """


#: The ``format`` of the header of every model file.
FORMAT_NAME = "t2fmp-sklearn-model"

#: The layout version written; files of this version or older are read. Version 2
#: added the calibrated band of the rule models (``band_coef``,
#: ``band_conditioning``); version 1 files reproduce with the band of Eq. (19).
FORMAT_VERSION = 2

#: The kinds of model a file holds.
KINDS = ("rules", "superposition", "gmr")

#: Arrays of rule model ``r`` (keys ``rules/<r>/<field>``) and their shapes: the
#: fields of :class:`~t2fmp_sklearn.fuzzy.Type2FuzzyModel`.
MODEL_FIELDS = {
    "centers": ("L", "I+1"),
    "covariances": ("L", "I+1", "I+1"),
    "norm_matrices": ("L", "I+1", "I+1"),
    "input_norms": ("L", "I", "I"),
    "membership_spread": ("L",),
    "lower_coef": ("L", "I+1"),
    "upper_coef": ("L", "I+1"),
    "pinned": ("L",),
    # Present only where the model has them (flags of the same names in the
    # header's entry of the model).
    "softening": ("L",),
    "band_coef": ("L", "I+1"),
    "band_conditioning": ("L", "L"),
}

#: The fields of :data:`MODEL_FIELDS` that a model may lack (None).
OPTIONAL_FIELDS = ("softening", "band_coef", "band_conditioning")

#: Arrays of a superposition, besides the rules of its candidates.
SUPERPOSITION_FIELDS = {
    "keypoint_inputs": ("K", "I"),
    "keypoint_outputs": ("K", "O"),
}

#: Arrays of a Gaussian mixture regression (keys ``gmr/<field>``): the fields of
#: its mixture conditioned on the inputs.
GMR_FIELDS = {
    "log_weights": ("C",),
    "input_means": ("C", "I"),
    "input_whitening": ("C", "I", "I"),
    "input_log_norm": ("C",),
    "output_means": ("C", "O"),
    "regression": ("C", "O", "I"),
    "covariances": ("C", "O", "O"),
}


def _shape(spec, sizes):
    """The shape ``spec`` (symbols) for the given sizes."""
    return tuple(
        sizes[symbol[:-2]] + 1 if symbol.endswith("+1") else sizes[symbol]
        for symbol in spec
    )


def _checked(arrays, key, spec, sizes):
    """``arrays[key]`` as float64 (bool for ``pinned``), its shape checked."""
    if key not in arrays:
        raise ValueError(f"The model file has no array {key!r}.")
    array = arrays[key]
    expected = _shape(spec, sizes)
    if array.shape != expected:
        raise ValueError(
            f"Array {key!r} of the model file has shape {array.shape}; expected "
            f"{expected}."
        )
    return array.astype(bool if key.endswith("pinned") else np.float64)


def rules_to_arrays(rules):
    """The header entries and arrays of a :class:`~t2fmp_sklearn.fuzzy.RuleSet`.

    Returns
    -------
    models : list of dict
        Per model: ``fuzzifier``, ``interval``, ``n_rules`` and whether it has
        each of the :data:`OPTIONAL_FIELDS`.
    arrays : dict of {str: ndarray}
    """
    models, arrays = [], {}
    for r, model in enumerate(rules.models):
        entry = {
            "fuzzifier": float(model.fuzzifier),
            "interval": str(model.interval),
            "n_rules": int(model.n_rules),
        }
        entry.update(
            {field: getattr(model, field) is not None for field in OPTIONAL_FIELDS}
        )
        models.append(entry)
        for field in MODEL_FIELDS:
            value = getattr(model, field)
            if value is not None:
                arrays[f"rules/{r}/{field}"] = np.asarray(value)
    return models, arrays


def rules_from_arrays(header, arrays, input_units=None):
    """The :class:`~t2fmp_sklearn.fuzzy.RuleSet` stored by :func:`rules_to_arrays`,
    on the given input units."""
    models = []
    for r, entry in enumerate(header["models"]):
        sizes = {"L": int(entry["n_rules"]), "I": int(header["n_features_in"])}
        fields = {
            field: _checked(arrays, f"rules/{r}/{field}", spec, sizes)
            for field, spec in MODEL_FIELDS.items()
            if field not in OPTIONAL_FIELDS or entry.get(field, False)
        }
        models.append(
            Type2FuzzyModel(
                **fields,
                fuzzifier=float(entry["fuzzifier"]),
                interval=str(entry["interval"]),
            )
        )
    return RuleSet(models, input_units)


def checked_fields(arrays, fields, prefix, sizes):
    """The arrays of ``fields`` (keys ``prefix + field``), shapes checked."""
    return {
        field: _checked(arrays, prefix + field, spec, sizes)
        for field, spec in fields.items()
    }


def write_model_file(path, header, arrays):
    """Write the header (a dict, as JSON) and the arrays to an NPZ file.

    Parameters
    ----------
    path : str or path-like or file object
    header : dict
        JSON-serialisable; ``format`` and ``version`` are set here.
    arrays : dict of {str: ndarray}
        Numeric or boolean arrays.
    """
    header = {"format": FORMAT_NAME, "version": FORMAT_VERSION, **header}
    arrays = {key: np.ascontiguousarray(value) for key, value in arrays.items()}
    for key, value in arrays.items():
        if value.dtype.kind not in "biuf":
            raise TypeError(f"Array {key!r} has dtype {value.dtype}, not numeric.")
    np.savez(path, header=np.array(json.dumps(header)), **arrays)


def read_model_file(path):
    """The header and arrays of a model file, without unpickling anything.

    Parameters
    ----------
    path : str or path-like or file object

    Returns
    -------
    header : dict
    arrays : dict of {str: ndarray}

    Raises
    ------
    ValueError
        If the file is not a model file, or of a newer format version.
    """
    with np.load(path, allow_pickle=False) as archive:
        arrays = {key: archive[key] for key in archive.files}
    if "header" not in arrays or arrays["header"].dtype.kind != "U":
        raise ValueError(f"{path!r} is not a t2fmp-sklearn model file (no header).")
    header = json.loads(str(arrays.pop("header")))
    if header.get("format") != FORMAT_NAME:
        raise ValueError(
            f"{path!r} is not a t2fmp-sklearn model file (format "
            f"{header.get('format')!r}, expected {FORMAT_NAME!r})."
        )
    version = header.get("version")
    if not isinstance(version, int) or not 1 <= version <= FORMAT_VERSION:
        raise ValueError(
            f"Model file {path!r} has format version {version!r}; this version of "
            f"t2fmp-sklearn reads versions 1 to {FORMAT_VERSION}."
        )
    if header.get("kind") not in KINDS:
        raise ValueError(
            f"Model file {path!r} holds a {header.get('kind')!r} model; expected one "
            f"of {list(KINDS)}."
        )
    return header, arrays
