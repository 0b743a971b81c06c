"""Fuzzing the model file: mutated fields are refused or give a sound evaluator.

Starting from real exported models, hypothesis mutates one header value (any JSON),
one array (dtype, shape, values, presence) or the bytes of the file (truncation, a
flipped bit). ``load_evaluator`` must raise a ModelFileError or return an evaluator;
an evaluator of a file whose model fields are untouched predicts exactly as the
estimator, and one of a file whose fields were changed to other valid values
predicts finite outputs of the declared shape (or refuses the inputs with its own
ValueError). Every load takes less than a second.
"""

import io
import json
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from t2fmp_sklearn.export import ModelFileError, export_model, load_evaluator

NAMES = ["t2fmp", "superposition", "gmr"]

#: Header entries that do not take part in the evaluation.
NEUTRAL = {"estimator", "package_version", "metadata"}

SETTINGS = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
    derandomize=True,
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-3, 10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=4),
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.dictionaries(st.text(max_size=3), inner, max_size=3)
    ),
    max_leaves=6,
)


@pytest.fixture(scope="module")
def originals(fitted):
    """``{name: (file bytes, header, arrays, query, expected predictions)}``."""
    found = {}
    for name in NAMES:
        estimator, X = fitted[name]
        file = io.BytesIO()
        export_model(estimator, file)
        data = file.getvalue()
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
        header = json.loads(str(arrays.pop("header")))
        found[name] = (data, header, arrays, X[::4], estimator.predict(X[::4]))
    return found


def _file(header, arrays):
    out = io.BytesIO()
    np.savez(out, header=np.array(json.dumps(header)), **arrays)
    return out.getvalue()


def _check(data, query, expected, neutral):
    """Load ``data`` and assert what the module states."""
    start = time.perf_counter()
    try:
        evaluator = load_evaluator(io.BytesIO(data))
    except ModelFileError:
        assert time.perf_counter() - start < 1.0
        return
    assert time.perf_counter() - start < 1.0
    if neutral:
        np.testing.assert_array_equal(evaluator.predict(query), expected)
        return
    try:
        predicted = evaluator.predict(query)
    except ValueError as error:  # the evaluator's own refusal of far inputs
        assert "not finite" in str(error)
        return
    assert predicted.shape == expected.shape
    assert np.isfinite(predicted).all()


@SETTINGS
@given(
    name=st.sampled_from(NAMES),
    where=st.integers(0, 10**6),
    in_model=st.booleans(),
    value=json_values,
    delete=st.booleans(),
)
def test_a_mutated_header_value_is_refused_or_sound(
    originals, name, where, in_model, value, delete
):
    _, header, arrays, query, expected = originals[name]
    header = json.loads(json.dumps(header))
    target = header
    if in_model and header.get("models"):
        target = header["models"][where % len(header["models"])]
    key = sorted(target)[where % len(target)]
    if delete:
        del target[key]
    else:
        target[key] = value
    neutral = target is header and key in NEUTRAL and (delete or key != "metadata")
    neutral = neutral and (delete or key == "metadata" or isinstance(value, str))
    if key == "metadata" and not delete:
        neutral = isinstance(value, dict)
    _check(_file(header, arrays), query, expected, neutral)


_DTYPES = ["f2", "f4", "i4", "i8", "b1", "f8", "f8,f8", ">f8", "u1"]

_SPECIAL = [np.nan, np.inf, -np.inf, 1e308, -1.0, 0.0, 0.5, 5.0, 1e-300]


@SETTINGS
@given(
    name=st.sampled_from(NAMES),
    where=st.integers(0, 10**6),
    change=st.sampled_from(["dtype", "shape", "value", "scale", "delete", "extra"]),
    dtype=st.sampled_from(_DTYPES),
    special=st.sampled_from(_SPECIAL),
    shape_change=st.sampled_from(["short", "long", "flat", "transpose", "scalar"]),
)
def test_a_mutated_array_is_refused_or_sound(
    originals, name, where, change, dtype, special, shape_change
):
    _, header, arrays, query, expected = originals[name]
    arrays = dict(arrays)
    key = sorted(arrays)[where % len(arrays)]
    array = arrays[key]
    if change == "dtype":
        arrays[key] = (
            np.ones(array.shape, dtype) if "," in dtype else array.astype(dtype)
        )
    elif change == "shape":
        arrays[key] = {
            "short": lambda a: a[:-1],
            "long": lambda a: np.concatenate([a, a[:1]]),
            "flat": lambda a: a.ravel(),
            "transpose": lambda a: np.ascontiguousarray(a.T),
            "scalar": lambda a: a.ravel()[:1].reshape(()),
        }[shape_change](array)
    elif change == "value" and array.size:
        changed = array.astype(float).copy()
        changed.flat[where % array.size] = special
        with np.errstate(all="ignore"):
            arrays[key] = changed.astype(array.dtype)
    elif change == "scale":
        with np.errstate(all="ignore"):
            arrays[key] = array * special if array.dtype.kind == "f" else array
    elif change == "delete":
        del arrays[key]
    else:
        arrays["extra"] = np.zeros(where % 50)
    _check(_file(header, arrays), query, expected, neutral=False)


@SETTINGS
@given(
    name=st.sampled_from(NAMES),
    where=st.integers(0, 10**9),
    bit=st.integers(0, 7),
    truncate=st.booleans(),
)
def test_damaged_bytes_are_refused_or_change_nothing(
    originals, name, where, bit, truncate
):
    data, _, _, query, expected = originals[name]
    position = where % len(data)
    if truncate:
        damaged = data[:position]
    else:
        flipped = bytearray(data)
        flipped[position] ^= 1 << bit
        damaged = bytes(flipped)
    _check(damaged, query, expected, neutral=True)
