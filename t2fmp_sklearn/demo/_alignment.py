"""Demonstration section: re-timed demonstrations, raw time stamps vs alignment."""

import importlib.util

import numpy as np
import pandas as pd

from ..alignment import DTW_LIBRARY, align_demonstrations
from ..baselines import GMRRegressor
from ..datasets import make_letter_demos, make_retimed_demos
from ..fuzzy import Type2FuzzyRegressor
from ..metrics import demonstration_mean, refinement_test, shape_error
from ..plotting import TrajectoryDisplay
from ._context import POSITION_UNIT

#: Demonstrations learnt, and held out for the mean path the shapes are scored on.
_N_TRAIN, _N_HELD_OUT = 8, 4

#: The panels of the figure: GMR and the T2FMP under the same handling of time,
#: rows of the table.
FIGURE_PANELS = {
    "raw time": ("GMR, raw time", "T2FMP, raw time"),
    "aligned by DTW": ("GMR, aligned", "T2FMP, time_alignment='dtw'"),
}


def _fits(context, X, y, groups):
    """The fitted models and the time range each runs on, by row of the table."""
    seed = context.seed
    Xs, ys, _ = make_letter_demos(context.letter, _N_TRAIN, random_state=seed)
    aligned = align_demonstrations(X, y, groups)
    axis = aligned.X[aligned.groups == aligned.reference]
    return {
        "GMR, synchronised": (GMRRegressor(8, random_state=seed).fit(Xs, ys), Xs),
        "GMR, raw time": (GMRRegressor(8, random_state=seed).fit(X, y), X),
        "GMR, aligned": (
            GMRRegressor(8, random_state=seed).fit(aligned.X, aligned.y),
            axis,
        ),
        "T2FMP, raw time": (
            Type2FuzzyRegressor(8, random_state=seed).fit(X, y, groups=groups),
            X,
        ),
        "T2FMP, time_alignment='dtw'": (
            Type2FuzzyRegressor(8, time_alignment="dtw", random_state=seed).fit(
                X, y, groups=groups
            ),
            axis,
        ),
    }


def alignment_section(context):
    """Letter demonstrations of different lengths and speeds, learnt three ways."""
    title = "Demonstrations of different lengths and speeds, aligned in time"
    if importlib.util.find_spec(DTW_LIBRARY) is None:
        note = f"Skipped: needs {DTW_LIBRARY} (pip install t2fmp-sklearn[alignment])."
        return title, pd.DataFrame(), note
    n_demos = _N_TRAIN + _N_HELD_OUT
    X, y, groups = make_retimed_demos(
        context.letter, n_demos, random_state=context.seed
    )
    _, y_sync, g_sync = make_letter_demos(
        context.letter, n_demos, random_state=context.seed
    )
    held = g_sync >= _N_TRAIN
    mean_path = demonstration_mean(y_sync[held], g_sync[held])
    train = groups < _N_TRAIN
    rows, paths, grids = {}, {}, {}
    for name, (model, inputs) in _fits(
        context, X[train], y[train], groups[train]
    ).items():
        start, stop = float(inputs.min()), float(inputs.max())
        grids[name] = np.linspace(start, stop, 400)[:, None]
        paths[name] = model.predict(grids[name])
        refined = refinement_test(model.predict, start, stop, n_points=1000)
        rows[name] = {
            "duration [s]": stop - start,
            "shape error": shape_error(paths[name], mean_path),
            "acceleration ratio": refined.acceleration_ratio,
            "RMS acceleration": refined.acceleration,
            "RMS jerk": refined.jerk,
        }
    table = pd.DataFrame(rows).T
    table["shape / GMR raw"] = (
        table["shape error"] / table.loc["GMR, raw time", "shape error"]
    )
    table.index.name = "fit"
    lengths = np.bincount(groups[train])
    notes = (
        f"Letter {context.letter}: {_N_TRAIN} demonstrations of {lengths.min()} to "
        f"{lengths.max()} samples at 100 Hz, each at its own varying speed "
        "(make_retimed_demos). Shape error: symmetric mean nearest distance to the "
        f"mean path of {_N_HELD_OUT} held-out demonstrations; acceleration ratio: "
        "the refinement test (how much the largest acceleration step shrinks from "
        "1 000 to 4 000 time steps, about 4 for a C² trajectory). On raw time "
        "stamps the models average different points of the stroke; aligned by DTW "
        "(smooth monotone warps) they learn the shape as the synchronised fit does."
    )

    def draw(plt):
        fig, axes = plt.subplots(1, 2, figsize=(14, 6), layout="constrained")
        demonstrations = [(X[groups == h], y[groups == h]) for h in range(_N_TRAIN)]
        for ax, (panel, names) in zip(axes, FIGURE_PANELS.items(), strict=True):
            for k, name in enumerate(names):
                TrajectoryDisplay(
                    inputs=grids[name],
                    trajectory=paths[name],
                    demonstrations=demonstrations if k == 0 else None,
                    output_unit=POSITION_UNIT,
                    estimator_name=name,
                ).plot(ax, line_kwargs={"color": f"C{k}"})
            shapes = ", ".join(
                f"{name.split(',')[0]} {table.loc[name, 'shape error']:.2f}"
                for name in names
            )
            ax.set_title(f"Re-timed demonstrations, {panel}: shape error {shapes}")
        return fig

    context.figure("alignment", draw)
    return title, table, notes
