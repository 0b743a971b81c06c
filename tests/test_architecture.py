"""The structure of the package: dependencies, module sizes, no copy-and-mutate."""

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import t2fmp_sklearn
from t2fmp_sklearn.fuzzy import Type2FuzzyModel, predict_model

PACKAGE = Path(t2fmp_sklearn.__file__).parent
MODULES = sorted(PACKAGE.rglob("*.py"))

#: Shared by every subpackage, and so importable from any of them.
SHARED = {"utils", "_fuzzy_math"}

#: Longest module, in lines.
MAX_LINES = 800


def _name(path):
    return path.relative_to(PACKAGE).as_posix()


def _relative_imports(path):
    """``(target module parts, imported names)`` of every relative import."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = list(path.relative_to(PACKAGE).parts[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = here[: len(here) - (node.level - 1)]
            target = base + (node.module.split(".") if node.module else [])
            yield target, [alias.name for alias in node.names]


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_no_private_helper_crosses_subpackages(path):
    own = path.relative_to(PACKAGE).parts[0]
    for target, names in _relative_imports(path):
        if not target or target[0] in SHARED or target[0] == own:
            continue
        private = [name for name in names if name.startswith("_")]
        assert not private, f"{_name(path)} imports {private} from {target}"


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_modules_stay_short(path):
    n_lines = len(path.read_text(encoding="utf-8").splitlines())
    assert n_lines <= MAX_LINES, f"{_name(path)} has {n_lines} lines"


def _copy_and_mutate(tree):
    """Calls of ``copy.copy`` and ``object.__new__``, and uses of ``__dict__``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr == "__dict__":
            yield "__dict__"
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            owner = node.func.value
            if isinstance(owner, ast.Name) and (owner.id, node.func.attr) in {
                ("copy", "copy"),
                ("object", "__new__"),
            }:
                yield f"{owner.id}.{node.func.attr}"


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_fitted_estimators_are_built_not_copied_and_mutated(path):
    found = list(_copy_and_mutate(ast.parse(path.read_text(encoding="utf-8"))))
    assert not found, f"{_name(path)} uses {found}"


# The packed reproduction loaded on its own, with the libraries beyond NumPy made
# unimportable; it prints the reproduction of the model given as JSON.
_NUMPY_ONLY = """
import importlib.abc, json, sys, types

class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {"sklearn", "scipy", "cvxpy", "pandas",
                                  "threadpoolctl"}:
            raise ImportError(name + " imported by the packed reproduction")

sys.meta_path.insert(0, Refuse())
root = sys.argv[1]
for name, folder in (("t2fmp_sklearn", root), ("t2fmp_sklearn.fuzzy", root + "/fuzzy")):
    package = types.ModuleType(name)  # the package without its __init__
    package.__path__ = [folder]
    sys.modules[name] = package

import numpy as np
from t2fmp_sklearn.fuzzy._model import Type2FuzzyModel, predict_model
from t2fmp_sklearn.fuzzy._stack import ModelStack

fields = json.loads(sys.stdin.read())
model = Type2FuzzyModel(**{
    k: np.asarray(v) if isinstance(v, list) else v for k, v in fields.items()
})
X = np.linspace(-1.0, 2.0, 7)[:, None]
derivatives = ModelStack([model]).predict_derivatives(X, order=2)
print(json.dumps([predict_model(model, X).tolist(), derivatives[2].tolist()]))
"""


def test_packed_reproduction_needs_numpy_alone():
    rng = np.random.default_rng(0)
    n_rules = 4
    model = Type2FuzzyModel(
        centers=np.c_[np.linspace(0.0, 1.0, n_rules), rng.normal(size=n_rules)],
        covariances=np.tile(np.diag([0.05, 0.2]), (n_rules, 1, 1)),
        norm_matrices=np.tile(np.diag([2.0, 0.5]), (n_rules, 1, 1)),
        input_norms=np.full((n_rules, 1, 1), 2.0),
        membership_spread=np.full(n_rules, 0.1),
        lower_coef=rng.normal(size=(n_rules, 2)),
        upper_coef=rng.normal(size=(n_rules, 2)) + 0.5,
        pinned=np.zeros(n_rules, dtype=bool),
        fuzzifier=2.0,
        interval="proportional",
        softening=np.full(n_rules, 0.05),
    )
    fields = {
        k: v.tolist() if isinstance(v, np.ndarray) else v
        for k, v in model._asdict().items()
    }
    result = subprocess.run(
        [sys.executable, "-c", _NUMPY_ONLY, str(PACKAGE)],
        input=json.dumps(fields),
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    values, hessians = json.loads(result.stdout)
    X = np.linspace(-1.0, 2.0, 7)[:, None]
    np.testing.assert_allclose(values, predict_model(model, X), rtol=1e-12)
    assert np.all(np.isfinite(hessians))


#: The namedtuple API: the one exception to "no private attribute of another object".
NAMEDTUPLE_API = {"_replace", "_fields", "_asdict", "_make", "_field_defaults"}


def _own(node):
    """Whether ``node`` is ``self`` or ``cls``."""
    return isinstance(node, ast.Name) and node.id in ("self", "cls")


def _private_reads(tree):
    """``(line, expression)`` of every read of another object's private attribute:
    ``other._name`` and ``getattr(other, "_name")``, ``self`` and ``cls`` aside."""
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not (node.attr.startswith("__") and node.attr.endswith("__"))
            and node.attr not in NAMEDTUPLE_API
            and not _own(node.value)
        ):
            yield node.lineno, ast.unparse(node)
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("getattr", "hasattr", "setattr", "delattr")
            and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant)
            and isinstance(node.args[1].value, str)
            and node.args[1].value.startswith("_")
            and not _own(node.args[0])
        ):
            yield node.lineno, ast.unparse(node)


def test_private_read_detector_finds_attribute_and_getattr_reads():
    tree = ast.parse(
        "a = est._rules\nb = getattr(est, '_cache')\nc = self._own\n"
        "d = model._replace(x=1)\ne = type(x).__name__\n"
    )
    assert [line for line, _ in _private_reads(tree)] == [1, 2]


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_no_private_attribute_of_another_object_is_read(path):
    reads = list(_private_reads(ast.parse(path.read_text(encoding="utf-8"))))
    assert not reads, f"{_name(path)} reads private attributes: {reads}"
