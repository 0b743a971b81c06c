"""The Dask snippet of the deployment guide runs when saved as a script."""

import ast
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import t2fmp_sklearn

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "user_guide" / "deployment.rst"


def section_code_blocks(text, heading):
    """The ``.. code-block:: python`` bodies of the section under ``heading``
    (up to the next heading, a line underlined by ``-``, ``=`` or ``~``)."""
    section = text.split(f"\n{heading}\n", 1)[1]
    following = re.search(r"\n[^\n]+\n[-=~]{3,}\n", section)
    section = section[: following.start()] if following else section
    blocks = re.findall(
        r"^\.\. code-block:: python\n((?:[ \t]*\n|   [^\n]*\n)+)", section, flags=re.M
    )
    return [textwrap.dedent(block).strip() + "\n" for block in blocks]


def _is_main_guard(node):
    """Whether ``node`` is ``if __name__ == "__main__":``."""
    test = getattr(node, "test", None)
    return (
        isinstance(node, ast.If)
        and isinstance(test, ast.Compare)
        and isinstance(test.left, ast.Name)
        and test.left.id == "__name__"
        and [getattr(c, "value", None) for c in test.comparators] == ["__main__"]
    )


def runs_on_import(code):
    """The top-level statements that run when the script is imported (anything
    but imports, definitions and the ``__main__`` guard)."""
    return [
        ast.unparse(node).splitlines()[0]
        for node in ast.parse(code).body
        if not isinstance(node, ast.Import | ast.ImportFrom | ast.FunctionDef)
        and not _is_main_guard(node)
    ]


@pytest.fixture(scope="module")
def dask_snippet():
    text = GUIDE.read_text(encoding="utf-8")
    blocks = section_code_blocks(text, "Scaling out with Dask")
    assert len(blocks) == 1
    return blocks[0]


def test_dask_snippet_starts_the_cluster_behind_the_main_guard(dask_snippet):
    assert "LocalCluster(" in dask_snippet
    assert runs_on_import(dask_snippet) == []
    assert any(_is_main_guard(node) for node in ast.parse(dask_snippet).body)


def test_import_check_finds_an_unguarded_cluster():
    unguarded = "import os\n\n\ndef f():\n    pass\n\n\ncluster = LocalCluster()\n"
    assert runs_on_import(unguarded) == ["cluster = LocalCluster()"]
    guarded = "if __name__ == '__main__':\n    cluster = LocalCluster()\n"
    assert runs_on_import(guarded) == []
    assert runs_on_import("if __name__ == 'x':\n    f()\n") == ["if __name__ == 'x':"]


@pytest.mark.slow
def test_dask_snippet_runs_as_a_script(dask_snippet, tmp_path):
    pytest.importorskip("distributed")
    script = tmp_path / "search_dask.py"
    script.write_text(dask_snippet, encoding="utf-8")
    root = str(Path(t2fmp_sklearn.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": root}
    result = subprocess.run(
        [sys.executable, str(script)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    assert "n_clusters" in result.stdout
