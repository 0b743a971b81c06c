"""Smoke test of the benchmark suite: every script runs quickly and writes results.

The numbers are not checked (they are measurements, and quick sizes are not results);
this proves that every script of ``benchmarks/`` runs to the end and writes its
Markdown and CSV files, through ``benchmarks/run_all.py`` as a user would run it.
"""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
BENCHMARKS_DIR = REPO_ROOT / "benchmarks"


def _scripts():
    """The benchmark scripts, discovered as ``run_all.py`` documents it."""
    found = [*BENCHMARKS_DIR.glob("table_*.py"), *BENCHMARKS_DIR.glob("bench_*.py")]
    return sorted(path.name for path in found)


@pytest.mark.slow
def test_run_all_quick_writes_every_results_file(tmp_path):
    env = dict(os.environ)
    env.update(
        PYTHONPATH=str(REPO_ROOT),
        MPLBACKEND="Agg",
        OMP_NUM_THREADS="1",
        OPENBLAS_NUM_THREADS="1",
    )
    completed = subprocess.run(
        [
            sys.executable,
            str(BENCHMARKS_DIR / "run_all.py"),
            "--quick",
            "--output-dir",
            str(tmp_path),
        ],
        cwd=REPO_ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert completed.returncode == 0, completed.stdout + completed.stderr[-4000:]

    summary = pd.read_csv(tmp_path / "run_all.csv")
    # Every discovered script ran once, succeeded, and named its results files.
    assert sorted(summary["script"]) == _scripts()
    assert (summary["status"] == "ok").all(), summary.to_string()
    for script, files in zip(summary["script"], summary["files"], strict=True):
        written = files.split()
        suffixes = {Path(name).suffix for name in written}
        assert {".md", ".csv"} <= suffixes, f"{script} wrote {written}"
        for name in written:
            path = tmp_path / name
            assert path.stat().st_size > 0, f"{script}: {name} is empty"
            if path.suffix == ".md":
                # Quick numbers must never pass for results.
                assert "Mode: quick" in path.read_text(encoding="utf-8")
            if path.suffix == ".csv":
                assert len(pd.read_csv(path)) > 0, f"{script}: {name} has no rows"


def test_run_all_reports_a_failing_script(tmp_path):
    # A failing script must make the suite fail: run_all's own discovery is not
    # used here, so run its runner on a script that exits with an error.
    sys.path.insert(0, str(BENCHMARKS_DIR))
    try:
        import run_all
    finally:
        sys.path.remove(str(BENCHMARKS_DIR))
    broken = tmp_path / "bench_broken.py"
    broken.write_text("raise SystemExit('broken on purpose')\n", encoding="utf-8")
    row, stderr = run_all.run_script(broken, [], tmp_path, timeout=60)
    assert row["status"] == "FAIL" and row["exit code"] == 1
    assert "broken on purpose" in stderr
    silent = tmp_path / "bench_silent.py"
    silent.write_text("pass\n", encoding="utf-8")
    row, _ = run_all.run_script(silent, [], tmp_path, timeout=60)
    assert row["status"].startswith("FAIL (no .md and .csv")


def _results_snapshot():
    """Size and modification time of every committed results file."""
    folder = BENCHMARKS_DIR / "results"
    return {
        path.name: (path.stat().st_size, path.stat().st_mtime_ns)
        for path in folder.iterdir()
    }


def test_run_all_quick_without_output_dir_leaves_the_results_untouched(
    tmp_path, monkeypatch, capsys
):
    # run_all's plumbing on a stand-in script (the real ones take minutes): it
    # writes its results into the folder given by --output-dir.
    sys.path.insert(0, str(BENCHMARKS_DIR))
    try:
        import _harness
        import run_all
    finally:
        sys.path.remove(str(BENCHMARKS_DIR))
    script = tmp_path / "bench_stand_in.py"
    script.write_text(
        "import sys\nfrom pathlib import Path\n"
        "folder = Path(sys.argv[sys.argv.index('--output-dir') + 1])\n"
        "assert '--quick' in sys.argv\n"
        "(folder / 'stand_in.md').write_text('Mode: quick')\n"
        "(folder / 'stand_in.csv').write_text('a\\n1\\n')\n",
        encoding="utf-8",
    )
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    monkeypatch.setattr(run_all, "discover", lambda only=None: [script])
    before = _results_snapshot()
    code = _harness.run_main(
        run_all.main, add_arguments=run_all.add_arguments, argv=["--quick"]
    )
    assert code == 0
    assert _results_snapshot() == before
    (folder,) = scratch.iterdir()  # the one temporary folder of the run
    assert sorted(p.name for p in folder.iterdir()) == [
        "run_all.csv",
        "run_all.md",
        "stand_in.csv",
        "stand_in.md",
    ]
    assert str(folder) in capsys.readouterr().out
