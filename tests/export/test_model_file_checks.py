"""load_evaluator refuses every damaged or lying model file with a ModelFileError."""

import io
import json
import time
import tracemalloc
import zipfile

import numpy as np
import pytest

from t2fmp_sklearn.export import ModelFileError, export_model, load_evaluator


def _exported(estimator):
    file = io.BytesIO()
    export_model(estimator, file)
    return file.getvalue()


def _parts(data):
    """The header and arrays of a model file's bytes."""
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        arrays = {key: archive[key] for key in archive.files}
    return json.loads(str(arrays.pop("header"))), arrays


def _written(header, arrays, header_text=None):
    out = io.BytesIO()
    text = json.dumps(header) if header_text is None else header_text
    np.savez(out, header=np.array(text), **arrays)
    return out.getvalue()


def _refused(data, *words):
    """Load ``data``; assert a ModelFileError naming ``words``, within 1 s."""
    start = time.perf_counter()
    with pytest.raises(ModelFileError) as caught:
        load_evaluator(io.BytesIO(data))
    assert time.perf_counter() - start < 1.0
    for word in words:
        assert word in str(caught.value), (word, str(caught.value))
    return str(caught.value)


def _edited(estimator, edit):
    header, arrays = _parts(_exported(estimator))
    edit(header, arrays)
    return _written(header, arrays)


def _set_model(field, value):
    def edit(header, arrays):
        header["models"][0][field] = value

    return edit


def _set_array(key, transform):
    def edit(header, arrays):
        arrays[key] = transform(arrays[key])

    return edit


def _set_header(field, value):
    def edit(header, arrays):
        header[field] = value

    return edit


LYING_RULES = {
    # The header's sizes do not match its arrays, or contradict one another.
    "one output claimed": (_set_header("n_outputs", 1), "models"),
    "single output of two": (_set_header("single_output", True), "single_output"),
    "rules miscounted": (_set_model("n_rules", 7), "rules/0/centers"),
    "no inputs": (_set_header("n_features_in", 0), "n_features_in"),
    "inputs as a string": (_set_header("n_features_in", "1"), "n_features_in"),
    "sizes as booleans": (_set_header("n_outputs", True), "n_outputs"),
    "models as an object": (_set_header("models", {}), "models"),
    "a model as a list": (_set_header("models", [[], []]), "rules/0/"),
    "version as a boolean": (_set_header("version", True), "version"),
    "unknown interval": (_set_model("interval", "wide"), "interval"),
    "flag as a string": (_set_model("softening", "yes"), "softening"),
    "flag off, array on": (_set_model("band_coef", False), "rules/0/band_coef"),
    "metadata as a list": (_set_header("metadata", [1]), "metadata"),
    # Values no fitted model has.
    "fuzzifier 1": (_set_model("fuzzifier", 1), "fuzzifier"),
    "fuzzifier 0.5": (_set_model("fuzzifier", 0.5), "fuzzifier"),
    "fuzzifier NaN": (_set_model("fuzzifier", float("nan")), "fuzzifier"),
    "spread 5": (
        _set_array("rules/0/membership_spread", lambda a: a + 5.0),
        "rules/0/membership_spread",
    ),
    "negative spread": (
        _set_array("rules/1/membership_spread", lambda a: -a),
        "rules/1/membership_spread",
    ),
    "NaN centre": (
        _set_array("rules/0/centers", lambda a: np.where(a == a.max(), np.nan, a)),
        "rules/0/centers",
    ),
    "infinite coefficient": (
        _set_array("rules/1/upper_coef", lambda a: a * np.inf),
        "rules/1/upper_coef",
    ),
    "negative variance": (
        _set_array("rules/0/covariances", lambda a: -a),
        "rules/0/covariances",
    ),
    "indefinite input norm": (
        _set_array("rules/0/input_norms", lambda a: -a),
        "rules/0/input_norms",
    ),
    "negative softening": (
        _set_array("rules/0/softening", lambda a: -a - 1.0),
        "rules/0/softening",
    ),
    "zero input scale": (
        _set_array("input_units/scale", lambda a: 0.0 * a),
        "input_units/scale",
    ),
    # Arrays of another dtype, shape or layout: never cast.
    "float16": (
        _set_array("rules/0/centers", lambda a: a.astype(np.float16)),
        "float64",
    ),
    "float32": (
        _set_array("rules/0/lower_coef", lambda a: a.astype(np.float32)),
        "float64",
    ),
    "integers": (
        _set_array("rules/0/membership_spread", lambda a: (a > 0).astype(np.int64)),
        "float64",
    ),
    "structured": (
        _set_array(
            "rules/1/centers",
            lambda a: np.zeros(a.shape[0], [("s", "f8"), ("x", "f8")]),
        ),
        "rules/1/centers",
    ),
    "pinned as floats": (
        _set_array("rules/0/pinned", lambda a: a.astype(float)),
        "rules/0/pinned",
    ),
    "pinned byte 2": (
        _set_array("rules/0/pinned", lambda a: a.view(np.uint8) + 2),
        "rules/0/pinned",
    ),
    "a row short": (
        _set_array("rules/0/centers", lambda a: a[:-1]),
        "has shape",
    ),
    "transposed": (
        _set_array("rules/0/lower_coef", lambda a: np.ascontiguousarray(a.T)),
        "rules/0/lower_coef",
    ),
}


@pytest.mark.parametrize("case", LYING_RULES)
def test_a_lying_rules_file_is_refused_naming_the_field(fitted, case):
    edit, field = LYING_RULES[case]
    _refused(_edited(fitted["t2fmp"][0], edit), field)


def test_missing_and_undeclared_arrays_are_refused(fitted):
    estimator = fitted["t2fmp"][0]

    def missing(header, arrays):
        del arrays["rules/1/upper_coef"]

    def extra(header, arrays):
        arrays["rules/1/extra"] = np.zeros(3)

    _refused(_edited(estimator, missing), "rules/1/upper_coef", "missing")
    _refused(_edited(estimator, extra), "rules/1/extra", "does not declare")


def _text_header(estimator, text):
    _, arrays = _parts(_exported(estimator))
    return _written({}, arrays, header_text=text)


def test_a_header_that_is_no_json_object_is_refused(fitted):
    estimator = fitted["t2fmp"][0]
    _refused(_text_header(estimator, "[1, 2, 3]"), "header", "list")
    _refused(_text_header(estimator, "[" * 100_000 + "]" * 100_000), "header")
    _refused(_text_header(estimator, '{"format": '), "header", "JSON")
    header, arrays = _parts(_exported(estimator))
    no_header = io.BytesIO()
    np.savez(no_header, **arrays)
    _refused(no_header.getvalue(), "no header")
    numbers = io.BytesIO()
    np.savez(numbers, header=np.arange(3.0), **arrays)
    _refused(numbers.getvalue(), "header", "unicode")


@pytest.mark.parametrize("name", ["gmr", "gmr_two_inputs"])
def test_a_lying_gmr_file_is_refused(fitted, name):
    estimator = fitted[name][0]
    edits = {
        "gmr/output_means": lambda a: np.where(a == a.max(), np.nan, a),
        "gmr/log_weights": lambda a: a + 1.0,
        "gmr/input_log_norm": lambda a: a + 0.5,
        "gmr/input_whitening": lambda a: -a,
        "gmr/covariances": lambda a: -a,
        "gmr/regression": lambda a: a.astype(np.float16),
    }
    for key, transform in edits.items():
        _refused(_edited(estimator, _set_array(key, transform)), key)
    _refused(_edited(estimator, _set_header("n_components", 0)), "n_components")


def test_a_lying_superposition_file_is_refused(fitted):
    estimator = fitted["superposition"][0]
    _refused(_edited(estimator, _set_header("fuzzifier", 1.0)), "fuzzifier")
    _refused(_edited(estimator, _set_header("input_scale", -1.0)), "input_scale")
    _refused(_edited(estimator, _set_header("n_candidates", 3)), "models")
    _refused(
        _edited(estimator, _set_array("keypoint_outputs", lambda a: a + np.inf)),
        "keypoint_outputs",
        "infinity",
    )
    # A free keypoint output (NaN) is a valid file.
    load_evaluator(
        io.BytesIO(
            _edited(
                estimator,
                _set_array("keypoint_outputs", lambda a: np.r_[a[:1], a[1:] * np.nan]),
            )
        )
    )


def test_damaged_archives_are_refused(fitted):
    estimator, X = fitted["t2fmp"]
    data = _exported(estimator)
    for size in (0, 10, len(data) // 3, len(data) - 30, len(data) - 1):
        _refused(data[:size])
    _refused(b"PK\x03\x04" + bytes(200))
    # A flipped bit in an array's data fails the member's checksum.
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        info = archive.getinfo("rules/0/centers.npy")
    offset = info.header_offset + 30 + len(info.filename) + 200
    flipped = bytearray(data)
    flipped[offset] ^= 0x10
    _refused(bytes(flipped), "rules/0/centers", "unreadable")
    # An untouched copy still loads.
    evaluator = load_evaluator(io.BytesIO(data))
    np.testing.assert_array_equal(evaluator.predict(X), estimator.predict(X))


def _zip_bomb(data, name, n_bytes):
    """``data`` with the member ``name`` replaced by ``n_bytes`` zeros, deflated."""
    out = io.BytesIO()
    with (
        zipfile.ZipFile(io.BytesIO(data)) as source,
        zipfile.ZipFile(out, "w") as target,
    ):
        for info in source.infolist():
            if info.filename != name:
                target.writestr(info, source.read(info))
        info = zipfile.ZipInfo(name)
        info.compress_type = zipfile.ZIP_DEFLATED
        with target.open(info, "w", force_zip64=True) as member:  # streamed
            chunk = bytes(1 << 20)
            for _ in range(n_bytes >> 20):
                member.write(chunk)
    return out.getvalue()


@pytest.mark.parametrize(
    ("name", "reason"),
    [("rules/0/centers.npy", "uncompressed"), ("rules/0/padding.npy", "not declare")],
)
def test_a_member_larger_than_declared_is_refused_before_decompression(
    fitted, name, reason
):
    data = _exported(fitted["t2fmp"][0])
    bomb = _zip_bomb(data, name, 64 << 20)  # 64 MiB of zeros
    assert len(bomb) < 2 * len(data) + (1 << 20)
    tracemalloc.start()
    try:
        _refused(bomb, name[:-4], reason)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 << 20


def test_every_file_of_every_kind_loads_and_a_missing_file_is_named(fitted, tmp_path):
    for name in ("t2fmp", "modulated", "superposition", "two_inputs", "gmr", "fmpec"):
        estimator, X = fitted[name]
        evaluator = load_evaluator(io.BytesIO(_exported(estimator)))
        expected = estimator.predict(X)
        np.testing.assert_allclose(
            evaluator.predict(X), expected, rtol=0, atol=1e-12 * np.ptp(expected)
        )
    with pytest.raises(FileNotFoundError):
        load_evaluator(tmp_path / "missing.npz")
    export_model(fitted["t2fmp"][0], tmp_path / "model.npz")
    (tmp_path / "model.npz").write_bytes((tmp_path / "model.npz").read_bytes()[:100])
    assert str(tmp_path / "model.npz") in _refused_path(tmp_path / "model.npz")


def _refused_path(path):
    with pytest.raises(ModelFileError) as caught:
        load_evaluator(path)
    return str(caught.value)


def test_files_of_older_versions_are_read(fitted):
    estimator, X = fitted["t2fmp"]
    expected = estimator.predict(X)

    def version_2(header, arrays):
        header["version"] = 2

    def version_1(header, arrays):  # no calibrated band
        header["version"] = 1
        for r, entry in enumerate(header["models"]):
            for field in ("band_coef", "band_conditioning"):
                entry.pop(field)
                arrays.pop(f"rules/{r}/{field}", None)

    for edit in (version_2, version_1):
        evaluator = load_evaluator(io.BytesIO(_edited(estimator, edit)))
        np.testing.assert_allclose(
            evaluator.predict(X), expected, rtol=0, atol=1e-12 * np.ptp(expected)
        )


def test_a_lying_pose_chart_is_refused():
    from sklearn.compose import TransformedTargetRegressor

    from t2fmp_sklearn import Type2FuzzyRegressor
    from t2fmp_sklearn.datasets import make_pose_demos
    from t2fmp_sklearn.orientation import QuaternionTangentSpace

    X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    pose = TransformedTargetRegressor(
        Type2FuzzyRegressor(4, random_state=0),
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    ).fit(X, Y, groups=groups)

    def chart(field, value):
        def edit(header, arrays):
            header["chart"][field] = value

        return edit

    for edit, field in (
        (chart("quaternion_columns", [3, 4, 5, 7]), "chart"),
        (chart("quaternion_columns", [3, 3, 4, 5]), "chart"),
        (chart("quaternion_columns", [3, 4, 5]), "chart"),
        (chart("scalar_first", 1), "chart/scalar_first"),
        (chart("kind", "euler"), "chart"),
        (_set_header("version", 2), "chart"),
        (_set_header("single_output", True), "single_output"),
    ):
        _refused(_edited(pose, edit), field)
    _refused(
        _edited(pose, _set_array("chart/reference", lambda a: 2.0 * a)),
        "chart/reference",
        "unit",
    )
