"""Readers for demonstration files and point-cloud files.

Demonstrations come back in the layout used throughout the package: one row per
sample, ``X`` the inputs (time), ``y`` the outputs (positions, velocities, ...), and
``groups`` the integer id of the demonstration each row belongs to, with the rows of
a demonstration contiguous and in time order. Point clouds come back as one row per
point.

Real data sets are read where they lie: a relative file name that does not exist
from the working directory is looked up in the data folder (:func:`data_dir`: the
folder named by the environment variable ``T2FMP_DATA_DIR``, else
``../shared/data`` beside the repository).
"""

import os
import warnings
from numbers import Real
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.io import loadmat
from scipy.io.matlab import MatReadError, mat_struct

from ..utils import Interval, validate_params

# Sampling period of the PbDlib 2Dletters files, which store no time.
_DEFAULT_DT = 0.01

#: Environment variable naming the folder of the real data sets.
DATA_DIR_VARIABLE = "T2FMP_DATA_DIR"


def _repositories():
    """Where the repository may be: the working directory, the source tree."""
    return [Path.cwd(), Path(__file__).resolve().parents[2]]


def data_dir():
    """The folder of the real data sets, or None when none is found.

    The one lookup of the data folder, for the loaders, the tests and the
    benchmarks: ``$T2FMP_DATA_DIR`` when set, else ``../shared/data`` beside the
    repository (beside the working directory, or beside the source tree of an
    editable install) when it exists.

    Returns
    -------
    folder : pathlib.Path or None

    Raises
    ------
    NotADirectoryError
        If ``T2FMP_DATA_DIR`` is set to something that is not a folder: a typo must
        not turn into a silent fallback.

    Examples
    --------
    >>> from t2fmp_sklearn.datasets import data_dir
    >>> folder = data_dir()  # None, or the folder holding 2Dletters/
    """
    value = os.environ.get(DATA_DIR_VARIABLE)
    if value:
        folder = Path(value).expanduser()
        if not folder.is_dir():
            raise NotADirectoryError(
                f"{DATA_DIR_VARIABLE}={value!r} is not a directory (it names the "
                "folder of the data sets, e.g. the one holding 2Dletters/)."
            )
        return folder
    for repository in _repositories():
        candidate = repository.parent / "shared" / "data"
        if candidate.is_dir():
            return candidate.resolve()
    return None


def _resolve(path, what, letter_folder=None):
    """The file a user named: the path itself, else relative to the data folder.

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        The kind of file, for the error message.
    letter_folder : str or None
        For demonstrations, ``"2Dletters"``: a bare capital letter ``"G"`` names
        ``2Dletters/G.mat`` of the data folder.

    Returns
    -------
    path : pathlib.Path
        An existing file.
    """
    given = Path(path).expanduser()
    if given.is_file():
        return given
    tried = [str(given)]
    folder = None if given.is_absolute() else data_dir()
    if folder is not None:
        candidates = [folder / given]
        name = str(path)
        if letter_folder and len(name) == 1 and "A" <= name <= "Z":
            candidates.append(folder / letter_folder / f"{name}.mat")
        for candidate in candidates:
            if candidate.is_file():
                return candidate
            tried.append(str(candidate))
    hint = "" if folder is not None or given.is_absolute() else (
        f" (a relative name is also looked up in ${DATA_DIR_VARIABLE}, which is "
        "not set, and in ../shared/data beside the repository, which is absent)"
    )
    raise FileNotFoundError(f"No such {what} file: {' or '.join(tried)}{hint}.")


def _check_finite(values, what, source):
    """Raise a ValueError naming ``what`` and ``source`` if values are not finite."""
    n_bad = np.size(values) - np.count_nonzero(np.isfinite(values))
    if n_bad:
        raise ValueError(f"{source}: {what} holds {n_bad} non-finite value(s).")


def _as_float_array(value, what, source):
    """Convert a stored field to a float ndarray, or raise a ValueError."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {what} is not numeric ({exc}).") from exc


def _unwrap_cell(item):
    """Strip the 1x1 object arrays that MATLAB cells leave around a struct."""
    while isinstance(item, np.ndarray) and item.dtype == object and item.size == 1:
        item = item.reshape(-1)[0]
    return item


def _read_mat_demos(path):
    """Read the ``demos`` variable of a MAT-file as a list of structs.

    Both a cell array of structs (PbDlib 2Dletters, LASA) and a struct array are
    accepted.

    Parameters
    ----------
    path : pathlib.Path
        MAT-file (version 4 to 7.2).

    Returns
    -------
    structs : list of dict
        The fields of every demonstration's struct, in file order.
    """
    try:
        content = loadmat(path, squeeze_me=False, struct_as_record=False)
    except NotImplementedError as exc:
        raise ValueError(
            f"{path}: MATLAB v7.3 (HDF5) files are not supported; "
            "save the file with the '-v7' option."
        ) from exc
    except (MatReadError, ValueError, OSError, TypeError) as exc:
        raise ValueError(f"{path}: not a readable MAT-file ({exc}).") from exc
    if "demos" not in content:
        keys = sorted(k for k in content if not k.startswith("__"))
        raise ValueError(f"{path}: no 'demos' variable; the file holds {keys}.")
    demos = content["demos"]
    if not isinstance(demos, np.ndarray) or demos.dtype != object:
        raise ValueError(
            f"{path}: 'demos' must be a cell or struct array of demonstrations, "
            f"got an array of dtype {getattr(demos, 'dtype', type(demos))}."
        )
    if demos.size == 0:
        raise ValueError(f"{path}: 'demos' holds no demonstration.")
    structs = [_unwrap_cell(item) for item in demos.reshape(-1, order="F")]
    for i, struct in enumerate(structs):
        if not isinstance(struct, mat_struct):
            raise ValueError(f"{path}: demos{{{i + 1}}} is not a struct.")
    # A mat_struct holds its fields as attributes (and its own bookkeeping).
    return [
        {name: value for name, value in vars(struct).items() if name[0] != "_"}
        for struct in structs
    ]


def _struct_time(struct, n_samples, dt, what, source):
    """Time column of one MAT-file demonstration.

    Parameters
    ----------
    struct : dict
        The fields of the demonstration.
    n_samples : int
        Number of samples T of the demonstration.
    dt : float or None
        Sampling period that overrides any stored time.
    what, source : str
        Names used in error messages.

    Returns
    -------
    time : ndarray of shape (n_samples,)
        Time of each sample.
    """
    if dt is None and "t" in struct:
        time = _as_float_array(struct["t"], f"{what} field 't'", source).reshape(-1)
        if time.size != n_samples:
            raise ValueError(
                f"{source}: {what} field 't' has {time.size} values for "
                f"{n_samples} samples."
            )
        _check_finite(time, f"{what} field 't'", source)
        return time
    if dt is None and "dt" in struct:
        stored = _as_float_array(struct["dt"], f"{what} field 'dt'", source)
        stored = stored.reshape(-1)
        if stored.size != 1 or not np.isfinite(stored[0]) or stored[0] <= 0:
            raise ValueError(f"{source}: {what} field 'dt' is not a positive scalar.")
        dt = float(stored[0])
    return np.arange(n_samples) * (_DEFAULT_DT if dt is None else dt)


def _demos_from_mat(path, fields, dt):
    """Read demonstrations from a PbDlib or LASA MAT-file.

    Parameters
    ----------
    path : pathlib.Path
        MAT-file with a ``demos`` variable.
    fields : sequence of str
        Struct fields stacked, in this order, into the outputs.
    dt : float or None
        Sampling period overriding the stored time.

    Returns
    -------
    X : ndarray of shape (n_samples, 1)
    y : ndarray of shape (n_samples, n_outputs)
    groups : ndarray of shape (n_samples,)
    """
    times, outputs, widths = [], [], None
    for i, struct in enumerate(_read_mat_demos(path)):
        what = f"demos{{{i + 1}}}"
        missing = [f for f in fields if f not in struct]
        if missing:
            raise ValueError(
                f"{path}: {what} has no field(s) {missing}; its fields are "
                f"{list(struct)}."
            )
        # Fields are stored feature-major, (n_dims, T): transpose to sample rows.
        blocks = []
        for field in fields:
            block = _as_float_array(struct[field], f"{what}.{field}", path)
            if block.ndim != 2:
                raise ValueError(
                    f"{path}: {what}.{field} must be a 2-D (n_dims, T) array, "
                    f"got shape {block.shape}."
                )
            blocks.append(block.T)
        lengths = {block.shape[0] for block in blocks}
        if len(lengths) != 1:
            raise ValueError(
                f"{path}: inconsistent shapes in {what}: fields {list(fields)} have "
                f"shapes {[block.T.shape for block in blocks]}."
            )
        rows = [block.shape[1] for block in blocks]
        widths = rows if widths is None else widths
        if rows != widths:
            raise ValueError(
                f"{path}: inconsistent shapes: fields {list(fields)} have {rows} rows"
                f" in {what} but {widths} in demos{{1}}."
            )
        output = np.hstack(blocks)
        _check_finite(output, what, path)
        outputs.append(output)
        times.append(_struct_time(struct, output.shape[0], dt, what, path))
    groups = np.repeat(np.arange(len(outputs)), [len(t) for t in times])
    return np.concatenate(times)[:, np.newaxis], np.vstack(outputs), groups


def _missing_columns(columns, frame, source):
    """Raise a ValueError if some of ``columns`` are not in ``frame``."""
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(
            f"{source}: no column(s) {missing}; columns are {list(frame.columns)}."
        )


def _numeric_block(frame, columns, what, source):
    """Columns of a table as a finite float array, or a ValueError naming them."""
    non_numeric = [
        c for c in columns if not pd.api.types.is_numeric_dtype(frame[c].dtype)
    ]
    if non_numeric:
        raise ValueError(f"{source}: {what} column(s) {non_numeric} are not numeric.")
    values = frame[list(columns)].to_numpy(dtype=float)
    _check_finite(values, f"{what} columns {list(columns)}", source)
    return values


def _demos_from_table(frame, source, dt, demo_column, input_columns, output_columns):
    """Read demonstrations from a long-format table.

    Parameters
    ----------
    frame : pandas.DataFrame
        One row per sample.
    source : str
        Name of the table in error messages.
    dt, demo_column, input_columns, output_columns
        As in :func:`load_demonstrations`.

    Returns
    -------
    X : ndarray of shape (n_samples, n_inputs)
    y : ndarray of shape (n_samples, n_outputs)
    groups : ndarray of shape (n_samples,)
    """
    if frame.shape[0] == 0:
        raise ValueError(f"{source}: the table is empty.")
    _missing_columns([demo_column], frame, source)
    if dt is not None and input_columns is not None:
        raise ValueError(
            "dt builds the time input; it cannot be combined with input_columns."
        )
    # The default input is the time column 't'; dt replaces its values.
    time_like = ["t"] if "t" in frame.columns else []
    inputs = time_like if input_columns is None else list(input_columns)
    if output_columns is None:
        excluded = {demo_column, *inputs}
        outputs = [
            c
            for c in frame.columns
            if c not in excluded and pd.api.types.is_numeric_dtype(frame[c].dtype)
        ]
    else:
        outputs = list(output_columns)
    if not outputs:
        raise ValueError(f"{source}: no output column.")
    _missing_columns(inputs + outputs, frame, source)

    if frame[demo_column].isna().any():
        raise ValueError(f"{source}: column {demo_column!r} has missing demo ids.")
    frame = frame.sort_values(demo_column, kind="stable")
    groups = pd.factorize(frame[demo_column], sort=True)[0]
    y = _numeric_block(frame, outputs, "output", source)
    if inputs and dt is None:
        X = _numeric_block(frame, inputs, "input", source)
    else:
        # No stored time (or an explicit dt): t_n = n * dt within each demonstration.
        step = _DEFAULT_DT if dt is None else dt
        index = frame.groupby(demo_column, sort=False).cumcount().to_numpy()
        X = (index * step)[:, np.newaxis]
    return X, y, groups


@validate_params(
    {
        "path_or_frame": [str, os.PathLike, pd.DataFrame],
        "fields": [tuple, list],
        "dt": [Interval(Real, 0, None, closed="neither"), None],
        "demo_column": [str],
        "input_columns": [tuple, list, None],
        "output_columns": [tuple, list, None],
    },
    prefer_skip_nested_validation=True,
)
def load_demonstrations(
    path_or_frame,
    *,
    fields=("pos",),
    dt=None,
    demo_column="demo",
    input_columns=None,
    output_columns=None,
):
    """Load demonstrations from a MAT-file, a CSV file or a DataFrame.

    Three sources are understood:

    - PbDlib MAT-files (the 2Dletters data): a variable ``demos``, a 1 x H cell
      array of structs with fields ``pos``, ``vel``, ``acc``, each of shape
      (2, T); no time is stored, so sample n gets time ``n * 0.01``.
    - LASA-handwriting MAT-files: ``demos`` a 1 x H cell (or struct array) of
      structs with fields ``pos`` (2, T), ``t`` (1, T), ``vel``, ``acc``, ``dt``;
      the time is read from ``t``.
    - Long-format tables (``.csv`` path or :class:`pandas.DataFrame`): one row per
      sample, a column naming the demonstration, input and output columns.

    Parameters
    ----------
    path_or_frame : str, os.PathLike or pandas.DataFrame
        A ``.mat`` or ``.csv`` file, or a table. A relative path that does not
        exist from the working directory is looked up in the folder named by the
        environment variable ``T2FMP_DATA_DIR`` (``"2Dletters/G.mat"``), and a
        bare capital letter (``"G"``) names ``2Dletters/G.mat`` there.
    fields : tuple of str, default=("pos",)
        MAT-files only: struct fields that become output columns, stacked in this
        order; ``("pos", "vel")`` gives 4 columns for planar data.
    dt : float, default=None
        Sampling period. If given, the time of sample n of each demonstration is
        ``n * dt``, replacing any stored time (MAT field ``t``, column ``t``). If
        None, the stored time is used; without one, a ``dt`` struct field, and
        otherwise 0.01 (the 2Dletters convention).
    demo_column : str, default="demo"
        Tables only: column identifying the demonstration of each row.
    input_columns : list of str, default=None
        Tables only: input columns. None means ``["t"]`` if a ``t`` column exists,
        else a time column built from ``dt``.
    output_columns : list of str, default=None
        Tables only: output columns. None means every other numeric column.

    Returns
    -------
    X : ndarray of shape (n_samples, n_inputs)
        Inputs; the time column for MAT-files.
    y : ndarray of shape (n_samples, n_outputs)
        Outputs, e.g. positions.
    groups : ndarray of shape (n_samples,)
        Demonstration id in 0..H-1. MAT-files keep the file order; tables are
        sorted stably by the demo column (ids numbered in sorted order), the rows
        of a demonstration keeping their given order.

    Raises
    ------
    FileNotFoundError
        If the file is found neither as given nor in ``$T2FMP_DATA_DIR``, or if
        ``T2FMP_DATA_DIR`` names no directory.
    ValueError
        If the file is malformed (no ``demos`` variable, missing struct fields,
        inconsistent shapes, non-finite values, an empty table) or its extension
        is neither ``.mat`` nor ``.csv``. The message names the file.

    See Also
    --------
    make_letter_demos : Synthetic demonstrations in the same layout.

    Examples
    --------
    >>> import pandas as pd
    >>> from t2fmp_sklearn.datasets import load_demonstrations
    >>> frame = pd.DataFrame({"demo": [1, 0, 1, 0], "t": [0.0, 0.0, 0.1, 0.1],
    ...                       "x": [10.0, 0.0, 11.0, 1.0]})
    >>> X, y, groups = load_demonstrations(frame)
    >>> y.ravel().tolist(), groups.tolist()
    ([0.0, 1.0, 10.0, 11.0], [0, 0, 1, 1])
    """
    names = [f for f in fields if isinstance(f, str)]
    if not fields or len(names) != len(fields):
        raise ValueError(f"fields must be a non-empty tuple of str, got {fields!r}.")
    if isinstance(path_or_frame, pd.DataFrame):
        return _demos_from_table(
            path_or_frame, "DataFrame", dt, demo_column, input_columns, output_columns
        )
    path = _resolve(path_or_frame, "demonstration", letter_folder="2Dletters")
    suffix = path.suffix.lower()
    if suffix == ".mat":
        return _demos_from_mat(path, tuple(fields), dt)
    if suffix == ".csv":
        try:
            frame = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise ValueError(f"{path}: not a readable CSV file ({exc}).") from exc
        return _demos_from_table(
            frame, str(path), dt, demo_column, input_columns, output_columns
        )
    raise ValueError(
        f"{path}: unknown extension {path.suffix!r}; expected '.mat' or '.csv'."
    )


def _load_text_array(source, path):
    """Parse whitespace-separated numbers (``#`` comments) into a 2-D array."""
    try:
        with warnings.catch_warnings():
            # An empty file only warns in NumPy; it is reported as an error below.
            warnings.simplefilter("ignore", UserWarning)
            data = np.loadtxt(source, dtype=float, comments="#", ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{path}: malformed point data ({exc}).") from exc
    if data.size == 0:
        raise ValueError(f"{path}: no points.")
    return data


def _pcd_header(raw, path):
    """Parse the header of a PCD file.

    Parameters
    ----------
    raw : bytes
        The whole file.
    path : pathlib.Path
        Name used in error messages.

    Returns
    -------
    header : dict of str to list of str
        Upper-case keywords (FIELDS, COUNT, POINTS, DATA, ...) and their values.
    body_start : int
        Byte offset of the first data line.
    """
    header, offset = {}, 0
    while offset < len(raw):
        end = raw.find(b"\n", offset)
        end = len(raw) if end < 0 else end
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            return header, offset
    raise ValueError(f"{path}: PCD header has no DATA line.")


def _read_pcd(path):
    """Read the x, y (and z) columns of an ASCII PCD file.

    Parameters
    ----------
    path : pathlib.Path
        PCD file (versions 0.5 to 0.7) with ``DATA ascii``.

    Returns
    -------
    points : ndarray of shape (n_points, 2) or (n_points, 3)
    """
    raw = path.read_bytes()
    header, body_start = _pcd_header(raw, path)
    data_kind = header["DATA"][0].lower() if header["DATA"] else ""
    if data_kind != "ascii":
        raise ValueError(
            f"{path}: PCD 'DATA {data_kind}' is not supported: only DATA ascii is "
            "supported."
        )
    fields = [f.lower() for f in header.get("FIELDS", [])]
    if "x" not in fields or "y" not in fields:
        raise ValueError(f"{path}: PCD FIELDS {fields} must contain x and y.")
    try:
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
        if "POINTS" in header:
            n_points = int(header["POINTS"][0])
        else:
            n_points = int(header["WIDTH"][0]) * int(header["HEIGHT"][0])
    except (KeyError, IndexError, ValueError) as exc:
        raise ValueError(
            f"{path}: malformed PCD header (COUNT, POINTS or WIDTH/HEIGHT)."
        ) from exc
    if len(counts) != len(fields):
        raise ValueError(f"{path}: PCD COUNT {counts} does not match FIELDS {fields}.")

    body = raw[body_start:].decode("ascii", errors="replace").splitlines()
    data = _load_text_array(body, path)
    if data.shape[1] != sum(counts):
        raise ValueError(
            f"{path}: PCD data has {data.shape[1]} columns, header declares "
            f"{sum(counts)}."
        )
    if data.shape[0] != n_points:
        raise ValueError(
            f"{path}: PCD data has {data.shape[0]} points, header declares {n_points}."
        )
    # A field with COUNT > 1 spans several columns: locate x, y, z by offsets.
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    axes = [a for a in ("x", "y", "z") if a in fields]
    return data[:, [starts[fields.index(a)] for a in axes]]


@validate_params(
    {"path": [str, os.PathLike]},
    prefer_skip_nested_validation=True,
)
def load_point_cloud(path):
    """Load a 2-D or 3-D point cloud from a text or ASCII PCD file.

    Two formats are understood:

    - ``.pcd``: Point Cloud Data with ``DATA ascii``. ``FIELDS`` must contain
      ``x`` and ``y`` (``z`` optional, other fields ignored) and the number of
      data rows must equal ``POINTS`` (or ``WIDTH * HEIGHT``).
    - any other extension: whitespace-separated text, one point per line with 2
      or 3 columns; lines or line ends starting with ``#`` are comments.

    Parameters
    ----------
    path : str or os.PathLike
        File to read. A relative path that does not exist from the working
        directory is looked up in ``$T2FMP_DATA_DIR``
        (``"pointclouds-probreg/bunny.pcd"``).

    Returns
    -------
    points : ndarray of shape (n_points, 2) or (n_points, 3)
        Point coordinates, float64.

    Raises
    ------
    FileNotFoundError
        If the file is found neither as given nor in ``$T2FMP_DATA_DIR``.
    ValueError
        If the file is malformed: ragged or non-numeric rows, a column count other
        than 2 or 3, no points, non-finite coordinates, a binary PCD, a PCD header
        without x/y fields or with a wrong point count.

    See Also
    --------
    make_point_cloud : Synthetic point clouds.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from t2fmp_sklearn.datasets import load_point_cloud
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = pathlib.Path(folder) / "square.txt"
    ...     _ = path.write_text("# x y\\n0 0\\n1 0\\n1 1\\n0 1\\n")
    ...     load_point_cloud(path).shape
    (4, 2)
    """
    path = _resolve(path, "point-cloud")
    if path.suffix.lower() == ".pcd":
        points = _read_pcd(path)
    else:
        points = _load_text_array(path, path)
        if points.shape[1] not in (2, 3):
            raise ValueError(
                f"{path}: points must have 2 or 3 columns, got {points.shape[1]}."
            )
    _check_finite(points, "the point coordinates", path)
    return np.ascontiguousarray(points, dtype=np.float64)
