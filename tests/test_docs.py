"""Tests that keep the documentation true to the code.

1. The documentation builds with Sphinx without a warning, with a page for every
   public object of the package.
2. Every ``docs/examples/*.py`` script runs.
3. Every numbered equation of the paper has a row in ``docs/equations.rst``.
4. The code paths the pages quote (``fuzzy._stack.ModelStack``) exist.
5. The runnable code blocks of the pages (``.. code-block:: python`` with
   ``:class: run``) run, page by page, in order.
6. The README's command lines run as written, without an activated environment.
"""

import importlib
import inspect
import os
import pkgutil
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from docutils import nodes
from docutils.core import publish_doctree

import t2fmp_sklearn

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
N_EQUATIONS = 39
# What a build writes into docs/ itself (autosummary stubs, the gallery pages).
GENERATED = ("_build", "generated", "auto_examples", "sg_execution_times.rst")


# ---------------------------------------------------------------------------
# 1. Sphinx build
# ---------------------------------------------------------------------------


def build_docs(source, output):
    """Build the HTML documentation of ``source`` into ``output`` as the README
    says, warnings as errors, the gallery rendered without running the examples."""
    command = [
        sys.executable,
        "-m",
        "sphinx",
        "-W",
        "--keep-going",
        "-q",
        "-b",
        "html",
        "-D",
        "plot_gallery=0",
        "-d",
        str(output / "doctrees"),
        str(source),
        str(output / "html"),
    ]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)


def public_objects():
    """(module name, name) of the classes and functions of the package that a
    public module lists in ``__all__``."""
    names = [t2fmp_sklearn.__name__] + [
        info.name
        for info in pkgutil.walk_packages(t2fmp_sklearn.__path__, "t2fmp_sklearn.")
        if not any(part.startswith("_") for part in info.name.split("."))
    ]
    found = []
    for module in map(importlib.import_module, names):
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if inspect.isclass(obj) or inspect.isroutine(obj):
                if obj.__module__.startswith("t2fmp_sklearn"):
                    found.append((module.__name__, name))
    return found


@pytest.fixture(scope="module")
def built_docs(tmp_path_factory):
    """The documentation built from a copy of docs/, so that the build leaves
    the working tree as it was."""
    tmp = tmp_path_factory.mktemp("docs")
    source = tmp / "docs"
    shutil.copytree(DOCS, source, ignore=shutil.ignore_patterns(*GENERATED))
    result = build_docs(source, tmp)
    return tmp / "html", result


@pytest.mark.slow
def test_docs_build_without_warnings(built_docs):
    html, result = built_docs
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-6000:]
    assert "WARNING" not in result.stderr, result.stderr[-6000:]
    for page in ("index", "getting_started", "architecture", "equations", "api"):
        assert (html / f"{page}.html").is_file(), page
    gallery = sorted(p.stem for p in (html / "auto_examples").glob("*.html"))
    scripts = sorted(p.stem for p in (DOCS / "examples").glob("*.py"))
    assert set(scripts) <= set(gallery), gallery


@pytest.mark.slow
def test_api_reference_has_a_page_for_every_public_object(built_docs):
    html, result = built_docs
    assert result.returncode == 0, result.stderr[-6000:]
    pages = {p.stem for p in (html / "generated").glob("*.html")}
    documented = {page.rsplit(".", 1)[-1] for page in pages}
    objects = public_objects()
    assert len(objects) >= 40
    missing = [f"{module}.{name}" for module, name in objects if name not in documented]
    assert not missing, missing
    # Re-exported objects are documented once, in the deepest module.
    assert "t2fmp_sklearn.cluster.GKClustering" in pages
    assert "t2fmp_sklearn.GKClustering" not in pages


@pytest.mark.slow
def test_docs_build_fails_on_a_warning(tmp_path):
    source = tmp_path / "source"
    source.mkdir()
    (source / "conf.py").write_text(  # the value the build command overrides
        'def setup(app):\n    app.add_config_value("plot_gallery", "True", "html")\n'
    )
    (source / "index.rst").write_text("Title\n=====\n\nText.\n")
    assert build_docs(source, tmp_path / "clean").returncode == 0
    (source / "index.rst").write_text("Title\n=====\n\nSee :doc:`missing`.\n")
    result = build_docs(source, tmp_path / "broken")
    assert result.returncode != 0
    assert "missing" in result.stderr


def test_pages_are_restructured_text():
    # Sphinx reads .rst only: a Markdown page would silently drop out of the docs.
    markdown = [
        p.relative_to(DOCS)
        for p in DOCS.rglob("*.md")
        if not set(p.relative_to(DOCS).parts) & set(GENERATED)
    ]
    assert not markdown


def test_build_needs_no_network():
    # intersphinx downloads its inventories during the build.
    conf = (DOCS / "conf.py").read_text(encoding="utf-8")
    extensions = re.search(r"^extensions = \[(.*?)\]", conf, flags=re.M | re.S)
    assert extensions and "sphinx_gallery.gen_gallery" in extensions[1]
    assert "intersphinx" not in extensions[1]


# ---------------------------------------------------------------------------
# 2. Example scripts
# ---------------------------------------------------------------------------


def _example_params():
    scripts = sorted((DOCS / "examples").glob("*.py"))
    if not scripts:
        skip = pytest.mark.skip(reason="no docs/examples/*.py script yet")
        return [pytest.param(None, marks=skip)]
    return [pytest.param(path, id=path.name) for path in scripts]


def run_script(script):
    """Run a script as a user would, from the repository root, headless."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, str(script)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.slow
@pytest.mark.parametrize("script", _example_params())
def test_example_script_runs(script):
    result = run_script(script)
    assert result.returncode == 0, (
        f"{script.name} failed:\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}"
    )


@pytest.mark.slow
def test_script_runner_environment_and_failure(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import os, pathlib, t2fmp_sklearn\n"
        "print(pathlib.Path.cwd(), os.environ['MPLBACKEND'])\n"
    )
    result = run_script(probe)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(ROOT), "Agg"]
    probe.write_text("raise SystemExit('broken example')\n")
    assert run_script(probe).returncode != 0


# ---------------------------------------------------------------------------
# 3. Equations page
# ---------------------------------------------------------------------------


def table_rows(text):
    """The cells' text of every row of every table of a reStructuredText text
    (roles that plain docutils does not know are kept as their source)."""
    settings = {"report_level": 5, "halt_level": 5, "warning_stream": False}
    doctree = publish_doctree(text, settings_overrides=settings)
    for message in list(doctree.findall(nodes.system_message)):
        message.parent.remove(message)
    return [
        [entry.astext().strip() for entry in row.findall(nodes.entry)]
        for row in doctree.findall(nodes.row)
    ]


def _equation_cells():
    """First cell of every table row of docs/equations.rst."""
    rows = table_rows((DOCS / "equations.rst").read_text(encoding="utf-8"))
    for row in rows:
        assert len(row) == 3, f"row without Equation | What | Code: {row}"
    return [row[0] for row in rows]


@pytest.mark.parametrize("number", range(1, N_EQUATIONS + 1))
def test_every_equation_has_a_row(number):
    assert f"({number})" in _equation_cells()


def test_table_rows_reads_list_tables():
    text = (
        ".. list-table::\n   :header-rows: 1\n\n"
        "   * - Equation\n     - What\n     - Code\n"
        "   * - \\(1)\n     - a rule\n     - :class:`Model <pkg.Model>`\n"
    )
    rows = table_rows(text)
    assert [row[0] for row in rows] == ["Equation", "(1)"]
    assert all(len(row) == 3 for row in rows)


#: Subpackages and shared modules, the first part of a code path in the pages.
_CODE_ROOTS = {name for _, name, _ in pkgutil.iter_modules(t2fmp_sklearn.__path__)} - {
    "_cli",
    "__main__",
}
_LITERAL = re.compile(r"``(?:t2fmp_sklearn\.)?([A-Za-z_]\w*(?:\.\w+)+)``")


def code_paths(text):
    """The dotted code paths (``fuzzy._stack.ModelStack``) quoted in a page."""
    paths = {match.group(1) for match in _LITERAL.finditer(text)}
    return sorted(
        path
        for path in paths
        if path.split(".")[0] in _CODE_ROOTS and path.rsplit(".", 1)[1] != "py"
    )


def resolves(path):
    """Whether a dotted path under the package names a module or an attribute."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        name = "t2fmp_sklearn." + ".".join(parts[:cut])
        try:
            obj = importlib.import_module(name)
        except ImportError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(obj, attribute):
                return False
            obj = getattr(obj, attribute)
        return True
    return False


_PAGES = sorted(
    page
    for page in DOCS.rglob("*.rst")
    if not set(page.relative_to(DOCS).parts) & set(GENERATED)
)


@pytest.mark.parametrize("page", _PAGES, ids=lambda p: p.relative_to(DOCS).as_posix())
def test_code_paths_in_pages_exist(page):
    text = page.read_text(encoding="utf-8")
    missing = [path for path in code_paths(text) if not resolves(path)]
    assert not missing, f"{page.name} names code that does not exist: {missing}"


def test_code_path_check_finds_a_moved_function():
    text = (
        "``fuzzy._stack.ModelStack``, ``cluster._fuzzy_math.block_memberships`` "
        "and the file ``_lazy.py``"
    )
    assert code_paths(text) == [
        "cluster._fuzzy_math.block_memberships",
        "fuzzy._stack.ModelStack",
    ]
    assert resolves("fuzzy._stack.ModelStack")
    assert not resolves("cluster._fuzzy_math.block_memberships")


# ---------------------------------------------------------------------------
# 4. Runnable code blocks of the pages
# ---------------------------------------------------------------------------

_DIRECTIVE = re.compile(r"^(?P<indent> *)\.\. code-block:: *(?P<language>\S*)\s*$")
_OPTION = re.compile(r"^ +:(?P<name>[\w-]+):(?P<value>.*)$")


def _is_run(options):
    return "run" in options.get("class", "").split()


def runnable_blocks(text):
    """The code blocks of a reStructuredText text marked to run: a
    ``.. code-block:: python`` directive with the option ``:class: run``.

    Returns
    -------
    blocks : list of (int, str)
        Line number of the first line of code and the code of every block, in
        order.
    """
    lines = text.splitlines()
    blocks, number = [], 0
    while number < len(lines):
        directive = _DIRECTIVE.match(lines[number])
        number += 1
        if not directive:
            continue
        options = {}
        while number < len(lines) and _OPTION.match(lines[number]):
            option = _OPTION.match(lines[number])
            options[option["name"]] = option["value"].strip()
            number += 1
        indent = len(directive["indent"])
        body = []
        while number < len(lines) and (
            not lines[number].strip()
            or len(lines[number]) - len(lines[number].lstrip()) > indent
        ):
            body.append(lines[number])
            number += 1
        if not _is_run(options):
            continue
        if directive["language"] != "python":
            raise ValueError(
                f"line {number}: only python blocks can run, not "
                f"{directive['language']!r}"
            )
        first = next((i for i, line in enumerate(body) if line.strip()), None)
        if first is None:
            raise ValueError(f"empty runnable block before line {number + 1}")
        start = number - len(body) + first + 1  # 1-based line of the first code
        while not body[-1].strip():
            body.pop()
        blocks.append((start, textwrap.dedent("\n".join(body[first:])) + "\n"))
    return blocks


def run_page_blocks(path):
    """Execute the runnable blocks of a page, in order, in one namespace; a
    traceback names the page and its line numbers."""
    namespace = {"__name__": "__main__"}
    for start, code in runnable_blocks(path.read_text(encoding="utf-8")):
        padded = "\n" * (start - 1) + code  # line numbers of the page
        exec(compile(padded, str(path), "exec"), namespace)


def _page_params():
    pages = sorted([*DOCS.glob("*.rst"), *(DOCS / "user_guide").glob("*.rst")])
    runnable = [p for p in pages if runnable_blocks(p.read_text(encoding="utf-8"))]
    if not runnable:
        skip = pytest.mark.skip(reason="no runnable code block in docs")
        return [pytest.param(None, marks=skip)]
    return [pytest.param(path, id=str(path.relative_to(DOCS))) for path in runnable]


@pytest.mark.parametrize("page", _page_params())
def test_page_code_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # pages may write files
    monkeypatch.setenv("MPLBACKEND", "Agg")
    run_page_blocks(page)


def test_block_runner_shares_namespace_and_fails_loudly(tmp_path):
    page = tmp_path / "page.rst"
    page.write_text(
        "Text.\n\n.. code-block:: python\n   :class: run\n\n   x = 2\n\n"
        ".. code-block:: python\n\n   raise SystemExit\n\n"
        "- item\n\n  .. code-block:: python\n     :caption: nested\n"
        "     :class: example run\n\n     if x == 2:\n\n         y = x * 3\n"
        "     assert y == 6\n\nAfter.\n"
    )
    blocks = runnable_blocks(page.read_text())
    assert [start for start, _ in blocks] == [6, 18]
    assert blocks[1][1] == "if x == 2:\n\n    y = x * 3\nassert y == 6\n"
    run_page_blocks(page)
    page.write_text(
        "Text.\n\n.. code-block:: python\n   :class: run\n\n   x = 1\n"
        "   assert x == 2, 'wrong'\n"
    )
    with pytest.raises(AssertionError, match="wrong") as failure:
        run_page_blocks(page)
    frame = failure.traceback[-1]
    assert (Path(str(frame.path)), frame.lineno + 1) == (page, 7)
    with pytest.raises(ValueError, match="only python"):
        runnable_blocks(".. code-block:: bash\n   :class: run\n\n   ls\n")
    with pytest.raises(ValueError, match="empty"):
        runnable_blocks(".. code-block:: python\n   :class: run\n\nText.\n")


# ---------------------------------------------------------------------------
# 5. Command lines of the README
# ---------------------------------------------------------------------------

_PROGRAMS = {"python", "python3", "pip", "pytest", "t2fmp", "ruff"}
_ENV_ASSIGNMENT = re.compile(r"^[A-Z_][A-Z0-9_]*=\S*$")


def readme_commands(text):
    """The commands of a Markdown text: shell blocks, and inline code that starts
    with a program name or a ``.venv/bin/`` path, split at ``&&``."""
    shell = re.findall(r"^```(?:bash|sh|console)\n(.*?)^```", text, flags=re.M | re.S)
    lines = [line for block in shell for line in block.splitlines()]
    lines += [
        span
        for span in re.findall(r"`([^`\n]+)`", text)
        if span.split()[0] in _PROGRAMS or span.startswith(".venv/bin/")
    ]
    commands = []
    for line in lines:
        for part in line.split("&&"):
            words = [w for w in part.split() if not _ENV_ASSIGNMENT.match(w)]
            if words:
                commands.append(words)
    return commands


def test_readme_commands_run_without_an_activated_environment():
    commands = readme_commands((ROOT / "README.md").read_text(encoding="utf-8"))
    assert len(commands) >= 8
    for words in commands:
        creates_venv = words[:3] == ["python3", "-m", "venv"]
        assert creates_venv or words[0].startswith(".venv/bin/"), " ".join(words)


def test_readme_command_finder():
    text = (
        "Run `python -m x demo` or `--flag`.\n\n```bash\n"
        "python3 -m venv .venv && A=1 .venv/bin/python b.py\n```\n"
    )
    assert readme_commands(text) == [
        ["python3", "-m", "venv", ".venv"],
        [".venv/bin/python", "b.py"],
        ["python", "-m", "x", "demo"],
    ]
