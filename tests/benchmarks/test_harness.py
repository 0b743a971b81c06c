"""Tests of the benchmark harness (timing, provenance, results files, CLI)."""

import doctest
import importlib
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

BENCHMARKS_DIR = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def harness():
    # The scripts import the harness as a top-level module from their folder.
    sys.path.insert(0, str(BENCHMARKS_DIR))
    try:
        yield importlib.import_module("_harness")
    finally:
        sys.path.remove(str(BENCHMARKS_DIR))


# --------------------------------------------------------------------------
# Timing
# --------------------------------------------------------------------------


def test_time_callable_on_sleep_reports_per_call_time(harness):
    calls = []

    def nap():
        calls.append(None)
        time.sleep(0.002)

    timing = harness.time_callable(nap, repeat=3, min_time=0.001, warmup=2)
    # One call already exceeds min_time: no extra loops, calibration reused.
    assert timing.number == 1
    assert len(calls) == 2 + 3
    assert timing.n_runs == 3 and len(timing.times) == 3
    assert 0.002 <= timing.median < 1.0
    assert timing.iqr >= 0.0


def test_time_callable_loops_fast_callables_until_min_time(harness):
    timing = harness.time_callable(lambda: None, repeat=5, min_time=0.02)
    assert timing.number >= 10
    # The number of loops follows timeit's 1, 2, 5 sequence.
    digits = str(timing.number)
    assert digits[0] in "125" and set(digits[1:]) <= {"0"}
    # Times are per call: the calibration run itself lasted at least min_time.
    assert timing.times[0] * timing.number >= 0.02
    assert 0.0 < timing.median < 1e-3
    assert set(timing.as_dict()) == {"median", "iqr", "n_runs", "number"}


def test_time_callable_rejects_zero_repeat(harness):
    with pytest.raises(ValueError, match="repeat"):
        harness.time_callable(lambda: None, repeat=0)


# --------------------------------------------------------------------------
# Provenance
# --------------------------------------------------------------------------


def test_machine_info_fields(harness):
    info = harness.machine_info()
    assert set(info) == {"cpu", "logical_cores", "ram", "os", "python"}
    assert info["cpu"] and info["os"]
    assert info["logical_cores"] is None or info["logical_cores"] >= 1
    assert info["python"].startswith(".".join(map(str, sys.version_info[:2])))


@pytest.mark.parametrize(
    "text, expected",
    [
        ("model\t\t: 167\nmodel name\t: Fancy x86 CPU\n", "Fancy x86 CPU"),
        ("BogoMIPS\t: 50.00\nModel\t: Raspberry Pi 4\n", "Raspberry Pi 4"),
    ],
)
def test_cpu_model_from_cpuinfo(harness, tmp_path, text, expected):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(text)
    assert harness._cpu_model(cpuinfo) == expected
    assert harness._cpu_model(tmp_path / "absent")  # platform fallback, never empty


def test_library_versions(harness):
    versions = harness.library_versions(["numpy", "no-such-distribution-xyz"])
    assert versions == {
        "numpy": np.__version__,
        "no-such-distribution-xyz": "not installed",
    }
    own = harness.library_versions(["t2fmp-sklearn"])["t2fmp-sklearn"]
    assert own != "not installed"


def test_command_line_keeps_python_m_form(harness, monkeypatch):
    monkeypatch.setattr(
        sys, "orig_argv",
        ["/opt/py/bin/python3", "-m", "benchmarks.table_2", "--quick", "a b"],
    )
    assert harness.command_line() == "python -m benchmarks.table_2 --quick 'a b'"


def test_shared_data_dir_is_the_package_lookup(harness, monkeypatch, tmp_path):
    monkeypatch.setenv("T2FMP_DATA_DIR", str(tmp_path))
    assert harness.shared_data_dir() == tmp_path
    monkeypatch.setenv("T2FMP_DATA_DIR", str(tmp_path / "missing"))
    with pytest.raises(NotADirectoryError, match="T2FMP_DATA_DIR"):
        harness.shared_data_dir()


# --------------------------------------------------------------------------
# Markdown and results files
# --------------------------------------------------------------------------


def test_markdown_formatter_escapes_and_aligns(harness):
    frame = pd.DataFrame(
        {"name|id": ["a|b", "two\nlines", None], "value": [1.23456, np.nan, 3.0]}
    )
    lines = harness.dataframe_to_markdown(frame).splitlines()
    assert lines[0] == r"| name\|id | value |"
    assert lines[1] == "| --- | ---: |"
    assert lines[2] == r"| a\|b | 1.235 |"
    assert lines[3] == "| two lines |  |"
    assert lines[4] == "|  | 3 |"
    # Every row has the same number of unescaped separators.
    unescaped = [line.replace(r"\|", "").count("|") for line in lines]
    assert len(set(unescaped)) == 1


def test_markdown_formatter_writes_a_meaningful_index(harness):
    frame = pd.DataFrame({"Et": [0.5]}, index=pd.Index(["T2FMP"], name="method"))
    text = harness.dataframe_to_markdown(frame, float_format="{:.2f}")
    assert text.splitlines() == [
        "| method | Et |",
        "| --- | ---: |",
        "| T2FMP | 0.50 |",
    ]
    assert "method" not in harness.dataframe_to_markdown(frame, index=False)


def test_results_writer_writes_md_and_csv_with_header(harness, tmp_path):
    ours = pd.DataFrame(
        {"Tc": [0.11, 0.32], "Et": [2.5, 1.3]}, index=pd.Index([2, 5], name="L")
    )
    writer = harness.ResultsWriter(
        "table_x", "Table X: learning", seed=7, output_dir=tmp_path / "out",
        notes="Letter A, embedded data.", libraries=["numpy", "pandas"],
        command="python benchmarks/table_x.py --quick",
    )
    writer.add_table(ours, heading="Letter A", paper={"Et": [2.54, 1.287]})
    writer.add_table(ours * 2, heading="Letter G", notes="Doubled.")
    md_path, csv_path = writer.write()
    assert md_path == tmp_path / "out" / "table_x.md"

    md = md_path.read_text()
    assert md.startswith("# Table X: learning\n")
    assert "- Command: `python benchmarks/table_x.py --quick`" in md
    assert "- Seed: 7" in md
    assert "- Mode: full" in md
    stamp = md.split("- Date (UTC): ")[1].splitlines()[0]
    assert datetime.fromisoformat(stamp).utcoffset().total_seconds() == 0
    assert "- Machine: " in md and "logical cores" in md
    assert f"numpy {np.__version__}" in md and f"pandas {pd.__version__}" in md
    assert "Letter A, embedded data." in md
    assert md.index("## Letter A") < md.index("## Letter G") < md.index("Doubled.")
    # The paper's figure sits right after our column of the same name.
    assert "| L | Tc | Et | Et (paper) |" in md
    assert "| 2 | 0.11 | 2.5 | 2.54 |" in md

    table = pd.read_csv(csv_path)
    assert list(table.columns) == ["section", "L", "Tc", "Et", "Et (paper)"]
    assert table["section"].tolist() == ["Letter A"] * 2 + ["Letter G"] * 2
    np.testing.assert_allclose(table["Et"], [2.5, 1.3, 5.0, 2.6])


def test_results_writer_from_args_states_quick_mode(harness, tmp_path):
    args = harness.make_parser().parse_args(
        ["--quick", "--seed", "4", "--output-dir", str(tmp_path)]
    )
    writer = harness.ResultsWriter.from_args(args, "q", "Quick", notes="n")
    writer.add_table(pd.DataFrame({"Et": [1.0]}))
    md_path, _ = writer.write()
    md = md_path.read_text()
    assert md_path.parent == tmp_path
    assert "- Seed: 4" in md and "- Mode: quick" in md


def test_results_writer_rejects_bad_sections(harness, tmp_path):
    writer = harness.ResultsWriter("t", "T", seed=0, output_dir=tmp_path)
    frame = pd.DataFrame({"Et": [1.0]})
    with pytest.raises(ValueError, match="match none of ours"):
        writer.add_table(frame, paper={"St": [0.1]})
    writer.add_table(frame, heading="A")
    with pytest.raises(ValueError, match="already exists"):
        writer.add_table(frame, heading="A")


def test_harness_doctests(harness):
    result = doctest.testmod(harness)
    assert result.attempted > 0 and result.failed == 0


# --------------------------------------------------------------------------
# Progress and command line
# --------------------------------------------------------------------------


def test_progress_fallback_without_tqdm(harness, monkeypatch, capsys):
    # A None entry in sys.modules makes `import tqdm` raise ImportError.
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert list(harness.progress(range(3), "fit")) == [0, 1, 2]
    err = capsys.readouterr().err.splitlines()
    assert err == ["fit 1/3", "fit 2/3", "fit 3/3"]
    assert list(harness.progress((i for i in range(2)), "gen")) == [0, 1]
    assert capsys.readouterr().err.splitlines() == ["gen 1/?", "gen 2/?"]


def test_progress_fallback_prints_about_twenty_lines(harness, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert sum(harness.progress(range(1000), "run")) == sum(range(1000))
    err = capsys.readouterr().err.splitlines()
    assert 15 <= len(err) <= 25 and err[-1] == "run 1000/1000"


def test_progress_with_tqdm(harness, capsys):
    pytest.importorskip("tqdm")
    assert list(harness.progress(range(4), "tq")) == [0, 1, 2, 3]
    assert "tq" in capsys.readouterr().err


def test_run_main_common_and_extra_flags(harness, tmp_path):
    seen = {}

    def main(args):
        seen.update(vars(args))
        return 3

    def extra(parser):
        parser.add_argument("--letters", default="A")

    code = harness.run_main(
        main, add_arguments=extra,
        argv=["--quick", "--seed", "5", "--output-dir", str(tmp_path)],
    )
    assert code == 3
    assert seen == {"quick": True, "seed": 5, "output_dir": tmp_path, "letters": "A"}
    harness.run_main(main, argv=[])
    assert seen["quick"] is False and seen["seed"] == 0
    assert seen["output_dir"] == BENCHMARKS_DIR / "results"


def test_a_quick_run_writes_to_a_new_temporary_folder(
    harness, tmp_path, monkeypatch, capsys
):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    seen = []
    harness.run_main(lambda args: seen.append(args.output_dir), argv=["--quick"])
    harness.run_main(lambda args: seen.append(args.output_dir), argv=["--quick"])
    first, second = seen
    assert first.is_dir() and first.parent == tmp_path
    assert second != first  # a fresh folder per run
    assert str(first) in capsys.readouterr().out
    # Given explicitly, the folder is kept, quick or not; full runs keep the default.
    harness.run_main(
        lambda args: seen.append(args.output_dir),
        argv=["--quick", "--output-dir", str(tmp_path / "mine")],
    )
    assert seen[-1] == tmp_path / "mine"
