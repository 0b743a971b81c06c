"""skops files of the fitted estimators: what they store (the round trips through
load_estimator are in test_load_estimator.py)."""

import zipfile

import pytest

from t2fmp_sklearn.export import load_estimator

skops_io = pytest.importorskip(
    "skops.io", reason="skops is not installed (pip install 't2fmp-sklearn[export]')"
)


@pytest.fixture(scope="module")
def every_fitted(fitted, other_fitted):
    return {**fitted, **other_fitted}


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
    loaded = load_estimator(path)
    # A superposition's rules hold its candidates' rule set.
    rules = getattr(loaded.rules_, "candidates", loaded.rules_)
    assert rules._stack is None  # rebuilt on first use
