"""Tests of the demonstration and point-cloud file loaders."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.io import loadmat, savemat

from t2fmp_sklearn.datasets import _loaders as loaders
from t2fmp_sklearn.datasets import (
    data_dir,
    load_demonstrations,
    load_point_cloud,
    make_letter_demos,
)


def _cell(structs):
    """A 1 x H MATLAB cell array holding the given structs (dicts)."""
    cell = np.empty((1, len(structs)), dtype=object)
    for i, struct in enumerate(structs):
        cell[0, i] = struct
    return cell


def _pbdlib_demos(rng, n_demos=3, n_samples=30):
    """Demonstrations in the 2Dletters layout: fields of shape (2, T), no time."""
    return [
        {name: rng.standard_normal((2, n_samples)) for name in ("pos", "vel", "acc")}
        for _ in range(n_demos)
    ]


def _lasa_struct_array(rng, lengths):
    """A 1 x H struct array in the LASA layout, with non-uniform times."""
    dtype = [(name, object) for name in ("pos", "t", "vel", "acc", "dt")]
    demos = np.empty((1, len(lengths)), dtype=dtype)
    for i, n in enumerate(lengths):
        t = np.cumsum(rng.uniform(0.01, 0.02, n))[np.newaxis]
        demos[0, i] = (
            rng.standard_normal((2, n)),
            t,
            rng.standard_normal((2, n)),
            rng.standard_normal((2, n)),
            np.array([[0.015]]),
        )
    return demos


# --- MAT-files --------------------------------------------------------------------


def test_pbdlib_mat_fields_are_stacked_and_time_is_n_times_0_01(tmp_path):
    demos = _pbdlib_demos(np.random.RandomState(0))
    path = tmp_path / "letter.mat"
    savemat(path, {"demos": _cell(demos)})

    X, y, groups = load_demonstrations(path, fields=("pos", "acc"))
    assert X.shape == (90, 1) and y.shape == (90, 4) and groups.shape == (90,)
    for h, demo in enumerate(demos):
        rows = groups == h
        np.testing.assert_allclose(X[rows, 0], np.arange(30) * 0.01)
        np.testing.assert_array_equal(
            y[rows], np.hstack([demo["pos"].T, demo["acc"].T])
        )
    np.testing.assert_array_equal(groups, np.repeat(np.arange(3), 30))


def test_explicit_dt_sets_the_time_step(tmp_path):
    path = tmp_path / "letter.mat"
    savemat(path, {"demos": _cell(_pbdlib_demos(np.random.RandomState(0)))})
    X, _, groups = load_demonstrations(path, dt=0.5)
    np.testing.assert_allclose(X[groups == 2, 0], np.arange(30) * 0.5)


@pytest.mark.parametrize("container", ["struct_array", "cell"])
def test_lasa_mat_time_comes_from_the_t_field(tmp_path, container):
    rng = np.random.RandomState(1)
    demos = _lasa_struct_array(rng, [40, 25])
    if container == "cell":
        stored = _cell(
            [{name: demos[0, i][name] for name in demos.dtype.names} for i in range(2)]
        )
    else:
        stored = demos
    path = tmp_path / "lasa.mat"
    savemat(path, {"demos": stored})

    X, y, groups = load_demonstrations(path, fields=["pos", "vel"])
    assert y.shape == (65, 4)
    np.testing.assert_array_equal(np.bincount(groups), [40, 25])
    for h in range(2):
        np.testing.assert_array_equal(X[groups == h, 0], demos[0, h]["t"].ravel())
        np.testing.assert_array_equal(
            y[groups == h], np.hstack([demos[0, h]["pos"].T, demos[0, h]["vel"].T])
        )
    # An explicit dt replaces the stored times.
    X_dt, _, _ = load_demonstrations(path, dt=0.1)
    np.testing.assert_allclose(X_dt[groups == 1, 0], np.arange(25) * 0.1)


def test_dt_struct_field_is_used_when_no_time_is_stored(tmp_path):
    path = tmp_path / "dt.mat"
    savemat(path, {"demos": _cell([{"pos": np.zeros((2, 4)), "dt": 0.25}])})
    X, _, _ = load_demonstrations(path)
    np.testing.assert_allclose(X[:, 0], [0.0, 0.25, 0.5, 0.75])


def _write_mat(tmp_path, content):
    path = tmp_path / "bad.mat"
    savemat(path, content)
    return path


@pytest.mark.parametrize(
    ("content", "fields", "message"),
    [
        ({"trajectories": np.zeros((2, 3))}, ("pos",), "no 'demos' variable"),
        ({"demos": np.zeros((2, 3))}, ("pos",), "cell or struct array"),
        (
            {"demos": _cell([{"pos": np.zeros((2, 5))}])},
            ("vel",),
            r"no field\(s\) \['vel'\]",
        ),
        (
            {"demos": _cell([{"pos": np.zeros((2, 5)), "vel": np.zeros((2, 4))}])},
            ("pos", "vel"),
            "inconsistent shapes",
        ),
        (
            {"demos": _cell([{"pos": np.zeros((2, 5))}, {"pos": np.zeros((3, 5))}])},
            ("pos",),
            "inconsistent shapes",
        ),
        (
            {"demos": _cell([{"pos": np.array([[0.0, np.nan], [1.0, 2.0]])}])},
            ("pos",),
            "non-finite",
        ),
        (
            {"demos": _cell([{"pos": np.zeros((2, 5)), "t": np.arange(4.0)}])},
            ("pos",),
            "'t' has 4 values for 5 samples",
        ),
        ({"demos": _cell([np.zeros((2, 5))])}, ("pos",), "is not a struct"),
        ({"demos": _cell([{"pos": "text"}])}, ("pos",), "not numeric"),
        ({"demos": _cell([{"pos": np.zeros((2, 5, 2))}])}, ("pos",), "2-D"),
    ],
)
def test_malformed_mat_files_raise_naming_the_problem_and_file(
    tmp_path, content, fields, message
):
    path = _write_mat(tmp_path, content)
    with pytest.raises(ValueError, match=message) as info:
        load_demonstrations(path, fields=fields)
    assert "bad.mat" in str(info.value)


def test_corrupt_mat_file_raises_value_error(tmp_path):
    path = tmp_path / "corrupt.mat"
    path.write_bytes(b"this is not a MAT-file at all" * 10)
    with pytest.raises(ValueError, match="corrupt.mat"):
        load_demonstrations(path)


def test_missing_file_and_unknown_extension(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.mat"):
        load_demonstrations(tmp_path / "nowhere.mat")
    path = tmp_path / "demos.json"
    path.write_text("{}")
    with pytest.raises(ValueError, match="unknown extension '.json'"):
        load_demonstrations(path)


# --- the data folder, $T2FMP_DATA_DIR -----------------------------------------------


@pytest.fixture
def data_folder(tmp_path, monkeypatch):
    """A data folder with 2Dletters/Q.mat and a cloud, named by T2FMP_DATA_DIR,
    and a working directory elsewhere."""
    folder = tmp_path / "data"
    (folder / "2Dletters").mkdir(parents=True)
    structs = _pbdlib_demos(np.random.default_rng(0))
    savemat(folder / "2Dletters" / "Q.mat", {"demos": _cell(structs)})
    (folder / "clouds").mkdir()
    (folder / "clouds" / "square.txt").write_text("0 0\n1 0\n1 1\n0 1\n")
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    monkeypatch.setenv("T2FMP_DATA_DIR", str(folder))
    return folder


def test_relative_names_are_found_in_the_data_folder(data_folder):
    direct = load_demonstrations(data_folder / "2Dletters" / "Q.mat")
    for name in ("2Dletters/Q.mat", "Q"):
        for a, b in zip(load_demonstrations(name), direct, strict=True):
            np.testing.assert_array_equal(a, b)
    assert load_point_cloud("clouds/square.txt").shape == (4, 2)
    (data_folder.parent / "work" / "clouds").mkdir()
    (data_folder.parent / "work" / "clouds" / "square.txt").write_text("0 0 0\n")
    assert load_point_cloud("clouds/square.txt").shape == (1, 3)  # cwd first


def test_names_found_nowhere_say_where_they_were_looked_for(data_folder, monkeypatch):
    with pytest.raises(FileNotFoundError, match=r"absent\.mat or .*data.absent\.mat"):
        load_demonstrations("absent.mat")
    with pytest.raises(FileNotFoundError, match="2Dletters.W.mat"):
        load_demonstrations("W")
    monkeypatch.setenv("T2FMP_DATA_DIR", str(data_folder / "missing"))
    with pytest.raises(NotADirectoryError, match="is not a directory"):
        load_demonstrations("Q")
    monkeypatch.delenv("T2FMP_DATA_DIR")
    monkeypatch.setattr(loaders, "_repositories", lambda: [data_folder.parent / "work"])
    with pytest.raises(FileNotFoundError, match="T2FMP_DATA_DIR, which is not set"):
        load_point_cloud("clouds/square.txt")
    assert data_dir() is None


def test_without_the_variable_the_data_beside_the_repository_are_found(
    data_folder, monkeypatch
):
    """``../shared/data`` beside the repository, as the README says."""
    monkeypatch.delenv("T2FMP_DATA_DIR")
    repository = data_folder.parent / "repo"
    shared = data_folder.parent / "shared"
    shared.mkdir()
    data_folder.rename(shared / "data")
    monkeypatch.setattr(loaders, "_repositories", lambda: [repository])
    assert data_dir() == (shared / "data").resolve()
    assert load_demonstrations("Q")[0].shape[1] == 1


def test_the_working_directory_is_a_repository_candidate(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert loaders._repositories()[0] == Path.cwd()


def test_real_letters_by_name_in_the_data_folder(data_file, monkeypatch):
    path = data_file("2Dletters/G.mat")
    monkeypatch.setenv("T2FMP_DATA_DIR", str(path.parents[1]))
    by_name = load_demonstrations("G")
    for a, b in zip(by_name, load_demonstrations(path), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("fields", [(), ("pos", 3)])
def test_fields_must_be_a_non_empty_sequence_of_names(tmp_path, fields):
    with pytest.raises(ValueError, match="fields"):
        load_demonstrations(tmp_path / "x.mat", fields=fields)


# --- tables ------------------------------------------------------------------------


def test_csv_round_trip_of_generated_letters(tmp_path):
    X, y, groups = make_letter_demos("Q", n_demos=4, n_points=50, random_state=0)
    frame = make_letter_demos(
        "Q", n_demos=4, n_points=50, random_state=0, as_frame=True
    )
    path = tmp_path / "q.csv"
    frame.to_csv(path, index=False)
    X_read, y_read, groups_read = load_demonstrations(path)
    np.testing.assert_allclose(X_read, X, rtol=1e-15)
    np.testing.assert_allclose(y_read, y, rtol=1e-15)
    np.testing.assert_array_equal(groups_read, groups)


def test_table_rows_are_sorted_stably_by_demo():
    rng = np.random.RandomState(0)
    labels = rng.choice(["b", "a", "c"], size=40)
    frame = pd.DataFrame(
        {
            "demo": labels,
            "t": rng.uniform(size=40),
            "x": np.arange(40.0),
            "name": ["row"] * 40,
        }
    )
    X, y, groups = load_demonstrations(frame)
    # Reference: for each label in sorted order, its rows in their given order.
    order = [
        i for label in sorted(set(labels)) for i in range(40) if labels[i] == label
    ]
    np.testing.assert_array_equal(y[:, 0], frame["x"].to_numpy()[order])
    np.testing.assert_array_equal(X[:, 0], frame["t"].to_numpy()[order])
    np.testing.assert_array_equal(
        groups, np.searchsorted(sorted(set(labels)), labels[order])
    )
    # The text column is not an output.
    assert y.shape == (40, 1)


def test_table_explicit_columns_and_time_without_t_column():
    frame = pd.DataFrame(
        {
            "run": [0, 0, 0, 1, 1],
            "s1": [1.0, 2, 3, 4, 5],
            "s2": [5.0, 4, 3, 2, 1],
            "out": [0.0, 1, 2, 3, 4],
        }
    )
    X, y, _ = load_demonstrations(
        frame, demo_column="run", input_columns=["s1", "s2"], output_columns=["out"]
    )
    np.testing.assert_array_equal(X, frame[["s1", "s2"]].to_numpy())
    np.testing.assert_array_equal(y[:, 0], frame["out"].to_numpy())
    # Without a 't' column the time is n * dt within each demonstration.
    X, y, _ = load_demonstrations(frame, demo_column="run", dt=0.5)
    np.testing.assert_allclose(X[:, 0], [0.0, 0.5, 1.0, 0.0, 0.5])
    assert y.shape == (5, 3)
    X, _, _ = load_demonstrations(frame, demo_column="run")
    np.testing.assert_allclose(X[:, 0], [0.0, 0.01, 0.02, 0.0, 0.01])


@pytest.mark.parametrize(
    ("frame", "kwargs", "message"),
    [
        (pd.DataFrame({"demo": [], "t": [], "x": []}), {}, "empty"),
        (
            pd.DataFrame({"id": [0], "t": [0.0], "x": [1.0]}),
            {},
            r"no column\(s\) \['demo'\]",
        ),
        (pd.DataFrame({"demo": [0], "t": [0.0]}), {}, "no output column"),
        (pd.DataFrame({"demo": [0], "t": [0.0], "x": [np.inf]}), {}, "non-finite"),
        (
            pd.DataFrame({"demo": [0], "t": [0.0], "x": ["a"]}),
            {"output_columns": ["x"]},
            "not numeric",
        ),
        (
            pd.DataFrame({"demo": [0], "t": [0.0], "x": [1.0]}),
            {"output_columns": ["z"]},
            r"no column\(s\) \['z'\]",
        ),
        (
            pd.DataFrame({"demo": [0, np.nan], "t": [0.0, 1], "x": [1.0, 2]}),
            {},
            "missing demo ids",
        ),
        (
            pd.DataFrame({"demo": [0], "t": [0.0], "x": [1.0]}),
            {"dt": 0.1, "input_columns": ["t"]},
            "cannot be combined",
        ),
    ],
)
def test_malformed_tables_raise(frame, kwargs, message):
    with pytest.raises(ValueError, match=message):
        load_demonstrations(frame, **kwargs)


def test_empty_and_malformed_csv_files_raise_naming_the_file(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ValueError, match="empty.csv"):
        load_demonstrations(empty)
    header_only = tmp_path / "header.csv"
    header_only.write_text("demo,t,x\n")
    with pytest.raises(ValueError, match="header.csv: the table is empty"):
        load_demonstrations(header_only)


# --- real 2Dletters data -------------------------------------------------------------


def test_real_letter_g_has_13_demos_of_200_points(data_file):
    path = data_file("2Dletters/G.mat")
    X, y, groups = load_demonstrations(path)
    assert y.shape == (13 * 200, 2)
    np.testing.assert_array_equal(np.bincount(groups), [200] * 13)
    for h in range(13):
        np.testing.assert_allclose(X[groups == h, 0], np.arange(200) * 0.01)
    demos = loadmat(path)["demos"]
    np.testing.assert_array_equal(y[groups == 4], demos[0, 4]["pos"][0, 0].T)

    _, y_vel, _ = load_demonstrations(path, fields=("pos", "vel"))
    assert y_vel.shape == (2600, 4)
    np.testing.assert_array_equal(y_vel[groups == 4, 2:], demos[0, 4]["vel"][0, 0].T)


def test_all_real_letters_load(data_file):
    paths = sorted(data_file("2Dletters").glob("*.mat"))
    assert len(paths) == 26
    for path in paths:
        _, y, groups = load_demonstrations(path, fields=("pos", "vel", "acc"))
        assert y.shape[1] == 6 and np.all(np.bincount(groups) == 200), path.name


# --- point clouds --------------------------------------------------------------------


def test_text_point_clouds_with_comments(tmp_path):
    path = tmp_path / "cloud.xyz"
    path.write_text("# a comment\n0 1 2\n3\t4 5  # end of line comment\n\n6 7 8\n")
    points = load_point_cloud(path)
    assert points.dtype == np.float64
    np.testing.assert_array_equal(points, np.arange(9.0).reshape(3, 3))
    path2 = tmp_path / "plane.txt"
    path2.write_text("0.5 1.5\n2.5 3.5\n")
    np.testing.assert_array_equal(load_point_cloud(path2), [[0.5, 1.5], [2.5, 3.5]])


def _pcd(fields, counts, rows, data="ascii", points=None):
    header = [
        "# .PCD v0.7 - Point Cloud Data file format",
        "VERSION 0.7",
        "FIELDS " + " ".join(fields),
        "SIZE " + " ".join("4" for _ in fields),
        "TYPE " + " ".join("F" for _ in fields),
        "COUNT " + " ".join(str(c) for c in counts),
        f"WIDTH {len(rows)}",
        "HEIGHT 1",
        "VIEWPOINT 0 0 0 1 0 0 0",
        f"POINTS {len(rows) if points is None else points}",
        f"DATA {data}",
    ]
    return "\n".join(header + [" ".join(str(v) for v in row) for row in rows]) + "\n"


def test_ascii_pcd_picks_x_y_z_among_other_fields(tmp_path):
    rng = np.random.RandomState(0)
    # Fields: rgb, a 3-valued normal, then z x y: columns 0, 1-3, 4, 5, 6.
    table = rng.standard_normal((7, 7)).round(6)
    path = tmp_path / "cloud.pcd"
    path.write_text(_pcd(["rgb", "normal", "z", "x", "y"], [1, 3, 1, 1, 1], table))
    np.testing.assert_array_equal(load_point_cloud(path), table[:, [5, 6, 4]])
    path.write_text(_pcd(["x", "y"], [1, 1], table[:, :2]))
    np.testing.assert_array_equal(load_point_cloud(path), table[:, :2])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            _pcd(["x", "y", "z"], [1, 1, 1], [[0, 0, 0]], data="binary"),
            "only DATA ascii",
        ),
        (_pcd(["x", "y", "z"], [1, 1, 1], [[0, 0, 0]], points=2), "header declares 2"),
        (_pcd(["x", "y", "z"], [1, 1, 1], [[0, 0, 0], [0, 0]]), "malformed point data"),
        (_pcd(["x", "y", "z"], [1, 1, 1], [[0, 0, 0, 0]]), "header declares 3"),
        (_pcd(["u", "v"], [1, 1], [[0, 0]]), "must contain x and y"),
        (_pcd(["x", "y"], [1, 1, 1], [[0, 0]]), "does not match FIELDS"),
        (_pcd(["x", "y"], [1, 1], [[0, "nan"]]), "non-finite"),
        (
            _pcd(["x", "y"], [1, 1], [[0, 0]]).replace("DATA ascii\n", ""),
            "no DATA line",
        ),
        (
            _pcd(["x", "y"], [1, 1], [[0, 0]]).replace("POINTS 1", "POINTS one"),
            "malformed PCD header",
        ),
    ],
)
def test_malformed_pcd_raises(tmp_path, text, message):
    path = tmp_path / "bad.pcd"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_point_cloud(path)


def test_binary_pcd_body_is_rejected_without_decoding(tmp_path):
    path = tmp_path / "binary.pcd"
    head = _pcd(["x", "y", "z"], [1, 1, 1], [], data="binary", points=2)
    path.write_bytes(head.encode() + np.arange(6, dtype=np.float32).tobytes())
    with pytest.raises(ValueError, match="only DATA ascii is supported"):
        load_point_cloud(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no points"),
        ("# only a comment\n", "no points"),
        ("0 1\n2 3 4\n", "malformed point data"),
        ("0 a\n", "malformed point data"),
        ("0 1 2 3\n", "2 or 3 columns"),
        ("7\n8\n", "2 or 3 columns"),
        ("0 inf\n", "non-finite"),
    ],
)
def test_malformed_text_point_clouds_raise(tmp_path, text, message):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_point_cloud(path)


def test_missing_point_cloud_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="absent.pcd"):
        load_point_cloud(tmp_path / "absent.pcd")


def test_real_bunny_pcd(data_file):
    path = data_file("pointclouds-probreg/bunny.pcd")
    points = load_point_cloud(path)
    assert points.shape == (397, 3)
    np.testing.assert_array_equal(points, np.loadtxt(path, skiprows=10))


@pytest.mark.parametrize(
    ("path", "shape"),
    [
        ("pointclouds-probreg/bunny-x.txt", (8171, 3)),
        ("pointclouds-pycpd/fish_source.txt", (91, 2)),
    ],
)
def test_real_text_point_clouds(data_file, path, shape):
    path = data_file(path)
    points = load_point_cloud(path)
    assert points.shape == shape
    np.testing.assert_array_equal(points, np.loadtxt(path))
