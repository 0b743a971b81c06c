"""Tests that keep the documentation true to the code.

1. ``docs/api.md`` is what ``docs/_build_api.py`` generates from the docstrings.
2. Every ``docs/examples/*.py`` script runs.
3. Every numbered equation of the paper has a row in ``docs/equations.md``.
4. The ```` ```python run ```` code blocks of the Markdown pages run.
5. The README's command lines run as written, without an activated environment.
"""

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
N_EQUATIONS = 39
_FENCE_OPEN = re.compile(r"^```\s*python\b(?P<info>.*)$")


def _load_builder():
    spec = importlib.util.spec_from_file_location("_build_api", DOCS / "_build_api.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def builder():
    return _load_builder()


# ---------------------------------------------------------------------------
# 1. API reference
# ---------------------------------------------------------------------------


def test_api_reference_is_up_to_date(builder):
    assert builder.main(["--check"]) == 0, (
        "docs/api.md is out of date: run `python docs/_build_api.py`"
    )


def test_api_check_detects_a_stale_file(builder, tmp_path):
    target = tmp_path / "api.md"
    assert builder.main(["--check", "--output", str(target)]) == 1  # missing
    assert builder.main(["--output", str(target)]) == 0
    assert builder.main(["--check", "--output", str(target)]) == 0
    target.write_text(target.read_text() + "edited by hand\n")
    assert builder.main(["--check", "--output", str(target)]) == 1


def test_api_reference_documents_every_public_object(builder):
    # A re-exported object is documented once, under the deepest module.
    headings = re.findall(r"^### `(.+)`$", builder.build_api(), flags=re.M)
    documented = {heading.rsplit(".", 1)[-1] for heading in headings}
    assert len(headings) == len(set(headings))
    for module in builder._import_modules():
        for name, _ in builder._public_objects(module):
            assert name in documented, f"{module.__name__}.{name}"


SAMPLE_DOC = """Summarise in one line.

Longer text with ``code`` and :func:`~sklearn.metrics.get_scorer`.

Parameters
----------
X : array-like of shape (n_samples, n_features)
    The data.

    A second paragraph.
**kwargs : dict
    Passed on.

Returns
-------
ndarray of shape (n_samples,)
    Labels.

See Also
--------
other_function : Does the other thing.

Examples
--------
Some prose.

>>> 1 + 1
2
"""


def test_own_parser_splits_numpydoc_sections(builder):
    sections = builder.parse_docstring(SAMPLE_DOC)
    assert [title for title, _ in sections] == [
        None, "Parameters", "Returns", "See Also", "Examples",
    ]
    entries = builder._entries(sections[1][1])
    assert [head for head, _ in entries] == [
        "X : array-like of shape (n_samples, n_features)", "**kwargs : dict",
    ]
    assert entries[0][1] == ["The data.", "", "A second paragraph."]


def test_rendered_docstring_is_markdown(builder):
    text = "\n".join(builder.render_docstring(builder.parse_docstring(SAMPLE_DOC)))
    assert "Longer text with `code` and `get_scorer`." in text
    assert "**Parameters**" in text
    assert "- **X** : array-like of shape (n_samples, n_features)" in text
    assert "  A second paragraph." in text
    assert r"- **\*\*kwargs** : dict" in text
    assert "- **other_function** : Does the other thing." in text
    assert "Some prose.\n\n```python\n>>> 1 + 1\n2\n```" in text


def test_signatures_hide_object_addresses(builder):
    def func(a, key=lambda: None, *, b=2):
        """Doc."""

    signature = builder._signature(func, "func")
    assert " at 0x" not in signature
    assert signature.startswith("func(a, key=<function ") and signature.endswith(
        ", *, b=2)"
    )


def test_class_lists_public_methods_without_estimator_machinery(builder):
    from sklearn.base import BaseEstimator, RegressorMixin

    class Model(RegressorMixin, BaseEstimator):
        """A model."""

        def __init__(self, size=1):
            self.size = size

        def fit(self, X, y=None):
            """Fit the model."""
            return self

        def predict(self, X, *, return_std=False):
            """Predict with the model."""

        def _private(self):
            """Not listed."""

    Model.__module__ = "t2fmp_sklearn._model"
    parse = builder.parse_docstring
    lines = builder._render_object("t2fmp_sklearn.Model", Model, parse)
    text = "\n".join(lines)
    assert "class Model(size=1)" in text
    methods = [line for line in lines if line.startswith("- `")]
    assert methods == [
        "- `fit(X, y=None)`: Fit the model.",
        "- `predict(X, *, return_std=False)`: Predict with the model.",
        "- `score(X, y, sample_weight=None)`: from `sklearn`'s `RegressorMixin`",
    ]


def test_own_parser_agrees_with_numpydoc(builder):
    pytest.importorskip("numpydoc")
    text_own = builder.build_api(use_numpydoc=False)
    text_numpydoc = builder.build_api(use_numpydoc=True)
    assert text_own == text_numpydoc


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
        [sys.executable, str(script)], cwd=ROOT, env=env,
        capture_output=True, text=True, timeout=120,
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


def _equation_cells():
    """First cell of every table row of docs/equations.md."""
    cells = []
    for line in (DOCS / "equations.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("|") and not re.match(r"^\|\s*-+", line):
            columns = [c.strip() for c in line.strip().strip("|").split("|")]
            assert len(columns) == 3, f"row without Equation | What | Code: {line}"
            cells.append(columns[0])
    return cells


@pytest.mark.parametrize("number", range(1, N_EQUATIONS + 1))
def test_every_equation_has_a_row(number):
    assert f"({number})" in _equation_cells()


# ---------------------------------------------------------------------------
# 4. Runnable code blocks of the Markdown pages
# ---------------------------------------------------------------------------


def python_run_blocks(text):
    """The ```` ```python run ```` blocks of a Markdown text.

    Returns
    -------
    blocks : list of (int, str)
        Line number of the opening fence and code of every block, in order.
    """
    blocks, code, start = [], None, 0
    for number, line in enumerate(text.splitlines(), start=1):
        opening = _FENCE_OPEN.match(line)
        if code is None and opening and "run" in opening["info"].split():
            code, start = [], number
        elif code is not None and line.strip() == "```":
            blocks.append((start, "\n".join(code) + "\n"))
            code = None
        elif code is not None:
            code.append(line)
    if code is not None:
        raise ValueError(f"unclosed ```python run block opened at line {start}")
    return blocks


def run_markdown_blocks(path):
    """Execute the runnable blocks of a Markdown file, in order, in one namespace."""
    namespace = {"__name__": "__main__"}
    for start, code in python_run_blocks(path.read_text(encoding="utf-8")):
        exec(compile(code, f"{path.name}, block at line {start}", "exec"), namespace)


def _page_params():
    pages = sorted([*DOCS.glob("*.md"), *(DOCS / "user_guide").glob("*.md")])
    runnable = [p for p in pages if python_run_blocks(p.read_text(encoding="utf-8"))]
    if not runnable:
        skip = pytest.mark.skip(reason="no ```python run block in docs")
        return [pytest.param(None, marks=skip)]
    return [pytest.param(path, id=str(path.relative_to(DOCS))) for path in runnable]


@pytest.mark.parametrize("page", _page_params())
def test_markdown_code_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # pages may write files
    monkeypatch.setenv("MPLBACKEND", "Agg")
    run_markdown_blocks(page)


def test_block_runner_shares_namespace_and_fails_loudly(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(
        "```python run\nx = 2\n```\n\n```python\nraise SystemExit\n```\n\n"
        "```python run\nassert x == 2\ny = x * 3\n```\n"
    )
    assert [start for start, _ in python_run_blocks(page.read_text())] == [1, 9]
    run_markdown_blocks(page)
    page.write_text("```python run\nassert 1 == 2, 'wrong'\n```\n")
    with pytest.raises(AssertionError, match="wrong"):
        run_markdown_blocks(page)
    with pytest.raises(ValueError, match="unclosed"):
        python_run_blocks("```python run\nx = 1\n")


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

