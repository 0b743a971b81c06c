"""The demo section on re-timed demonstrations reports what it claims."""

import pytest

from t2fmp_sklearn.demo._alignment import FIGURE_PANELS, alignment_section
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


class _Drawing(DemoContext):
    """A context that keeps the figure a section draws instead of saving it."""

    def figure(self, name, draw):
        matplotlib = pytest.importorskip("matplotlib")
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        self.figures = {**getattr(self, "figures", {}), name: draw(plt)}


def test_the_figure_compares_gmr_and_t2fmp_under_the_same_alignment():
    context = _Drawing(letter="G", seed=0)
    _, table, _ = alignment_section(context)
    figure = context.figures["alignment"]
    assert len(figure.axes) == len(FIGURE_PANELS) == 2
    drawn = []
    for ax in figure.axes:
        labels = {line.get_label() for line in ax.get_lines()} & set(table.index)
        gmr = [label for label in labels if label.startswith("GMR")]
        fuzzy = [label for label in labels if label.startswith("T2FMP")]
        assert len(gmr) == len(fuzzy) == 1, labels
        # Both on raw time stamps, or both aligned: never one of each.
        assert ("raw time" in gmr[0]) == ("raw time" in fuzzy[0])
        for label in labels:  # the panel quotes the table's shape errors
            assert f"{table.loc[label, 'shape error']:.2f}" in ax.get_title()
        drawn.append((gmr[0], fuzzy[0]))
    assert drawn == list(FIGURE_PANELS.values())
    figure.canvas.draw()  # the panels render (equal aspect on each)
    import matplotlib.pyplot as plt

    plt.close(figure)
