"""The code base is ruff-clean under the configuration in pyproject.toml."""

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_check_is_clean():
    if not (ROOT / "pyproject.toml").is_file():
        pytest.skip("not a source checkout")
    ruff = shutil.which("ruff")
    command = [ruff] if ruff else [sys.executable, "-m", "ruff"]
    result = subprocess.run(
        [*command, "check", "."], cwd=ROOT, capture_output=True, text=True
    )
    if "No module named ruff" in result.stderr:
        pytest.skip("ruff is not installed (extra 'test')")
    assert result.returncode == 0, result.stdout + result.stderr



def _marks(path, name):
    """Names of the pytest marks of test function ``name`` in the file ``path``."""
    spec = importlib.util.spec_from_file_location(f"_marked_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return {mark.name for mark in getattr(getattr(module, name), "pytestmark", [])}


def test_slow_marker_is_registered_and_marks_whole_program_runs(pytestconfig):
    registered = [line.split(":")[0] for line in pytestconfig.getini("markers")]
    assert "slow" in registered
    tests = ROOT / "tests"
    assert "slow" in _marks(
        tests / "benchmarks" / "test_quick_suite.py",
        "test_run_all_quick_writes_every_results_file",
    )
    cli = tests / "cli" / "test_cli.py"
    assert "slow" in _marks(cli, "test_module_entry_point_runs")
    assert "slow" in _marks(tests / "test_docs.py", "test_example_script_runs")
    assert "slow" not in _marks(cli, "test_unknown_letter_is_rejected")
