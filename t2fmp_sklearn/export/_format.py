"""The model file of :func:`~t2fmp_sklearn.export.export_model`: a versioned NPZ.

A model file is a NumPy ``.npz`` archive of plain numeric arrays and one JSON
header (a 0-d string array); loading it runs no code of the file. The layout,
field by field, is documented in ``docs/user_guide/deployment.rst``;
:data:`MODEL_FIELDS`, :data:`GMR_FIELDS` and :data:`SUPERPOSITION_FIELDS` state the
shape of every array (symbols ``L`` the rules of a model, ``I`` the inputs, ``O``
the outputs, ``K`` the keypoints, ``C`` the mixture components).
:func:`read_model_file` validates the header
(:mod:`~t2fmp_sklearn.export._header`), reads exactly the arrays it declares
within their declared sizes (:mod:`~t2fmp_sklearn.export._archive`) and checks
their values; any damage raises a :class:`~t2fmp_sklearn.export.ModelFileError`.

NumPy alone: this module is imported by the evaluator of a control loop.
"""

import json
import os

import numpy as np

from ..fuzzy import RuleSet, Type2FuzzyModel
from ._archive import Archive, file_name, read_header, unexpected_members
from ._errors import ModelFileError
from ._header import check_values, declared_arrays

#: The ``format`` of the header of every model file.
FORMAT_NAME = "t2fmp-sklearn-model"

#: The layout version written; files of this version or older are read. Version 2
#: added the calibrated band of the rule models (``band_coef``,
#: ``band_conditioning``); version 1 files reproduce with the band of Eq. (19).
#: Version 3 added the chart of a pose primitive (``chart``, ``chart/reference``),
#: which an older reader would ignore and so return rotation vectors.
FORMAT_VERSION = 3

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
    on the given input units (the arrays those of :func:`read_model_file`)."""
    models = []
    for r, entry in enumerate(header["models"]):
        fields = {
            field: arrays[f"rules/{r}/{field}"]
            for field in MODEL_FIELDS
            if f"rules/{r}/{field}" in arrays
        }
        models.append(
            Type2FuzzyModel(
                **fields,
                fuzzifier=float(entry["fuzzifier"]),
                interval=str(entry["interval"]),
            )
        )
    return RuleSet(models, input_units)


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
    """The header and arrays of a model file, every field checked.

    Nothing is unpickled. The header is read first and validated (types, ranges,
    the consistency of its sizes); every array it declares is then read within
    its declared size (a member larger than that is refused before it is
    decompressed) as float64 (bool for ``pinned``) of its declared shape, never
    cast, and its values checked (finite, in range).

    Parameters
    ----------
    path : str or path-like or binary file object

    Returns
    -------
    header : dict
    arrays : dict of {str: ndarray}
        Exactly the arrays the header declares.

    Raises
    ------
    ModelFileError
        If the file is not a model file, is of a newer format version, or any of
        its fields is damaged or inconsistent; the message names the file and the
        field.
    FileNotFoundError
        If there is no such file.
    """
    name = file_name(path)
    if hasattr(path, "read"):
        return _read(path, name)
    with open(os.fspath(path), "rb") as file:
        return _read(file, name)


def _read(file, name):
    archive = Archive(file, name)
    if "header.npy" not in archive.members:
        raise ModelFileError(f"{name}: not a t2fmp-sklearn model file (no header).")
    header = read_header(archive)
    if header.get("format") != FORMAT_NAME:
        raise ModelFileError(
            f"{name}: not a t2fmp-sklearn model file (format "
            f"{header.get('format')!r}, expected {FORMAT_NAME!r})."
        )
    version = header.get("version")
    if (
        isinstance(version, bool)
        or not isinstance(version, int)
        or not 1 <= version <= FORMAT_VERSION
    ):
        raise ModelFileError(
            f"Model file {name} has format version {version!r}; this version of "
            f"t2fmp-sklearn reads versions 1 to {FORMAT_VERSION}."
        )
    if header.get("kind") not in KINDS:
        raise archive.error(
            "kind", f"a {header.get('kind')!r} model; expected one of {list(KINDS)}."
        )
    declared = declared_arrays(
        archive, header, MODEL_FIELDS, OPTIONAL_FIELDS, GMR_FIELDS, SUPERPOSITION_FIELDS
    )
    unexpected_members(archive, declared)
    arrays = {
        key: archive.read(key, shape, dtype) for key, (shape, dtype) in declared.items()
    }
    check_values(archive, header, arrays)
    return header, arrays
