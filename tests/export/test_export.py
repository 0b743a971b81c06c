"""The pickle-free model file and its NumPy-only evaluator."""

import io
import json
import subprocess
import sys

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError
from sklearn.linear_model import LinearRegression

from t2fmp_sklearn import TrajectorySuperposition, Type2FuzzyRegressor
from t2fmp_sklearn.export import FORMAT_VERSION, export_model, load_evaluator

KINDS = [
    "t2fmp",
    "modulator",
    "modulated",
    "superposition",
    "joint_superposition",
    "two_inputs",
    "gmr",
    "gmr_two_inputs",
    "fmpec",
]


def _roundtrip(estimator):
    file = io.BytesIO()
    export_model(estimator, file)
    file.seek(0)
    return load_evaluator(file)


def _close(actual, expected, scale):
    assert actual.shape == expected.shape
    assert np.max(np.abs(actual - expected)) <= 1e-12 * scale


@pytest.mark.parametrize("name", KINDS)
def test_evaluator_predicts_as_the_estimator(fitted, name):
    estimator, X = fitted[name]
    evaluator = _roundtrip(estimator)
    expected = estimator.predict(X)
    _close(evaluator.predict(X), expected, np.ptp(expected))
    _close(evaluator.predict(X[:1]), expected[:1], np.ptp(expected))


@pytest.mark.parametrize("name", KINDS)
@pytest.mark.parametrize("order", [0, 1, 2])
def test_evaluator_derivatives_as_the_estimator(fitted, name, order):
    estimator, X = fitted[name]
    evaluator = _roundtrip(estimator)
    if name == "fmpec":  # FMPEC predicts its regulated T2FMP
        estimator = estimator.estimator_
    expected = estimator.predict_derivatives(X, order=order)
    actual = evaluator.predict_derivatives(X, order=order)
    assert len(actual) == order + 1
    for a, e in zip(actual, expected, strict=True):
        _close(a, e, np.max(np.abs(e)))


def test_modulated_file_differs_from_the_unmodulated(fitted, tmp_path):
    modulator, modulated = fitted["modulator"][0], fitted["modulated"][0]
    export_model(modulator, tmp_path / "plain.npz")
    export_model(modulated, tmp_path / "via.npz")
    via = modulated.via_inputs_
    reached = load_evaluator(tmp_path / "via.npz").predict(via)
    np.testing.assert_allclose(reached, modulated.via_outputs_, atol=1e-6)
    plain = load_evaluator(tmp_path / "plain.npz").predict(via)
    assert np.max(np.abs(plain - reached)) > 0.1


@pytest.mark.parametrize("name", KINDS)
def test_file_holds_plain_arrays_and_a_versioned_header(fitted, name, tmp_path):
    estimator, _ = fitted[name]
    export_model(estimator, tmp_path / "model.npz")
    with np.load(tmp_path / "model.npz", allow_pickle=False) as archive:
        arrays = {key: archive[key] for key in archive.files}
    header = json.loads(str(arrays.pop("header")))
    assert header["format"] == "t2fmp-sklearn-model"
    assert header["version"] == FORMAT_VERSION
    assert header["estimator"] == type(estimator).__name__
    assert all(a.dtype.kind in "biuf" for a in arrays.values())


def test_evaluation_imports_numpy_alone(fitted, tmp_path):
    paths = {}
    for name in ("t2fmp", "modulated", "superposition", "gmr"):
        paths[name] = str(tmp_path / f"{name}.npz")
        export_model(fitted[name][0], paths[name])
    script = """
import json, sys
import t2fmp_sklearn.export
from t2fmp_sklearn.export import load_evaluator
values = {}
for name, path in json.loads(sys.argv[1]).items():
    evaluator = load_evaluator(path)
    values[name] = evaluator.predict([[0.3], [1.1]]).tolist()
    evaluator.predict_derivatives([[0.3]], order=2)
heavy = sorted({m.split(".")[0] for m in sys.modules}
               & {"sklearn", "scipy", "cvxpy", "pandas", "threadpoolctl"})
print(json.dumps([heavy, values]))
"""
    result = subprocess.run(
        [sys.executable, "-c", script, json.dumps(paths)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    heavy, values = json.loads(result.stdout)
    assert heavy == []
    for name, value in values.items():
        expected = fitted[name][0].predict([[0.3], [1.1]])
        np.testing.assert_allclose(value, expected, rtol=0, atol=1e-12 * 10)


def test_unsupported_and_unfitted_estimators_are_refused(letter):
    X, y, _ = letter
    with pytest.raises(TypeError, match="estimator must be a fitted"):
        export_model(LinearRegression().fit(X, y), io.BytesIO())
    with pytest.raises(NotFittedError):
        export_model(Type2FuzzyRegressor(4), io.BytesIO())
    superposition = TrajectorySuperposition(
        [("line", LinearRegression()), ("fuzzy", Type2FuzzyRegressor(4))]
    ).fit(X, y)
    with pytest.raises(TypeError, match="candidates all have fitted rules"):
        export_model(superposition, io.BytesIO())


def _rewritten(estimator, edit):
    """A model file of ``estimator`` with ``edit(header, arrays)`` applied."""
    file = io.BytesIO()
    export_model(estimator, file)
    file.seek(0)
    with np.load(file, allow_pickle=False) as archive:
        arrays = {key: archive[key] for key in archive.files}
    header = json.loads(str(arrays.pop("header")))
    edit(header, arrays)
    out = io.BytesIO()
    np.savez(out, header=np.array(json.dumps(header)), **arrays)
    out.seek(0)
    return out


def test_foreign_newer_or_damaged_files_are_refused(fitted):
    estimator, _ = fitted["t2fmp"]

    def newer(header, arrays):
        header["version"] = FORMAT_VERSION + 1

    def foreign(header, arrays):
        header["format"] = "something-else"

    def truncated(header, arrays):
        arrays["rules/0/centers"] = arrays["rules/0/centers"][:-1]

    def missing(header, arrays):
        del arrays["rules/1/upper_coef"]

    with pytest.raises(ValueError, match="reads versions 1 to"):
        load_evaluator(_rewritten(estimator, newer))
    with pytest.raises(ValueError, match="not a t2fmp-sklearn model file"):
        load_evaluator(_rewritten(estimator, foreign))
    with pytest.raises(ValueError, match="has shape"):
        load_evaluator(_rewritten(estimator, truncated))
    with pytest.raises(ValueError, match="field 'rules/1/upper_coef': missing"):
        load_evaluator(_rewritten(estimator, missing))
    pickled = io.BytesIO()
    np.save(pickled, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    pickled.seek(0)
    with pytest.raises(ValueError):  # numpy refuses to unpickle
        load_evaluator(pickled)


def test_evaluator_checks_its_inputs(fitted):
    evaluator = _roundtrip(fitted["t2fmp"][0])
    with pytest.raises(ValueError, match=r"shape \(n_samples, 1\)"):
        evaluator.predict(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"shape \(n_samples, 1\)"):
        evaluator.predict(np.zeros(3))
    with pytest.raises(ValueError, match="NaN or infinity"):
        evaluator.predict([[np.nan]])
    with pytest.raises(ValueError, match="NaN or infinity"):  # beyond a few samples
        evaluator.predict(np.r_[np.zeros(40), np.inf][:, None])
    with pytest.raises(ValueError, match="order must be 0, 1 or 2"):
        evaluator.predict_derivatives([[0.5]], order=3)
    with pytest.raises(ValueError, match="not finite"):
        evaluator.predict([[1e200]])


def test_exported_gmr_fields_are_the_conditional_of_the_estimator():
    from t2fmp_sklearn.baselines import ConditionalGaussians
    from t2fmp_sklearn.export._format import GMR_FIELDS

    assert tuple(GMR_FIELDS) == ConditionalGaussians._fields
