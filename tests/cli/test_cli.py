"""The ``t2fmp demo`` command: runs on the embedded data, prints its tables."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import t2fmp_sklearn
from t2fmp_sklearn._cli import build_parser, main


@pytest.mark.slow
def test_demo_prints_every_section(capsys, tmp_path):
    assert main(["demo", "--output-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Gustafson-Kessel clustering of letter demonstrations" in out
    assert "converged=True" in out
    assert "T2FMP reproduction of letter demonstrations" in out
    for variant in ("T2FMP", "Type-1", "T2FMP (paper-exact)", "pointwise median"):
        assert variant in out


@pytest.mark.slow
def test_demo_writes_figures_when_matplotlib_is_present(tmp_path):
    pytest.importorskip("matplotlib")
    main(["demo", "--output-dir", str(tmp_path)])
    for name in ("clustering", "reproduction"):
        assert (tmp_path / f"{name}.png").stat().st_size > 0


@pytest.mark.slow
def test_demo_without_plots_writes_nothing(tmp_path, capsys):
    main(["demo", "--no-plots", "--output-dir", str(tmp_path / "out")])
    assert not (tmp_path / "out").exists()
    assert "Figures:" not in capsys.readouterr().out


def test_unknown_letter_is_rejected():
    with pytest.raises(SystemExit):
        build_parser().parse_args(["demo", "--letter", "?"])


@pytest.mark.slow
def test_module_entry_point_runs(tmp_path):
    # The package as imported here (installed or a source checkout).
    root = str(Path(t2fmp_sklearn.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": root}
    result = subprocess.run(
        [sys.executable, "-m", "t2fmp_sklearn", "demo", "--no-plots"],
        capture_output=True,
        text=True,
        check=True,
        cwd=tmp_path,
        timeout=300,
        env=env,
    )
    assert "G-K" in result.stdout or "Gustafson-Kessel" in result.stdout
