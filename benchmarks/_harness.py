"""Shared harness of the benchmark scripts: timing, provenance, result tables.

Every script in this folder reproduces one table of the paper. It calls
:func:`run_main` with its ``main(args)``, times callables with
:func:`time_callable`, and writes its tables with :class:`ResultsWriter` to
``benchmarks/results/<name>.md`` (for reading) and ``<name>.csv`` (for
analysis). The Markdown header states what is needed to reproduce the numbers:
command line, seed, date, machine and library versions.
"""

import argparse
import importlib.metadata
import itertools
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from t2fmp_sklearn.datasets import data_dir

BENCHMARKS_DIR = Path(__file__).resolve().parent
REPO_ROOT = BENCHMARKS_DIR.parent
DEFAULT_OUTPUT_DIR = BENCHMARKS_DIR / "results"

#: Libraries whose versions every results file states.
DEFAULT_LIBRARIES = (
    "t2fmp-sklearn",
    "numpy",
    "scipy",
    "scikit-learn",
    "pandas",
    "cvxpy",
    "clarabel",
)

# Loop counts tried when calibrating a timing, as timeit's autorange: 1, 2, 5, 10...
_AUTORANGE_STEPS = (1, 2, 5)


# ---------------------------------------------------------------------------
# Timing
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Timing:
    """Per-call wall-clock times of a callable, in seconds.

    Attributes
    ----------
    median : float
        Median per-call time over the runs.
    iqr : float
        Interquartile range (75th minus 25th percentile) of the per-call times.
    n_runs : int
        Number of timed runs.
    number : int
        Calls per run; each run's time is divided by it.
    times : tuple of float
        Per-call time of every run.
    """

    median: float
    iqr: float
    n_runs: int
    number: int
    times: tuple = field(repr=False)

    def as_dict(self):
        """Return the summary fields as a dict (without the raw times)."""
        return {
            "median": self.median,
            "iqr": self.iqr,
            "n_runs": self.n_runs,
            "number": self.number,
        }


def _loop_counts():
    """Yield 1, 2, 5, 10, 20, 50, ... calls per run, as timeit's autorange."""
    for exponent in itertools.count():
        for step in _AUTORANGE_STEPS:
            yield step * 10**exponent


def _run_loop(func, number):
    """Seconds taken by ``number`` consecutive calls of ``func``."""
    start = time.perf_counter()
    for _ in range(number):
        func()
    return time.perf_counter() - start


def time_callable(func, *, repeat=7, min_time=0.05, warmup=1):
    """Time a no-argument callable, timeit-style.

    After ``warmup`` untimed calls, the number of calls per run is raised
    through 1, 2, 5, 10, 20, 50, ... until one run lasts at least ``min_time``
    seconds (as :meth:`timeit.Timer.autorange`); that calibration run counts as
    the first of ``repeat`` runs, so a slow callable is not run needlessly.

    Parameters
    ----------
    func : callable
        Called without arguments; wrap arguments with a lambda or
        :func:`functools.partial`.
    repeat : int, default=7
        Number of timed runs.
    min_time : float, default=0.05
        Minimum duration of one run, in seconds.
    warmup : int, default=1
        Untimed calls before timing (imports, caches, JIT).

    Returns
    -------
    timing : Timing
        Median and IQR of the per-call times, number of runs and calls per run.
    """
    if repeat < 1:
        raise ValueError(f"repeat must be >= 1, got {repeat}.")
    for _ in range(warmup):
        func()
    for number in _loop_counts():
        elapsed = _run_loop(func, number)
        if elapsed >= min_time:
            break
    times = [elapsed / number]
    times += [_run_loop(func, number) / number for _ in range(repeat - 1)]
    q25, median, q75 = np.percentile(times, [25, 50, 75])
    return Timing(
        median=float(median),
        iqr=float(q75 - q25),
        n_runs=repeat,
        number=number,
        times=tuple(times),
    )


# ---------------------------------------------------------------------------
# Provenance: machine, libraries, command line
# ---------------------------------------------------------------------------


def _cpu_model(cpuinfo=Path("/proc/cpuinfo")):
    """CPU model name from ``cpuinfo`` (Linux), else from :mod:`platform`."""
    if cpuinfo.is_file():
        fields = {}
        for line in cpuinfo.read_text(errors="replace").splitlines():
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
        # x86 says "model name" (its "model" is a number); ARM kernels give
        # "Hardware" or "Model", some others "cpu model".
        for key in ("model name", "Hardware", "Model", "cpu model"):
            if fields.get(key):
                return fields[key]
    return platform.processor() or platform.machine() or "unknown"


def _total_ram_bytes():
    """Physical memory in bytes, or None when the platform does not say."""
    meminfo = Path("/proc/meminfo")
    if meminfo.is_file():
        for line in meminfo.read_text(errors="replace").splitlines():
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) * 1024
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return None


def machine_info():
    """Describe the machine the benchmark runs on.

    Returns
    -------
    info : dict
        ``cpu`` (model name), ``logical_cores``, ``ram`` (e.g. ``"15.5 GiB"``),
        ``os`` and ``python`` (version and implementation).
    """
    ram = _total_ram_bytes()
    return {
        "cpu": _cpu_model(),
        "logical_cores": os.cpu_count(),
        "ram": "unknown" if ram is None else f"{ram / 2**30:.1f} GiB",
        "os": platform.platform(),
        "python": f"{platform.python_version()} ({platform.python_implementation()})",
    }


def library_versions(names=DEFAULT_LIBRARIES):
    """Installed versions of the named distributions.

    Parameters
    ----------
    names : iterable of str, default=DEFAULT_LIBRARIES
        Distribution names as pip knows them (``"scikit-learn"``).

    Returns
    -------
    versions : dict
        Name to version, or ``"not installed"``. A package importable from the
        source tree without being installed reports its ``__version__``.
    """
    versions = {}
    for name in names:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = _source_tree_version(name)
    return versions


def _source_tree_version(name):
    """``__version__`` of an importable but not installed package."""
    try:
        module = __import__(name.replace("-", "_"))
    except ImportError:
        return "not installed"
    version = getattr(module, "__version__", None)
    return f"{version} (source tree)" if version else "not installed"


def git_revision():
    """Short commit hash of the repository, with ``+dirty`` for local changes.

    Returns
    -------
    revision : str
        ``"unknown"`` outside a git checkout.
    """
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=REPO_ROOT,
            capture_output=True, text=True, check=True, timeout=10,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO_ROOT,
            capture_output=True, text=True, check=True, timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+dirty" if status else "")


def command_line():
    """The command that started this process, ready to paste in a shell.

    Uses :data:`sys.orig_argv`, so ``python -m benchmarks.x --quick`` and
    ``python benchmarks/x.py --quick`` are reported as typed; the interpreter
    path is shortened to ``python``.

    Returns
    -------
    command : str
    """
    argv = list(getattr(sys, "orig_argv", None) or [sys.executable, *sys.argv])
    return shlex.join(["python", *argv[1:]])


def shared_data_dir():
    """Folder of the real data sets, or None to use the embedded data.

    :func:`t2fmp_sklearn.datasets.data_dir`: ``$T2FMP_DATA_DIR`` when set, else
    ``../shared/data`` beside the repository when it exists, else None; a
    ``T2FMP_DATA_DIR`` that names no folder raises ``NotADirectoryError`` (a typo
    must not silently fall back to the embedded data).
    """
    return data_dir()


# ---------------------------------------------------------------------------
# Markdown tables and results files
# ---------------------------------------------------------------------------


def _has_default_index(frame):
    """Whether the index is an unnamed RangeIndex, carrying no information."""
    return isinstance(frame.index, pd.RangeIndex) and frame.index.name is None


def _escape_cell(text):
    """Make a string safe inside a Markdown table cell."""
    text = str(text).replace("\\", "\\\\").replace("|", "\\|")
    return " ".join(text.splitlines())


def _format_value(value, float_format):
    """One cell's text: floats through ``float_format``, missing values empty."""
    if value is None or (pd.api.types.is_scalar(value) and pd.isna(value)):
        return ""
    if isinstance(value, float | np.floating):
        return float_format.format(value)
    return str(value)


def dataframe_to_markdown(frame, *, float_format="{:.4g}", index=None):
    """Render a DataFrame as a GitHub-flavoured Markdown table.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table; column labels and cells are converted with ``str``.
    float_format : str, default="{:.4g}"
        :meth:`str.format` pattern for float cells.
    index : bool, default=None
        Whether to write the index as the first column; None writes it unless
        it is an unnamed :class:`~pandas.RangeIndex`.

    Returns
    -------
    table : str
        The table, numeric columns right-aligned, pipes escaped, no trailing
        newline.
    """
    if index is None:
        index = not _has_default_index(frame)
    if index:
        frame = frame.reset_index()
    # MultiIndex column labels are tuples: join their levels.
    header = [
        _escape_cell(" / ".join(map(str, c)) if isinstance(c, tuple) else c)
        for c in frame.columns
    ]
    numeric = [pd.api.types.is_numeric_dtype(dtype) for dtype in frame.dtypes]
    rule = ["---:" if is_num else "---" for is_num in numeric]
    rows = [
        [_escape_cell(_format_value(value, float_format)) for value in row]
        for row in frame.itertuples(index=False, name=None)
    ]
    lines = ["| " + " | ".join(cells) + " |" for cells in [header, rule, *rows]]
    return "\n".join(lines)


def _with_paper_columns(ours, paper):
    """Place each column of ``paper`` right after ours of the same name.

    Parameters
    ----------
    ours : pandas.DataFrame
        Our measurements.
    paper : pandas.DataFrame or dict
        The paper's figures, aligned on our index; every column must name one
        of ours. Renamed ``"<column> (paper)"``.

    Returns
    -------
    table : pandas.DataFrame
    """
    paper = pd.DataFrame(paper, index=ours.index)
    unknown = [c for c in paper.columns if c not in ours.columns]
    if unknown:
        raise ValueError(f"paper columns {unknown} match none of ours.")
    table = {}
    for column in ours.columns:
        table[column] = ours[column]
        if column in paper.columns:
            table[f"{column} (paper)"] = paper[column]
    return pd.DataFrame(table, index=ours.index)


@dataclass
class _Section:
    heading: str
    table: pd.DataFrame
    notes: str
    float_format: str


class ResultsWriter:
    """Collect result tables and write them with their provenance.

    Parameters
    ----------
    name : str
        File stem: writes ``<output_dir>/<name>.md`` and ``<name>.csv``.
    title : str
        Title of the results page (e.g. the paper table reproduced).
    seed : int
        Seed of the run, stated in the header.
    output_dir : path-like, default=DEFAULT_OUTPUT_DIR
        Folder of the results files (created if missing).
    notes : str, default=""
        Free text placed under the header (data used, deviations from the
        paper, how to read the ratios).
    libraries : iterable of str, default=DEFAULT_LIBRARIES
        Distributions whose versions are stated.
    command : str, default=None
        Command line to state; None means the one of this process.
    quick : bool, default=False
        Whether the run used ``--quick`` sizes; stated in the header so that
        quick numbers are never quoted as results.

    Examples
    --------
    >>> import tempfile
    >>> import pandas as pd
    >>> ours = pd.DataFrame({"Et": [1.31, 1.25]},
    ...                     index=pd.Index(["A", "G"], name="letter"))
    >>> writer = ResultsWriter("table_2", "Table II", seed=0)
    >>> _ = writer.add_table(ours, heading="Letters", paper={"Et": [1.26, 1.27]})
    >>> print(dataframe_to_markdown(writer.to_frame()))
    | section | letter | Et | Et (paper) |
    | --- | --- | ---: | ---: |
    | Letters | A | 1.31 | 1.26 |
    | Letters | G | 1.25 | 1.27 |
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     writer.output_dir = folder
    ...     md_path, csv_path = writer.write()
    ...     print(md_path.name, csv_path.name)
    table_2.md table_2.csv
    """

    def __init__(
        self, name, title, *, seed, output_dir=DEFAULT_OUTPUT_DIR, notes="",
        libraries=DEFAULT_LIBRARIES, command=None, quick=False,
    ):
        self.name = name
        self.title = title
        self.seed = seed
        self.output_dir = Path(output_dir)
        self.notes = notes
        self.libraries = tuple(libraries)
        self.command = command
        self.quick = quick
        self._sections = []

    @classmethod
    def from_args(cls, args, name, title, **kwargs):
        """Writer using the seed, output folder and mode of parsed flags.

        Parameters
        ----------
        args : argparse.Namespace
            From :func:`run_main` (``seed``, ``output_dir``, ``quick``).
        name, title : str
            As in the constructor.
        **kwargs
            Other constructor arguments (``notes``, ``libraries``).

        Returns
        -------
        writer : ResultsWriter
        """
        return cls(
            name, title, seed=args.seed, output_dir=args.output_dir,
            quick=args.quick, **kwargs,
        )

    def add_table(self, table, *, heading="", paper=None, notes="",
                  float_format="{:.4g}"):
        """Add one table as a section of the results file.

        Parameters
        ----------
        table : pandas.DataFrame
            Our results; a meaningful index (e.g. the method) is written as
            the first column.
        heading : str, default=""
            Section heading; sections must have distinct headings.
        paper : pandas.DataFrame or dict, default=None
            The paper's figures for some of our columns, placed next to them
            as ``"<column> (paper)"``.
        notes : str, default=""
            Text printed under the heading.
        float_format : str, default="{:.4g}"
            Format of float cells in the Markdown table.

        Returns
        -------
        self : ResultsWriter
        """
        if any(section.heading == heading for section in self._sections):
            raise ValueError(f"a section with heading {heading!r} already exists.")
        if paper is not None:
            table = _with_paper_columns(table, paper)
        self._sections.append(_Section(heading, table, notes, float_format))
        return self

    def header(self):
        """The Markdown provenance block (title, command, seed, date, machine).

        Returns
        -------
        header : str
        """
        machine = machine_info()
        versions = library_versions(self.libraries)
        lines = [
            f"# {self.title}",
            "",
            f"- Command: `{self.command or command_line()}`",
            f"- Seed: {self.seed}",
            "- Mode: "
            + ("quick (tiny sizes, few repeats: a smoke run, not results)"
               if self.quick else "full"),
            f"- Date (UTC): {datetime.now(timezone.utc).isoformat(timespec='seconds')}",
            f"- Revision: {git_revision()}",
            f"- Machine: {machine['cpu']}, {machine['logical_cores']} logical cores, "
            f"{machine['ram']} RAM",
            f"- OS: {machine['os']}",
            f"- Python: {machine['python']}",
            "- Libraries: "
            + ", ".join(f"{name} {version}" for name, version in versions.items()),
            f"- Data: `{self.name}.csv` beside this file holds the same tables.",
        ]
        if self.notes:
            lines += ["", self.notes.strip()]
        return "\n".join(lines)

    def to_markdown(self):
        """The whole results page: header, then one section per table.

        Returns
        -------
        page : str
        """
        parts = [self.header()]
        for section in self._sections:
            if section.heading:
                parts.append(f"## {section.heading}")
            if section.notes:
                parts.append(section.notes.strip())
            parts.append(
                dataframe_to_markdown(section.table, float_format=section.float_format)
            )
        return "\n\n".join(parts) + "\n"

    def to_frame(self):
        """All tables in one long DataFrame with a leading ``section`` column.

        Returns
        -------
        frame : pandas.DataFrame
        """
        frames = []
        for section in self._sections:
            table = section.table
            if not _has_default_index(table):
                table = table.reset_index()
            frames.append(table.assign(section=section.heading))
        if not frames:
            return pd.DataFrame(columns=["section"])
        frame = pd.concat(frames, ignore_index=True)
        return frame[["section", *[c for c in frame.columns if c != "section"]]]

    def write(self):
        """Write ``<name>.md`` and ``<name>.csv`` to the output folder.

        Returns
        -------
        md_path, csv_path : pathlib.Path
        """
        output_dir = Path(self.output_dir)
        output_dir.mkdir(parents=True, exist_ok=True)
        md_path = output_dir / f"{self.name}.md"
        csv_path = output_dir / f"{self.name}.csv"
        md_path.write_text(self.to_markdown(), encoding="utf-8")
        self.to_frame().to_csv(csv_path, index=False)
        return md_path, csv_path


# ---------------------------------------------------------------------------
# Progress and command-line entry point
# ---------------------------------------------------------------------------


def _plain_progress(iterable, desc, total):
    """Yield the items, printing ``desc i/n`` to stderr about 20 times."""
    every = max(1, (total or 0) // 20)
    count = 0
    for count, item in enumerate(iterable, start=1):
        yield item
        if count == 1 or count % every == 0 or count == total:
            print(f"{desc} {count}/{total if total is not None else '?'}",
                  file=sys.stderr, flush=True)


def progress(iterable, desc, total=None):
    """Wrap an iterable with a progress display on stderr.

    Uses ``tqdm`` when it is installed (``pip install "t2fmp-sklearn[bench]"``),
    else prints plain ``desc i/n`` lines.

    Parameters
    ----------
    iterable : iterable
        The items to loop over.
    desc : str
        Label of the loop.
    total : int, default=None
        Number of items; None takes ``len(iterable)`` when defined.

    Returns
    -------
    iterator : iterator
        The same items.
    """
    if total is None and hasattr(iterable, "__len__"):
        total = len(iterable)
    try:
        from tqdm import tqdm
    except ImportError:
        return _plain_progress(iterable, desc, total)
    return iter(tqdm(iterable, desc=desc, total=total, file=sys.stderr))


def make_parser(description=None):
    """Argument parser with the flags shared by every benchmark script.

    Parameters
    ----------
    description : str, default=None
        Help text of the script.

    Returns
    -------
    parser : argparse.ArgumentParser
        With ``--quick``, ``--seed`` and ``--output-dir`` (None when not given:
        see :func:`output_folder`).
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--quick", action="store_true",
        help="tiny sizes and few repeats (the whole suite in under a minute)",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--output-dir", type=Path, default=None,
        help="folder of the results files (default benchmarks/results; with "
        "--quick, a new temporary folder, printed)",
    )
    return parser


def output_folder(args):
    """The folder of a run's results files.

    ``--output-dir`` when given; else :data:`DEFAULT_OUTPUT_DIR` for a full run,
    and a new temporary folder (its path printed) for a ``--quick`` run, so that
    quick numbers never overwrite the committed results.

    Parameters
    ----------
    args : argparse.Namespace
        With ``output_dir`` (None when not given) and ``quick``.

    Returns
    -------
    folder : pathlib.Path
    """
    if args.output_dir is not None:
        return Path(args.output_dir)
    if not args.quick:
        return DEFAULT_OUTPUT_DIR
    folder = Path(tempfile.mkdtemp(prefix="t2fmp-benchmarks-quick-"))
    print(f"--quick without --output-dir: results written to {folder}", flush=True)
    return folder


def run_main(main, *, description=None, add_arguments=None, argv=None):
    """Parse the common flags, then call ``main(args)`` and exit with its code.

    ``args.output_dir`` is the folder of :func:`output_folder`: a ``--quick`` run
    without ``--output-dir`` writes to a new temporary folder.

    Parameters
    ----------
    main : callable
        Takes the parsed :class:`argparse.Namespace`; returns None or an exit
        code.
    description : str, default=None
        Help text; None takes the docstring of ``main``'s module.
    add_arguments : callable, default=None
        Called with the parser to add script-specific flags.
    argv : list of str, default=None
        Arguments to parse; None means ``sys.argv[1:]``.

    Returns
    -------
    code : int
        The exit code (also passed to :func:`sys.exit` when ``argv`` is None).
    """
    if description is None:
        module = sys.modules.get(getattr(main, "__module__", ""), None)
        description = getattr(module, "__doc__", None)
    parser = make_parser(description)
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args(argv)
    args.output_dir = output_folder(args)
    code = main(args) or 0
    if argv is None:
        sys.exit(code)
    return code
