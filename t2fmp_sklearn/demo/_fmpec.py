"""Sections of ``t2fmp demo`` on collision avoidance (FMPEC, Experiment VI of [1]).

Each section is a function ``section(context) -> (title, table, notes)`` as in
:mod:`t2fmp_sklearn.demo`: it fits on embedded data (the demo letter, an obstacle
cloud placed across it), regulates the trajectory with the minimal regulation
(with and without Step D) and with the paper's Step C, and draws a figure like
Fig. 13 of [1] through ``context.figure``: an environment display per trajectory,
the cloud with its boundary ``Γ = 1`` (on slices in 3-D) and the trajectory, its
segments that collide or are not certified free marked.

References
----------
.. [1] D. Sun, Q. Liao, A. Loutfi, "Type-2 Fuzzy Model-based Movement Primitives for
   Imitation Learning", IEEE Transactions on Robotics.
"""

import warnings

import numpy as np
import pandas as pd

from ..datasets import make_letter_demos, make_point_cloud
from ..environment import FMPEC, FREE_MARGIN, EnvironmentClassifier, regulation_report
from ..fuzzy import Type2FuzzyRegressor
from ..plotting import EnvironmentDisplay
from ._context import POSITION_UNIT, timed

#: Rows of the section tables: FMPEC parameters and the colour of the trajectory.
_VARIANTS = {
    "original T2FMP": (None, "k"),
    "FMPEC": ({}, "tab:orange"),
    "FMPEC + Step D": ({"keep_shape": True}, "tab:red"),
    "FMPEC, paper's Step C": ({"regulation": "paper"}, "tab:purple"),
}

#: Columns of the tables, in order (the report of ``regulation_report``).
_COLUMNS = [
    "certified min Γ",
    "converged",
    "clearance",
    "free part moved / W",
    "max change / W",
    "length ratio",
    "self-crossings",
    "velocity ratio",
    "acceleration ratio",
    "RMS acceleration",
    "RMS jerk",
    "iterations",
    "time [ms]",
    "scale ω",
]


def _letter_scene(context, dim, shape, outliers):
    """Demonstrations of the demo letter (unit size) and an obstacle across it.

    The obstacle (a ``shape`` cloud a quarter of the letter's size) is centred on
    the point of the T2FMP reproduction farthest from both ends. In 3-D the letter
    is drawn in a plane tilted by 0.6 rad about the x axis.

    Returns
    -------
    X, y, groups : ndarray
        Inputs (time), positions and demonstration labels.
    cloud, clean : ndarray of shape (n_points, dim)
        The cloud (with its outliers) and its shape points.
    """
    X, y, groups = make_letter_demos(
        context.letter, n_demos=5, n_points=300, random_state=context.seed
    )
    y = y / 10.0
    if dim == 3:
        y = y @ np.array([[1.0, 0.0], [0.0, np.cos(0.6)], [0.0, np.sin(0.6)]]).T
    t2fmp = Type2FuzzyRegressor(8, random_state=context.seed)
    path = t2fmp.fit(X, y, groups=groups).predict(X[groups == 0])
    reach = np.minimum(
        np.linalg.norm(path - path[0], axis=1), np.linalg.norm(path - path[-1], axis=1)
    )
    cloud, inliers = make_point_cloud(
        shape,
        2000,
        outlier_fraction=outliers,
        random_state=context.seed,
        return_inlier_mask=True,
    )
    cloud = path[np.argmax(reach)] + 0.25 * cloud
    return X, y, groups, cloud, cloud[inliers]


def _regulate(context, X, y, groups, cloud, clean):
    """The environment, the original and the regulated trajectories, a table.

    Returns
    -------
    env : EnvironmentClassifier
    paths : dict
        Row name -> (trajectory at the evaluation inputs, segment scores).
    table : pandas.DataFrame
        The measures of :func:`~t2fmp_sklearn.environment.regulation_report` per row.
    messages : list of str
        Convergence warnings raised.
    """
    env, fit_time = timed(
        lambda: EnvironmentClassifier(20, random_state=context.seed).fit(cloud)
    )
    rows, paths, messages, learnt = {}, {}, [], None
    for name, (params, _) in _VARIANTS.items():
        if params is None:
            continue
        fmpec = FMPEC(Type2FuzzyRegressor(8, random_state=context.seed), env, **params)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _, elapsed = timed(lambda fmpec=fmpec: fmpec.fit(X, y, groups=groups))
        messages += [f"{name}: {w.message}" for w in caught]
        if learnt is None:  # the user's T2FMP: the reference of every row
            learnt = fmpec.original_estimator_
            report = regulation_report(fmpec, clean, learnt, learnt)
            rows["original T2FMP"] = report
            paths["original T2FMP"] = (
                fmpec.original_trajectory_,
                report["segment scores"],
            )
        report = regulation_report(fmpec, clean, learnt=learnt)
        rows[name] = {
            **report,
            "converged": fmpec.converged_,
            "iterations": fmpec.n_iter_,
            "time [ms]": 1e3 * elapsed,
            "scale ω": fmpec.scale_,
        }
        paths[name] = (fmpec.trajectory_, fmpec.segment_scores_)
    table = pd.DataFrame(rows).T.reindex(columns=_COLUMNS)
    table.index.name = "trajectory"
    table.attrs["environment time"] = fit_time
    return env, paths, table, messages


def _notes(context, table, messages, what):
    """The notes line of a section."""
    failed = f" Warnings: {' | '.join(messages)}" if messages else ""
    return (
        f"Letter {context.letter} (5 demonstrations x 300 points, T2FMP of 8 rules, "
        f"its defaults) crossing {what}; environment of 20 clusters, gain 2 "
        f"(fitted in {1e3 * table.attrs['environment time']:.0f} ms); origin and "
        "anchor: the start. Certified min Γ >= 1: the whole path is free, between "
        "the evaluation inputs too; clearance: smallest distance to the shape's "
        "points of a path free by Γ, and for a colliding path (Γ < 1 somewhere) "
        "minus its penetration depth, the largest distance from a colliding point "
        "to the free area (signed_clearance); W: the learnt path's width; free "
        "part: the learnt path at least "
        f"{FREE_MARGIN:g} W from the shape (deviations and lengths against the "
        "user's T2FMP, also for the paper's Step C, which identifies another); "
        "velocity ratio and acceleration ratio: the refinement test (about 4 for a "
        "C² trajectory). Step D keeps the shape (a copy scaled by ω about the start)."
        f"{failed}"
    )


def _scenes(plt, env, cloud, paths, table, projection=None):
    """The four trajectories over the cloud, on a 2 x 2 grid of environment
    displays (the boundary Γ = 1 evaluated once, for the first)."""
    fig, axes = plt.subplots(
        2,
        2,
        figsize=(13, 10),
        layout="constrained",
        subplot_kw={"projection": projection},
    )
    learnt, learnt_scores = paths["original T2FMP"]
    first = EnvironmentDisplay.from_estimator(
        env,
        cloud,
        path=learnt,
        segment_scores=learnt_scores,
        certified=True,
        name="original T2FMP",
        ax=axes.flat[0],
        output_unit=POSITION_UNIT,
        path_kwargs={"color": _VARIANTS["original T2FMP"][1]},
    )
    variants = list(_VARIANTS.items())
    for ax, (name, (_, colour)) in zip(axes.flat[1:], variants[1:], strict=True):
        path, segment_scores = paths[name]
        EnvironmentDisplay(
            cloud=cloud,
            grid=first.grid,
            gamma=first.gamma,
            path=path,
            segment_scores=segment_scores,
            certified=True,
            reference_path=learnt,
            output_unit=POSITION_UNIT,
            estimator_name=name,
        ).plot(ax, path_kwargs={"color": colour})
    for ax, (name, _) in zip(axes.flat, variants, strict=True):
        certified = table.loc[name, "certified min Γ"]
        ax.set_title(f"{name}: certified min Γ = {certified:.2f}", fontsize=10)
    return fig, axes


def fmpec_2d_section(context):
    """FMPEC around a non-convex 2-D cloud with 10 % outliers (Fig. 13 a-b)."""
    X, y, groups, cloud, clean = _letter_scene(context, 2, "c", 0.1)
    env, paths, table, messages = _regulate(context, X, y, groups, cloud, clean)

    def draw(plt):
        return _scenes(plt, env, cloud, paths, table)[0]

    notes = _notes(context, table, messages, "a thick C with 10 % outliers")
    return _section(context, ("fmpec_2d", draw), table, notes, _TITLE_2D)


_TITLE_2D = "FMPEC: collision avoidance in 2-D (non-convex, noisy)"
_TITLE_3D = "FMPEC: collision avoidance in 3-D (surface cloud)"


def _section(context, figure, table, notes, title):
    """Draw the section's figure; its ``(title, table, notes)``."""
    context.figure(*figure)
    return title, table, notes


def fmpec_3d_section(context):
    """FMPEC around a 3-D surface cloud (a rabbit of ellipsoids, Fig. 13 c-d)."""
    X, y, groups, cloud, clean = _letter_scene(context, 3, "bunny_like", 0.0)
    env, paths, table, messages = _regulate(context, X, y, groups, cloud, clean)

    def draw(plt):
        fig, axes = _scenes(plt, env, cloud, paths, table, projection="3d")
        for ax in axes.flat:
            ax.view_init(elev=35, azim=-60)
        return fig

    notes = _notes(context, table, messages, "a rabbit-like surface (3-D)")
    return _section(context, ("fmpec_3d", draw), table, notes, _TITLE_3D)


#: The FMPEC sections of ``t2fmp demo``, in order.
fmpec_sections = [fmpec_2d_section, fmpec_3d_section]
