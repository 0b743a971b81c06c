"""load_estimator: skops files loaded through the package's explicit allow-list."""

import importlib
import inspect
import io
import json
import zipfile

import numpy as np
import pytest
from sklearn.compose import TransformedTargetRegressor

from t2fmp_sklearn import TrajectoryModulator, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.export import (
    ModelFileError,
    export_model,
    load_estimator,
    trusted_types,
)
from t2fmp_sklearn.fuzzy import OutputBounds
from t2fmp_sklearn.orientation import QuaternionTangentSpace

sio = pytest.importorskip(
    "skops.io", reason="skops is not installed (pip install 't2fmp-sklearn[export]')"
)


@pytest.fixture(scope="module")
def pose_fitted():
    X, Y, groups = make_pose_demos(n_demos=3, random_state=0)
    pose = TransformedTargetRegressor(
        Type2FuzzyRegressor(6, random_state=0),
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    ).fit(X, Y, groups=groups)
    modulator = TrajectoryModulator(pose).fit(X, Y, groups=groups)
    return {"pose": (pose, X[::5]), "pose_modulator": (modulator, X[::5])}


@pytest.fixture(scope="module")
def baselines_fitted(letter):
    """HSMM, ProMP and DMP, where their optional dependencies are installed."""
    X, y, groups = letter
    from t2fmp_sklearn.baselines import DMPRegressor, HSMMRegressor, ProMPRegressor

    found = {}
    for name, cls, module in (
        ("hsmm", HSMMRegressor, "hmmlearn"),
        ("promp", ProMPRegressor, "movement_primitives"),
        ("dmp", DMPRegressor, "movement_primitives"),
    ):
        try:
            importlib.import_module(module)
        except ImportError:
            continue
        found[name] = (cls().fit(X, y, groups=groups), X[::7])
    return found


@pytest.fixture(scope="module")
def every_fitted(fitted, other_fitted, pose_fitted, baselines_fitted, letter):
    X, y, groups = letter
    bounded = Type2FuzzyRegressor(
        4, constraints=[OutputBounds(lower=-2.0, upper=2.0)], random_state=0
    ).fit(X, y, groups=groups)
    return {
        **fitted,
        **other_fitted,
        **pose_fitted,
        **baselines_fitted,
        "bounded": (bounded, X[::7]),
    }


def _outputs(estimator, X):
    """What an estimator computes at ``X``: its prediction (and scores)."""
    outputs = [np.asarray(estimator.predict(X), dtype=float)]
    if hasattr(estimator, "decision_function"):
        outputs.append(estimator.decision_function(X))
    try:
        outputs.extend(estimator.predict_derivatives(X, order=2))
    except (AttributeError, NotImplementedError):  # none (ProMP, a pose primitive)
        pass
    return outputs


ESTIMATORS = [
    "t2fmp",
    "modulator",
    "modulated",
    "superposition",
    "joint_superposition",
    "two_inputs",
    "gmr",
    "fmpec",
    "environment",
    "gk",
    "kmp",
    "pose",
    "pose_modulator",
    "bounded",
    "hsmm",
    "promp",
    "dmp",
]


@pytest.mark.parametrize("name", ESTIMATORS)
def test_every_trusted_estimator_round_trips(every_fitted, name):
    if name not in every_fitted:
        pytest.skip(f"the optional dependency of {name} is not installed")
    estimator, X = every_fitted[name]
    expected = _outputs(estimator, X)
    try:
        data = sio.dumps(estimator)
    except TypeError as error:  # an object skops cannot state
        pytest.skip(f"skops cannot save {type(estimator).__name__}: {error}")
    assert set(sio.get_untrusted_types(data=data)) <= trusted_types()
    loaded = load_estimator(io.BytesIO(data))
    assert type(loaded) is type(estimator)
    for actual, wanted in zip(_outputs(loaded, X), expected, strict=True):
        np.testing.assert_array_equal(actual, wanted)


def test_trusted_types_are_classes_named_exactly():
    for name in trusted_types():
        module, _, attribute = name.rpartition(".")
        try:
            value = importlib.import_module(module)
        except ImportError:  # an optional dependency (hmmlearn, movement_primitives)
            continue
        for part in attribute.split("."):
            value = getattr(value, part)
        assert inspect.isclass(value), name
    assert not any(name.endswith(".") for name in trusted_types())


def test_a_file_path_loads_and_a_missing_file_is_named(fitted, tmp_path):
    estimator, X = fitted["t2fmp"]
    sio.dump(estimator, tmp_path / "model.skops")
    loaded = load_estimator(tmp_path / "model.skops")
    np.testing.assert_array_equal(loaded.predict(X), estimator.predict(X))
    with pytest.raises(FileNotFoundError):
        load_estimator(tmp_path / "missing.skops")


def _with_call(estimator, module, function, args):
    """The skops file of ``estimator`` with an attribute that calls
    ``module.function(*args)`` when the file is loaded."""
    data = sio.dumps(estimator)
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    schema = json.loads(members["schema.json"])
    arguments = json.loads(
        zipfile.ZipFile(io.BytesIO(sio.dumps(tuple(args)))).read("schema.json")
    )
    for key in ("protocol", "_skops_version"):
        arguments.pop(key)
    attributes = schema["content"]  # the estimator's attribute dict
    attributes["key_types"]["content"].append(attributes["key_types"]["content"][0])
    attributes["content"]["payload"] = {
        "__class__": function,
        "__module__": module,
        "__loader__": "ConstructorFromReduceNode",
        "content": arguments,
    }
    members["schema.json"] = json.dumps(schema).encode()
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as archive:
        for name, content in members.items():
            archive.writestr(name, content)
    return out.getvalue()


#: Arguments of ``t2fmp sample`` that make it write a table.
SAMPLE = ["--num", "3", "--start", "0", "--stop", "1"]


@pytest.fixture
def crafted(fitted, tmp_path):
    """Files that, loaded with the prefix recipe, run package code; and the file
    each call would write."""
    estimator, _ = fitted["t2fmp"]
    npz = tmp_path / "model.npz"
    export_model(estimator, npz)
    targets = {
        "writer": tmp_path / "written.npz",
        "cli_model": tmp_path / "written.skops",
        "main": tmp_path / "sampled.csv",
    }
    calls = {
        "writer": (
            "t2fmp_sklearn.export._format",
            "write_model_file",
            (str(targets["writer"]), {}, {}),
        ),
        "cli_model": (
            "t2fmp_sklearn._model_file",
            "save_model",
            (str(targets["cli_model"]), {}),
        ),
        "main": (
            "t2fmp_sklearn._cli",
            "main",
            (["sample", str(npz), *SAMPLE, "-o", str(targets["main"])],),
        ),
    }
    return {
        name: (_with_call(estimator, *call), targets[name])
        for name, call in calls.items()
    }


@pytest.mark.parametrize("name", ["writer", "cli_model", "main"])
def test_a_file_calling_a_package_function_is_refused_and_runs_nothing(
    crafted, name, fitted
):
    data, target = crafted[name]
    with pytest.raises(ModelFileError, match="does not load") as caught:
        load_estimator(io.BytesIO(data))
    function = {"writer": "write_model_file", "cli_model": "save_model"}
    assert function.get(name, "main") in str(caught.value)
    assert not target.exists()
    # The same file, loaded with a name-prefix check, runs the call.
    untrusted = sio.get_untrusted_types(data=data)
    assert all(t.startswith("t2fmp_sklearn.") for t in untrusted)
    loaded = sio.loads(data, trusted=untrusted)
    assert target.exists()
    X = fitted["t2fmp"][1]
    np.testing.assert_array_equal(loaded.predict(X), fitted["t2fmp"][0].predict(X))


def test_a_file_naming_a_module_to_import_is_refused_before_the_import(fitted):
    import sys

    # Importing t2fmp_sklearn.__main__ would run the command line.
    data = _with_call(fitted["t2fmp"][0], "t2fmp_sklearn.__main__", "main", ())
    assert "t2fmp_sklearn.__main__" not in sys.modules
    with pytest.raises(ModelFileError, match=r"t2fmp_sklearn\.__main__\.main"):
        load_estimator(io.BytesIO(data))
    assert "t2fmp_sklearn.__main__" not in sys.modules


def test_foreign_and_damaged_files_raise_model_file_errors(fitted):
    estimator, _ = fitted["t2fmp"]
    with pytest.raises(ModelFileError, match="builtins.print"):
        load_estimator(io.BytesIO(sio.dumps({"f": print})))
    with pytest.raises(ModelFileError, match="not a readable model file"):
        load_estimator(io.BytesIO(b"not a zip archive"))
    data = sio.dumps(estimator)
    with pytest.raises(ModelFileError, match="not a readable model file"):
        load_estimator(io.BytesIO(data[: len(data) // 2]))
    # A type named by the caller is trusted too.
    assert load_estimator(io.BytesIO(sio.dumps({"f": len})), trusted=["builtins.len"])
    with pytest.raises(TypeError, match="sequence of type names"):
        load_estimator(io.BytesIO(data), trusted="builtins.len")
