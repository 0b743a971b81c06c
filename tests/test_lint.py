"""The code base is ruff-clean under the configuration in pyproject.toml."""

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


def test_slow_marker_is_registered_and_marks_whole_program_runs():
    if not (ROOT / "pyproject.toml").is_file():
        pytest.skip("not a source checkout")
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "--strict-markers"]
        + ["-m", "slow", "-p", "no:cacheprovider", "tests/benchmarks", "tests/cli"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    selected = result.stdout
    assert "test_quick_suite.py::test_run_all_quick_writes_every_results_file" in (
        selected
    )
    assert "test_cli.py::test_demo_prints_every_section" in selected
    assert "test_cli.py::test_unknown_letter_is_rejected" not in selected
