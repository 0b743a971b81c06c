"""The ``t2fmp demo`` command: runs on the embedded data, prints its tables."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import t2fmp_sklearn
from t2fmp_sklearn._cli import build_parser, demo_context, main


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
def test_demo_without_plots_writes_the_model_files_and_no_figure(tmp_path, capsys):
    main(["demo", "--no-plots", "--output-dir", str(tmp_path / "out")])
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert written == ["gmr.npz", "t2fmp.npz", "t2fmp_modulated.npz"]
    assert "Figures:" not in capsys.readouterr().out


def test_no_plots_keeps_the_output_folder_and_draws_nothing(tmp_path):
    args = build_parser().parse_args(
        ["demo", "--no-plots", "--output-dir", str(tmp_path / "out")]
    )
    context = demo_context(args)
    assert context.output_dir == tmp_path / "out" and not context.plots

    def draw(plt):
        raise AssertionError("a figure drawn with --no-plots")

    context.figure("clustering", draw)
    assert context.written == [] and not (tmp_path / "out").exists()
    plotted = demo_context(build_parser().parse_args(["demo"]))
    assert plotted.plots and plotted.output_dir == Path("demo_output")


def test_unknown_letter_is_rejected():
    with pytest.raises(SystemExit):
        build_parser().parse_args(["demo", "--letter", "?"])


@pytest.mark.parametrize(
    "argv",
    [
        ["demo"],
        ["fit", "demos.csv", "-o", "m.skops"],
        ["avoid", "m.skops", "--cloud", "c.txt", "-o", "a.skops"],
        ["plot", "m.skops", "-o", "m.png"],
    ],
    ids=lambda argv: argv[0],
)
@pytest.mark.parametrize("seed", ["-1", "4294967296", "1.5", "abc"])
def test_a_bad_seed_is_a_usage_error_without_traceback(argv, seed, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args([*argv, "--seed", seed])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert "argument --seed" in error and seed in error
    assert "Traceback" not in error


@pytest.mark.parametrize("seed", ["0", "4294967295"])
def test_seeds_in_range_are_accepted(seed):
    assert build_parser().parse_args(["demo", "--seed", seed]).seed == int(seed)


def test_demo_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["demo", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    for default in ("(default: G)", "(default: 0)", "(default: demo_output)"):
        assert default in help_text
    assert "model files are still written" in help_text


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
