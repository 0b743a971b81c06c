"""Run every benchmark script of this folder and summarise times and failures.

Discovers ``table_*.py`` and ``bench_*.py`` here (sorted by name) and runs each in
its own process with this interpreter, passing ``--quick``, ``--seed`` and
``--output-dir`` through. A script fails when it exits with a non-zero code (or
runs past ``--timeout``) or writes no ``.md`` and ``.csv`` results. The summary
(script, seconds, exit code, files written) is printed and written as
``run_all.md``/``run_all.csv`` beside the results; the exit code is 1 when any
script failed. With ``--quick`` and no ``--output-dir``, every script writes into
one new temporary folder, printed at the start and the end, never into
``benchmarks/results``.

The children get the repository root prepended to ``PYTHONPATH`` (so a source
checkout needs no install) and ``MPLBACKEND=Agg`` unless it is set; thread
settings such as ``OMP_NUM_THREADS`` are inherited.

Usage::

    python benchmarks/run_all.py [--quick] [--seed N] [--output-dir DIR]
                                 [--only PATTERN ...] [--timeout SECONDS]
"""

import fnmatch
import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
from _harness import (
    BENCHMARKS_DIR,
    REPO_ROOT,
    ResultsWriter,
    dataframe_to_markdown,
    progress,
    run_main,
)

#: Lines of a failed script's stderr shown in the report.
TAIL_LINES = 15


def discover(folder=BENCHMARKS_DIR, only=None):
    """The benchmark scripts of ``folder``: ``table_*.py`` and ``bench_*.py``, sorted.

    Parameters
    ----------
    folder : pathlib.Path, default=BENCHMARKS_DIR
        Where to look.
    only : list of str, default=None
        Shell-style patterns (``"table_*"``); a script is kept when its file name
        matches one of them. None keeps every script.

    Returns
    -------
    scripts : list of pathlib.Path
    """
    scripts = [*folder.glob("table_*.py"), *folder.glob("bench_*.py")]
    if only:
        scripts = [
            path
            for path in scripts
            if any(fnmatch.fnmatch(path.name, pattern) for pattern in only)
        ]
    return sorted(scripts, key=lambda path: path.name)


def child_environment():
    """Environment of the scripts: repository root on ``PYTHONPATH``, Agg backend."""
    env = dict(os.environ)
    paths = [str(REPO_ROOT), *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _relative(path):
    """``path`` relative to the repository root when inside it (the children's cwd).

    The scripts state their command line in their results; relative paths keep it
    the same on every checkout.
    """
    try:
        return str(Path(path).relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def _snapshot(folder):
    """Modification time of every results file in ``folder``."""
    if not folder.is_dir():
        return {}
    return {
        path.name: path.stat().st_mtime_ns
        for path in folder.iterdir()
        if path.suffix in (".md", ".csv", ".png")
    }


def run_script(script, flags, output_dir, timeout):
    """Run one script; return its summary row and its captured stderr.

    Returns
    -------
    row : dict
        ``script``, ``seconds``, ``exit code``, ``status`` and ``files`` (the
        results files it created or rewrote).
    stderr : str
    """
    before = _snapshot(output_dir)
    start = time.perf_counter()
    try:
        completed = subprocess.run(
            [sys.executable, _relative(script), *flags],
            cwd=REPO_ROOT,
            env=child_environment(),
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        code, stderr = completed.returncode, completed.stderr
    except subprocess.TimeoutExpired as exc:
        # The partial output of a timed-out child may come back as bytes.
        code, stderr = None, exc.stderr or ""
        if isinstance(stderr, bytes):
            stderr = stderr.decode(errors="replace")
    seconds = time.perf_counter() - start
    after = _snapshot(output_dir)
    written = sorted(name for name, mtime in after.items() if before.get(name) != mtime)
    has_results = {Path(name).suffix for name in written} >= {".md", ".csv"}
    if code is None:
        status = f"FAIL (timeout after {timeout:g} s)"
    elif code != 0:
        status = "FAIL"
    elif not has_results:
        status = "FAIL (no .md and .csv written)"
    else:
        status = "ok"
    row = {
        "script": script.name,
        "seconds": seconds,
        "exit code": "" if code is None else code,
        "status": status,
        "files": " ".join(written),
    }
    return row, stderr


def main(args):
    scripts = discover(only=args.only)
    if not scripts:
        print(f"No benchmark script matches {args.only}.", file=sys.stderr)
        return 2
    output_dir = Path(args.output_dir).resolve()
    output_dir.mkdir(parents=True, exist_ok=True)
    flags = ["--seed", str(args.seed), "--output-dir", _relative(output_dir)]
    if args.quick:
        flags.insert(0, "--quick")
    rows = []
    start = time.perf_counter()
    for script in progress(scripts, "scripts"):
        row, stderr = run_script(script, flags, output_dir, args.timeout)
        rows.append(row)
        if row["status"] != "ok":
            tail = "\n".join(stderr.strip().splitlines()[-TAIL_LINES:])
            print(f"\n{script.name}: {row['status']}\n{tail}\n", file=sys.stderr)
    total = time.perf_counter() - start
    table = pd.DataFrame(rows).set_index("script")
    failed = table.index[table["status"] != "ok"].tolist()
    writer = ResultsWriter.from_args(
        args,
        "run_all",
        "The benchmark suite: time and status of every script",
        notes=(
            f"{len(scripts)} scripts in {total:.1f} s, {len(failed)} failed"
            + (f" ({', '.join(failed)})" if failed else "")
            + ". Each script ran in its own process with the flags "
            f"`{' '.join(flags)}`; `files`: the results it created or rewrote."
        ),
    )
    writer.add_table(table, heading="Scripts", float_format="{:.1f}")
    writer.write()
    print(dataframe_to_markdown(table, float_format="{:.1f}"))
    print(f"\n{len(scripts)} scripts, {total:.1f} s, {len(failed)} failed")
    print(f"Results: {output_dir}")
    return 1 if failed else 0


def add_arguments(parser):
    parser.add_argument(
        "--only",
        action="append",
        metavar="PATTERN",
        help="run only the scripts whose file name matches this shell pattern "
        "(repeatable), e.g. --only 'table_*'",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="seconds after which a script is stopped and counted as failed",
    )


if __name__ == "__main__":
    run_main(main, add_arguments=add_arguments)
