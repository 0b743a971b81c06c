"""One name per measure across the demo's and the benchmarks' tables."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Names a measure had beside its own, by the name kept.
RETIRED = {
    "velocity ratio": ["v-step ratio", "velocity / acceleration ratio"],
    "acceleration ratio": ["a-step ratio"],
    "largest velocity step": ["largest v-step"],
}


def retired_names(text):
    """The retired names that occur in ``text``."""
    return [
        old
        for olds in RETIRED.values()
        for old in olds
        if re.search(re.escape(old), text, flags=re.I)
    ]


def _sources():
    files = [
        *sorted((ROOT / "t2fmp_sklearn" / "demo").glob("*.py")),
        *sorted((ROOT / "benchmarks").glob("*.py")),
    ]
    return [pytest.param(path, id=str(path.relative_to(ROOT))) for path in files]


@pytest.mark.parametrize("path", _sources())
def test_tables_name_the_refinement_test_one_way(path):
    assert retired_names(path.read_text(encoding="utf-8")) == []


def test_demo_names_the_rms_acceleration_one_way():
    for path in (ROOT / "t2fmp_sklearn" / "demo").glob("*.py"):
        assert '"RMS acc"' not in path.read_text(encoding="utf-8"), path.name


def test_retired_names_are_found():
    assert retired_names('"v-step ratio": 4.0, "A-step ratio"') == [
        "v-step ratio",
        "a-step ratio",
    ]
    assert retired_names('"velocity ratio": 4.0') == []
