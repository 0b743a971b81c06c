"""The demo prints tables and notes that fit in 100 columns."""

import io

import numpy as np
import pandas as pd
import pytest

from t2fmp_sklearn.demo import DemoContext
from t2fmp_sklearn.demo._runner import WIDTH, format_notes, format_table, run_demo


@pytest.fixture
def wide_table():
    """Fourteen columns of long names, as the FMPEC tables have."""
    rng = np.random.default_rng(0)
    columns = [f"measure number {k} [unit]" for k in range(14)]
    rows = ["original T2FMP", "FMPEC", "FMPEC + Step D", "FMPEC, paper's Step C"]
    table = pd.DataFrame(
        rng.uniform(-1e4, 1e4, (len(rows), len(columns))), index=rows, columns=columns
    )
    table.index.name = "trajectory"
    return table


def test_a_wide_table_is_split_into_blocks_of_at_most_the_width(wide_table):
    text = format_table(wide_table)
    lines = text.splitlines()
    assert max(map(len, lines)) <= WIDTH
    assert len(lines) > len(wide_table) + 2  # continued in blocks
    for name in [*wide_table.columns, *wide_table.index]:
        assert name in text
    assert max(map(len, format_table(wide_table, width=60).splitlines())) <= 60


def test_notes_are_wrapped_with_every_word_kept():
    notes = " ".join(f"word{k} (Eq. {k})," for k in range(120)) + " end."
    assert len(notes) > 5 * WIDTH
    text = format_notes(notes)
    assert max(map(len, text.splitlines())) <= WIDTH
    assert text.split() == notes.split()
    assert format_notes("short note.") == "short note."


def test_run_demo_prints_within_the_width(wide_table):
    def section(context):
        return "A wide section", wide_table, "A note. " * 80

    stream = io.StringIO()
    results = run_demo(DemoContext(), sections=[section], stream=stream)
    printed = stream.getvalue()
    assert max(map(len, printed.splitlines())) <= WIDTH
    assert "== A wide section ==" in printed
    assert results[0][1] is wide_table
