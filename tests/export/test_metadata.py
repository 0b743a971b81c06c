"""The metadata of a model file: stored in its header, ignored by the evaluation."""

import io

import numpy as np
import pytest

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.export import export_model, load_evaluator


@pytest.fixture(scope="module")
def model():
    X, y, groups = make_letter_demos("A", n_demos=3, n_points=50, random_state=0)
    return Type2FuzzyRegressor(4, random_state=0).fit(X, y, groups=groups)


def test_metadata_round_trips_and_changes_no_prediction(model):
    metadata = {"output_columns": ["x", "y"], "input_range": [0.0, 1.96], "n": None}
    plain, tagged = io.BytesIO(), io.BytesIO()
    export_model(model, plain)
    export_model(model, tagged, metadata=metadata)
    plain.seek(0), tagged.seek(0)
    without, with_metadata = load_evaluator(plain), load_evaluator(tagged)
    assert with_metadata.header["metadata"] == metadata
    assert "metadata" not in without.header
    t = np.linspace(0.0, 2.0, 7)[:, None]
    np.testing.assert_array_equal(with_metadata.predict(t), without.predict(t))


@pytest.mark.parametrize("metadata", [["x"], {"f": print}])
def test_metadata_must_be_a_json_dict(model, metadata):
    with pytest.raises(TypeError):
        export_model(model, io.BytesIO(), metadata=metadata)
