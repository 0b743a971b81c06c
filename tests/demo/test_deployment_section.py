"""The deployment section of the demonstration program."""

import numpy as np
import pytest

from t2fmp_sklearn.demo import DemoContext
from t2fmp_sklearn.demo._deployment import deployment_section
from t2fmp_sklearn.export import load_evaluator


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demo")
    # Without figures: the model files are written all the same.
    return folder, deployment_section(DemoContext(output_dir=folder, plots=False))


def test_evaluator_reproduces_every_exported_model(section):
    _, (_, table, _) = section
    assert list(table.index) == ["T2FMP", "T2FMP through 3 via-points", "GMR"]
    differences = table.filter(like="max |Δ").to_numpy()
    assert differences.shape == (3, 3)
    assert np.all(differences <= 1e-10)


def test_model_files_are_written_and_load_without_pickle(section):
    folder, (_, table, _) = section
    for stem in ("t2fmp", "t2fmp_modulated", "gmr"):
        path = folder / f"{stem}.npz"
        assert path.stat().st_size > 0
        with np.load(path, allow_pickle=False) as archive:
            assert len(archive.files) > 0
        assert np.all(np.isfinite(load_evaluator(path).predict([[0.5]])))
    assert np.all(table["file [kB]"] > 0)


def test_modulated_file_differs_from_the_learnt_one(section):
    folder, _ = section
    learnt = load_evaluator(folder / "t2fmp.npz")
    modulated = load_evaluator(folder / "t2fmp_modulated.npz")
    t = np.linspace(0.0, 2.0, 50)[:, None]
    assert np.abs(learnt.predict(t) - modulated.predict(t)).max() > 1e-3


def test_without_an_output_folder_nothing_is_left_behind(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    title, table, notes = deployment_section(DemoContext())
    assert "Deployment" in title and "allow_pickle=False" in notes
    assert list(tmp_path.iterdir()) == []


def test_the_controllers_call_is_timed_beside_predict(section):
    _, (_, table, notes) = section
    times = table[
        [
            "evaluator predict [µs]",
            "evaluator derivatives [µs]",
            "predict [µs]",
            "derivatives [µs]",
        ]
    ].to_numpy()
    assert np.all(np.isfinite(times)) and np.all(times > 0)
    np.testing.assert_allclose(
        table["derivatives / predict (evaluator)"],
        table["evaluator derivatives [µs]"] / table["evaluator predict [µs]"],
    )
    assert "predict_derivatives(X, order=2)" in notes
