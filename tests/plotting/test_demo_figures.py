"""The demo's figures, drawn through the displays: units on every axis, legends
for the demonstrations and via-points off the data, Γ = 1 in the 3-D scene."""

from dataclasses import dataclass, field

import matplotlib
import matplotlib.pyplot as plt
import pytest

from t2fmp_sklearn.demo import (
    DemoContext,
    fmpec_3d_section,
    modulation_section,
    reproduction_section,
)
from t2fmp_sklearn.demo._orientation import orientation_section


@pytest.fixture(autouse=True)
def _headless():
    """Draw with Agg, and close every figure a test opened."""
    matplotlib.use("Agg")
    yield
    plt.close("all")


@dataclass
class KeepFigures(DemoContext):
    """A context that keeps the figures instead of writing them."""

    figures: dict = field(default_factory=dict)

    def figure(self, name, draw):
        self.figures[name] = draw(plt)


def _axes_with_data(fig):
    return [ax for ax in fig.axes if ax.get_lines() or ax.collections]


def _legend_labels(fig):
    return {
        t.get_text()
        for ax in fig.axes
        if ax.get_legend()
        for t in ax.get_legend().get_texts()
    }


def _check_axes(fig):
    fig.canvas.draw()
    for ax in _axes_with_data(fig):
        labels = [ax.get_xlabel(), ax.get_ylabel()]
        if getattr(ax, "name", "") == "3d":
            labels.append(ax.get_zlabel())
        for label in labels:
            if label:  # shared x axes label the bottom axes only
                assert "[" in label and "ξ" not in label, label
        legend = ax.get_legend()
        if legend is not None:
            assert legend.get_window_extent().x0 >= ax.get_window_extent().x1


@pytest.fixture(scope="module")
def context():
    return KeepFigures()


def test_reproduction_figure(context):
    reproduction_section(context)
    fig = context.figures["reproduction"]
    _check_axes(fig)
    assert {"demonstrations (12)", "±1.96σ band", "T2FMP", "GMR"} <= _legend_labels(fig)


def test_modulation_figure(context):
    modulation_section(context)
    fig = context.figures["modulation"]
    _check_axes(fig)
    assert {"learnt", "modulated", "via-points", "via-point times"} <= (
        _legend_labels(fig)
    )


def test_orientation_figure_labels_the_via_poses(context):
    orientation_section(context)
    fig = context.figures["orientation_frames"]
    _check_axes(fig)
    assert {"via-poses (positions)", "tool x axis", "tool y axis"} <= (
        _legend_labels(fig)
    )


def test_3d_scene_draws_the_boundary(context):
    fmpec_3d_section(context)
    fig = context.figures["fmpec_3d"]
    _check_axes(fig)
    assert any(label.startswith("Γ = 1 (boundary)") for label in _legend_labels(fig))
    for ax in fig.axes:
        contours = [c for c in ax.collections if type(c).__name__.startswith("Quad")]
        assert contours, "each panel draws Γ = 1 on slices"
