"""The commands of ``t2fmp`` on a user's files: fit, replan, avoid, export, sample,
plot, their help, their exit status and their model files."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import t2fmp_sklearn
from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn._cli import build_parser, main
from t2fmp_sklearn._commands import held_out_scores, read_demonstrations, split_unit
from t2fmp_sklearn._model_file import load_model
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.export import export_model, load_evaluator, trusted_types
from t2fmp_sklearn.metrics import trajectory_error

pytest.importorskip("skops")

COMMANDS = ["fit", "replan", "avoid", "export", "sample", "plot"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A CSV of 4 demonstrations (letter G, metres) and a disk across the path."""
    folder = tmp_path_factory.mktemp("user")
    X, y, groups = make_letter_demos("G", n_demos=4, n_points=60, random_state=0)
    y = y / 10.0
    table = pd.DataFrame(
        {"demo": groups, "t [s]": X[:, 0], "x [m]": y[:, 0], "y [m]": y[:, 1]}
    )
    table.to_csv(folder / "demos.csv", index=False)
    path = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    centre = path.predict([[1.0]])[0]  # the obstacle sits on the path at t = 1 s
    disk = centre + 0.2 * make_point_cloud("disk", 300, random_state=0)
    np.savetxt(folder / "cloud.txt", disk)
    return {"folder": folder, "X": X, "y": y, "groups": groups, "centre": centre}


def run(argv, capsys):
    """Exit status and standard output of ``t2fmp argv``."""
    status = main([str(a) for a in argv])
    return status, capsys.readouterr().out


@pytest.fixture(scope="module")
def fitted(files):
    folder = files["folder"]
    assert (
        main(
            [
                "fit",
                str(folder / "demos.csv"),
                "-o",
                str(folder / "g.skops"),
                "--clusters",
                "6",
            ]
        )
        == 0
    )
    return folder / "g.skops"


def test_whole_chain_from_a_csv_to_a_table_and_a_figure(files, fitted, capsys):
    folder = files["folder"]
    out = folder / "chain"
    out.mkdir()
    status, text = run(
        ["replan", fitted, "--via", "1.8,0.3,-0.5", "-o", out / "r.skops"], capsys
    )
    assert status == 0 and "1 via-point" in text
    status, text = run(
        [
            "avoid",
            out / "r.skops",
            "--cloud",
            folder / "cloud.txt",
            "-o",
            out / "a.skops",
            "--environment-clusters",
            "8",
        ],
        capsys,
    )
    gamma = float(re.search(r"certified smallest Γ along the path (\S+)", text)[1])
    assert status == 0 and gamma >= 1.0 and "collision-free" in text
    assert run(["export", out / "a.skops", "-o", out / "a.npz"], capsys)[0] == 0
    assert run(["sample", out / "a.npz", "-o", out / "traj.csv"], capsys)[0] == 0
    assert (
        run(["plot", out / "a.skops", "-o", out / "fig.png", "--dpi", "30"], capsys)[0]
        == 0
    )

    table = pd.read_csv(out / "traj.csv")
    assert list(table.columns) == [
        "t [s]",
        "x [m]",
        "y [m]",
        "x_vel [m/s]",
        "y_vel [m/s]",
        "x_acc [m/s^2]",
        "y_acc [m/s^2]",
    ]
    # As recorded: 60 samples over the demonstrations' time range.
    np.testing.assert_allclose(table["t [s]"], files["X"][files["groups"] == 0, 0])
    evaluator = load_evaluator(out / "a.npz")
    position, velocity, acceleration = evaluator.predict_derivatives(
        table[["t [s]"]].to_numpy(), order=2
    )
    np.testing.assert_allclose(table.iloc[:, 1:3], position, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(table.iloc[:, 3:5], velocity[:, :, 0], rtol=1e-9)
    np.testing.assert_allclose(table.iloc[:, 5:], acceleration[:, :, 0, 0], rtol=1e-9)
    # The path passes its via-point and stays out of the obstacle's Γ < 1.
    np.testing.assert_allclose(evaluator.predict([[1.8]]), [[0.3, -0.5]], atol=1e-9)
    content = load_model(out / "a.skops")
    assert content["steps"] == ["fit", "replan", "avoid"]
    assert content["environment"].score_samples(position).min() >= 1.0
    assert (out / "fig.png").stat().st_size > 10_000


def test_fit_prints_the_summary_and_stores_the_columns(files, fitted, capsys):
    status, text = run(
        [
            "fit",
            files["folder"] / "demos.csv",
            "-o",
            files["folder"] / "again.skops",
            "--clusters",
            "6",
        ],
        capsys,
    )
    assert status == 0
    assert "demonstrations: 4" in text and "samples: 240" in text
    error = float(re.search(r"held-out error.*: (\S+) m", text)[1])
    coverage = float(re.search(r"band coverage.*: (\S+)%", text)[1]) / 100
    assert re.search(r"RMS acceleration .*: \S+ m/s²", text)
    model = Type2FuzzyRegressor(6, random_state=0)
    expected = held_out_scores(model, files["X"], files["y"], files["groups"])
    assert (error, coverage) == pytest.approx(expected, rel=1e-3, abs=1e-3)
    content = load_model(fitted)
    assert content["input_columns"] == ["t"] and content["input_units"] == ["s"]
    assert content["output_columns"] == ["x", "y"]
    assert content["output_units"] == ["m", "m"]


def test_held_out_scores_are_those_of_a_naive_loop(files):
    X, y, groups = files["X"], files["y"], files["groups"]
    model = Type2FuzzyRegressor(6, random_state=0)
    error, coverage = held_out_scores(model, X, y, groups)
    errors, inside, total = [], 0, 0
    for h in range(4):
        fold = Type2FuzzyRegressor(6, random_state=0).fit(
            X[groups != h], y[groups != h], groups=groups[groups != h]
        )
        mean, std = fold.predict(X[groups == h], return_std=True)
        errors.append(np.mean(np.hypot(*(y[groups == h] - mean).T)))
        for value, m, s in zip(
            y[groups == h].ravel(), mean.ravel(), std.ravel(), strict=True
        ):
            inside += abs(value - m) <= 1.96 * s
            total += 1
    assert error == pytest.approx(np.mean(errors))
    assert coverage == pytest.approx(inside / total)
    assert np.isnan(
        held_out_scores(model, X[groups == 0], y[groups == 0], groups[groups == 0])[0]
    )
    assert trajectory_error(y[groups == 0], y[groups == 0]) == 0.0


def test_avoid_exits_3_and_still_writes_when_the_path_is_not_certified(
    files, fitted, capsys
):
    folder = files["folder"]
    x, y = files["centre"]  # a via-point in the middle of the obstacle
    assert (
        run(
            ["replan", fitted, "--via", f"1.0,{x},{y}", "-o", folder / "into.skops"],
            capsys,
        )[0]
        == 0
    )
    status, text = run(
        [
            "avoid",
            folder / "into.skops",
            "--cloud",
            folder / "cloud.txt",
            "-o",
            folder / "into_avoided.skops",
            "--environment-clusters",
            "8",
        ],
        capsys,
    )
    assert status == 3 and "NOT certified free" in text
    content = load_model(folder / "into_avoided.skops")
    assert content["certificate"]["certified"] is False
    assert content["certificate"]["min_gamma"] < 1.0


def test_sample_by_count_rate_range_and_order(files, fitted, capsys):
    out = files["folder"]
    assert (
        run(
            [
                "sample",
                fitted,
                "--num",
                "5",
                "--derivatives",
                "0",
                "-o",
                out / "five.csv",
            ],
            capsys,
        )[0]
        == 0
    )
    five = pd.read_csv(out / "five.csv")
    assert list(five.columns) == ["t [s]", "x [m]", "y [m]"]
    t = files["X"][files["groups"] == 0, 0]
    np.testing.assert_allclose(five["t [s]"], np.linspace(t.min(), t.max(), 5))
    assert (
        run(
            [
                "sample",
                fitted,
                "--rate",
                "10",
                "--start",
                "0.5",
                "--stop",
                "1.0",
                "--derivatives",
                "1",
                "-o",
                out / "rate.csv",
            ],
            capsys,
        )[0]
        == 0
    )
    rate = pd.read_csv(out / "rate.csv")
    np.testing.assert_allclose(rate["t [s]"], [0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
    assert rate.shape[1] == 5


def test_sample_of_a_python_export_needs_a_range(files, capsys):
    X, y, groups = files["X"], files["y"], files["groups"]
    model = Type2FuzzyRegressor(6, random_state=0).fit(X, y, groups=groups)
    path = files["folder"] / "python.npz"
    export_model(model, path)  # no metadata: no names, no range
    with pytest.raises(SystemExit) as exit_info:
        main(["sample", str(path), "-o", str(path.with_suffix(".csv"))])
    assert exit_info.value.code == 2
    assert "--start and --stop" in capsys.readouterr().err
    assert (
        main(
            [
                "sample",
                str(path),
                "--start",
                "0",
                "--stop",
                "1",
                "--num",
                "3",
                "-o",
                str(path.with_suffix(".csv")),
            ]
        )
        == 0
    )
    table = pd.read_csv(path.with_suffix(".csv"))
    assert list(table.columns)[:3] == ["t", "y1", "y2"]
    np.testing.assert_allclose(
        table[["y1", "y2"]], model.predict([[0.0], [0.5], [1.0]])
    )


@pytest.mark.parametrize("command", COMMANDS)
def test_help_shows_the_defaults(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args([command, "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert f"usage: t2fmp {command}" in text
    defaults = {
        "fit": "(default: 8)",
        "replan": "--via",
        "avoid": "(default: 20)",
        "export": "FILE.npz",
        "sample": "(default: 2)",
        "plot": "(default: 110)",
    }
    assert defaults[command] in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fit", "{folder}/absent.csv", "-o", "{folder}/x.skops"], "absent.csv"),
        (
            [
                "fit",
                "{folder}/demos.csv",
                "-o",
                "{folder}/x.skops",
                "--output-columns",
                "z",
            ],
            "no column",
        ),
        (
            ["fit", "{folder}/demos.csv", "-o", "{folder}/x.skops", "--clusters", "0"],
            "must be positive",
        ),
        (
            ["replan", "{folder}/g.skops", "--via", "1,2", "-o", "{folder}/x.skops"],
            "takes the time and 2 outputs",
        ),
        (
            ["replan", "{folder}/g.skops", "--via", "1,a,b", "-o", "{folder}/x.skops"],
            "comma-separated",
        ),
        (
            [
                "replan",
                "{folder}/demos.csv",
                "--via",
                "1,2,3",
                "-o",
                "{folder}/x.skops",
            ],
            "not a readable model file",
        ),
        (
            [
                "avoid",
                "{folder}/g.skops",
                "--cloud",
                "{folder}/demos.csv",
                "-o",
                "{folder}/x.skops",
            ],
            "malformed point data",
        ),
        (
            [
                "sample",
                "{folder}/g.skops",
                "--num",
                "3",
                "--rate",
                "2",
                "-o",
                "{folder}/x.csv",
            ],
            "not allowed with",
        ),
        (
            [
                "sample",
                "{folder}/g.skops",
                "--start",
                "2",
                "--stop",
                "1",
                "-o",
                "{folder}/x.csv",
            ],
            "must be greater",
        ),
        (["sample", "{folder}/demos.csv", "-o", "{folder}/x.csv"], "model file"),
        (["export", "{folder}/cloud.txt", "-o", "{folder}/x.npz"], "model file"),
        (
            [
                "plot",
                "{folder}/g.skops",
                "--cloud",
                "{folder}/absent.pcd",
                "-o",
                "{folder}/x.png",
            ],
            "absent.pcd",
        ),
    ],
)
def test_bad_arguments_and_files_exit_2_with_a_usage_message(
    files, fitted, capsys, argv, message
):
    argv = [a.format(folder=files["folder"]) for a in argv]
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: t2fmp ")
    assert message in err


def test_a_bad_file_gives_no_traceback_from_the_console_script(files, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("demo,t,x\n0,0.0,1.0\n0,0.1,oops\n")
    root = str(Path(t2fmp_sklearn.__file__).resolve().parents[1])
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "t2fmp_sklearn",
            "fit",
            str(bad),
            "-o",
            str(tmp_path / "m.skops"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": root},
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "not numeric" in result.stderr


def test_avoided_models_are_not_replanned_or_avoided_again(files, fitted, capsys):
    folder = files["folder"]
    assert run(
        [
            "avoid",
            fitted,
            "--cloud",
            folder / "cloud.txt",
            "-o",
            folder / "avoided.skops",
            "--environment-clusters",
            "8",
        ],
        capsys,
    )[0] in (0, 3)
    for argv in (
        [
            "replan",
            folder / "avoided.skops",
            "--via",
            "1,0,0",
            "-o",
            folder / "x.skops",
        ],
        [
            "avoid",
            folder / "avoided.skops",
            "--cloud",
            folder / "cloud.txt",
            "-o",
            folder / "x.skops",
        ],
    ):
        with pytest.raises(SystemExit):
            main([str(a) for a in argv])
        assert "'t2fmp avoid'" in capsys.readouterr().err


def test_plot_draws_other_demonstrations_and_a_cloud(files, fitted, capsys):
    folder = files["folder"]
    status, _ = run(
        [
            "plot",
            fitted,
            "--demos",
            folder / "demos.csv",
            "--cloud",
            folder / "cloud.txt",
            "--environment-clusters",
            "8",
            "-o",
            folder / "other.svg",
        ],
        capsys,
    )
    assert status == 0
    svg = (folder / "other.svg").read_text()
    for label in (
        "demonstrations (4)",
        "Γ = 1 (boundary)",
        "speed [m/s]",
        "x [m]",
        "t [s]",
    ):
        assert label in svg, label


# -- the model files ----------------------------------------------------------------


class _Stranger:
    """A class no model file may hold."""


@pytest.mark.parametrize(
    ("content", "refused"),
    [
        ({"format": "t2fmp-cli-model", "f": print}, "builtins.print"),
        ({"format": "t2fmp-cli-model", "x": _Stranger()}, "_Stranger"),
    ],
)
def test_model_files_with_untrusted_types_are_refused(tmp_path, content, refused):
    import skops.io as sio

    path = tmp_path / "evil.skops"
    sio.dump(content, path)
    with pytest.raises(ValueError, match=refused):
        load_model(path)


def test_a_package_name_off_the_list_is_refused(tmp_path, files):
    import skops.io as sio

    from t2fmp_sklearn.fuzzy import SolverWarning, predict_model

    # A package class that no fitted estimator holds, and a package function.
    for value, name in (
        (SolverWarning("w"), "SolverWarning"),
        (predict_model, "predict_model"),
    ):
        path = tmp_path / f"{name}.skops"
        sio.dump({"format": "t2fmp-cli-model", "x": value}, path)
        with pytest.raises(ValueError, match=name):
            load_model(path)
    # The list names classes, not a prefix of the package.
    package = [n for n in trusted_types() if n.startswith("t2fmp_sklearn")]
    assert all(name.count(".") >= 2 for name in package)
    assert not any(name.endswith(".") for name in trusted_types())


def test_columns_units_and_defaults_of_a_table(tmp_path):
    assert split_unit("x [m]") == ("x", "m")
    assert split_unit("angle [rad/s]") == ("angle", "rad/s")
    assert split_unit("x") == ("x", None)
    path = tmp_path / "table.csv"
    pd.DataFrame(
        {
            "run": [0, 0, 1, 1],
            "time": [0.0, 0.1, 0.0, 0.1],
            "label": list("abab"),
            "q1 [rad]": [0.0, 1.0, 0.1, 1.1],
            "q2 [rad]": [1.0, 2.0, 1.1, 2.1],
        }
    ).to_csv(path, index=False)
    with pytest.raises(ValueError, match=r"\['label'\] are not numeric"):
        read_demonstrations(path, demo_column="run")  # not left out silently
    demos = read_demonstrations(
        path, demo_column="run", output_columns=["q1 [rad]", "q2 [rad]"]
    )
    assert demos["inputs"] == ["time"]
    np.testing.assert_array_equal(demos["X"].ravel(), [0.0, 0.1, 0.0, 0.1])
    np.testing.assert_array_equal(demos["y"][:, 1], [1.0, 2.0, 1.1, 2.1])
    with pytest.raises(ValueError, match="apply to CSV"):
        read_demonstrations(tmp_path / "G.mat", output_columns=["x"])


def test_fit_reads_a_real_mat_file(data_file, tmp_path, capsys):
    path = data_file("2Dletters/A.mat")
    status, text = run(
        ["fit", path, "-o", tmp_path / "a.skops", "--clusters", "6"], capsys
    )
    assert status == 0 and "demonstrations: 10" in text and "samples: 2000" in text
    content = load_model(tmp_path / "a.skops")
    assert content["output_columns"] == ["x", "y"]
    assert content["input_columns"] == ["t"] and content["input_units"] == ["s"]


def test_fit_aligns_demonstrations_recorded_at_different_speeds(tmp_path, capsys):
    pytest.importorskip("dtaidistance")
    from t2fmp_sklearn.datasets import make_retimed_demos

    X, y, groups = make_retimed_demos(
        "G", 4, min_points=50, max_points=90, random_state=0
    )
    pd.DataFrame({"demo": groups, "t": X[:, 0], "x": y[:, 0], "y": y[:, 1]}).to_csv(
        tmp_path / "retimed.csv", index=False
    )
    status, text = run(
        [
            "fit",
            tmp_path / "retimed.csv",
            "-o",
            tmp_path / "dtw.skops",
            "--clusters",
            "6",
            "--time-alignment",
            "dtw",
        ],
        capsys,
    )
    assert status == 0
    error = float(re.search(r"held-out error.*: (\S+)", text)[1])
    coverage = float(re.search(r"band coverage.*: (\S+)%", text)[1]) / 100
    assert np.isfinite(error) and 0.0 <= coverage <= 1.0
    content = load_model(tmp_path / "dtw.skops")
    model = content["estimator"]
    reference = X[groups == model.alignment_reference_, 0]
    assert content["input_range"] == [reference.min(), reference.max()]


def test_fit_of_a_single_demonstration_has_no_held_out_scores(tmp_path, capsys):
    pd.DataFrame(
        {"demo": 0, "t": np.linspace(0, 1, 30), "x": np.linspace(0, 1, 30) ** 2}
    ).to_csv(tmp_path / "one.csv", index=False)
    status, text = run(
        ["fit", tmp_path / "one.csv", "-o", tmp_path / "one.skops", "--clusters", "3"],
        capsys,
    )
    assert status == 0 and "n/a (one demonstration)" in text


def test_a_second_replan_replaces_the_via_points(files, fitted, capsys):
    folder = files["folder"]
    assert (
        run(
            ["replan", fitted, "--via", "0.5,0.0,0.4", "-o", folder / "r1.skops"],
            capsys,
        )[0]
        == 0
    )
    assert (
        run(
            [
                "replan",
                folder / "r1.skops",
                "--via",
                "1.5,0.3,nan",
                "-o",
                folder / "r2.skops",
            ],
            capsys,
        )[0]
        == 0
    )
    content = load_model(folder / "r2.skops")
    assert content["steps"] == ["fit", "replan"]
    np.testing.assert_array_equal(content["via_inputs"], [[1.5]])
    modulator = content["estimator"]
    assert modulator.predict([[1.5]])[0, 0] == pytest.approx(0.3, abs=1e-9)
    assert modulator.predict([[0.5]])[0, 1] != pytest.approx(0.4, abs=1e-3)
