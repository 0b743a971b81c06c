"""skops persistence of every fitted public estimator, and a Dask-backed search."""

import zipfile

import numpy as np
import pytest

skops_io = pytest.importorskip(
    "skops.io", reason="skops is not installed (pip install 't2fmp-sklearn[export]')"
)

#: Types outside the package that a file may hold beyond skops' defaults: the
#: ``named_estimators_`` of a superposition is a scikit-learn ``Bunch`` (a dict).
ALSO_TRUSTED = {"sklearn.utils._bunch.Bunch"}

ALL = [
    "t2fmp",
    "modulator",
    "modulated",
    "superposition",
    "two_inputs",
    "gmr",
    "fmpec",
    "environment",
    "gk",
    "kmp",
]


def _outputs(estimator, X):
    """What an estimator computes at ``X``: its prediction (and scores)."""
    outputs = [np.asarray(estimator.predict(X), dtype=float)]
    if hasattr(estimator, "decision_function"):
        outputs.append(estimator.decision_function(X))
    if hasattr(estimator, "predict_derivatives"):
        outputs.extend(estimator.predict_derivatives(X, order=2))
    return outputs


@pytest.fixture(scope="module")
def every_fitted(fitted, other_fitted):
    return {**fitted, **other_fitted}


@pytest.mark.parametrize("name", ALL)
def test_skops_roundtrip_trusts_only_package_types(every_fitted, name):
    estimator, X = every_fitted[name]
    expected = _outputs(estimator, X)  # builds the packed stacks first
    data = skops_io.dumps(estimator)
    untrusted = skops_io.get_untrusted_types(data=data)
    foreign = [
        t
        for t in untrusted
        if not t.startswith("t2fmp_sklearn.") and t not in ALSO_TRUSTED
    ]
    assert foreign == []
    loaded = skops_io.loads(data, trusted=untrusted)
    assert type(loaded) is type(estimator)
    for actual, wanted in zip(_outputs(loaded, X), expected, strict=True):
        np.testing.assert_array_equal(actual, wanted)


@pytest.mark.parametrize("name", ["t2fmp", "modulated", "superposition", "fmpec"])
def test_skops_file_leaves_out_the_packed_stack(every_fitted, name, tmp_path):
    estimator, X = every_fitted[name]
    estimator.predict(X)  # the rule sets now hold their packed ModelStack
    path = tmp_path / "model.skops"
    skops_io.dump(estimator, path)
    with zipfile.ZipFile(path) as archive:
        schema = archive.read("schema.json").decode()
    assert "RuleSet" in schema
    assert "ModelStack" not in schema
    loaded = skops_io.load(path, trusted=skops_io.get_untrusted_types(file=path))
    # A superposition's rules hold its candidates' rule set.
    rules = getattr(loaded.rules_, "candidates", loaded.rules_)
    assert rules._stack is None  # rebuilt on first use
