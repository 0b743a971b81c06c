"""The demo section on re-timed demonstrations reports what it claims."""

from t2fmp_sklearn.demo._alignment import alignment_section
from t2fmp_sklearn.demo._context import DemoContext
from t2fmp_sklearn.demo._runner import SECTIONS


def test_the_alignment_section_runs_in_the_demo_and_shows_the_blur_undone():
    assert alignment_section in SECTIONS
    title, table, notes = alignment_section(DemoContext(letter="G", seed=0))
    assert "aligned in time" in title
    ratio = table["shape error"] / table.loc["GMR, synchronised", "shape error"]
    assert ratio["T2FMP, time_alignment='dtw'"] <= 1.3
    assert ratio["GMR, aligned"] <= 1.3
    assert table.loc["T2FMP, time_alignment='dtw'", "shape / GMR raw"] <= 0.25
    assert (table["acceleration ratio"] > 3.0).all()
