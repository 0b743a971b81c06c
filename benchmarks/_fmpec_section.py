"""The FMPEC section of ``bench_environment.py``: collision avoidance (Fig. 13).

FMPEC (Experiment VI of the paper) on 2-D and 3-D scenes: demonstrations of a bent
line across convex, non-convex and noisy obstacles, the letter G with an obstacle
on its far part, the demo's letter across a noisy C and across a rabbit-like
surface, and the real bunny scan. For each scene, the default (minimal)
regulation and the paper's Step C, with and without Step D on the letters:
whether the path is certified free, its certified min Γ, the clearance to the
clean cloud, how far the clearly free part moved, the length ratio and the
self-crossings against the learnt path, the refinement test, the RMS acceleration
and jerk, the iterations and the time. Written to ``bench_environment_fmpec.md``
and ``.csv`` (and a figure of every scene, ``bench_environment_fmpec.png``).
"""

import time
import warnings
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, shared_data_dir, time_callable

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import (
    LETTERS,
    load_point_cloud,
    make_letter_demos,
    make_point_cloud,
)
from t2fmp_sklearn.demo import DemoContext
from t2fmp_sklearn.demo._fmpec import _letter_scene as demo_scene
from t2fmp_sklearn.environment import (
    FMPEC,
    FREE_MARGIN,
    EnvironmentClassifier,
    regulation_report,
)
from t2fmp_sklearn.environment._path_metrics import plane_frame

ENVIRONMENT = {"n_clusters": 20, "gain": 2.0}  # the paper's N_E and λ
FMPEC_RULES = 8  # rules per output model of the T2FMP
FMPEC_DEMOS, FMPEC_POINTS = 5, 300  # the paper's trajectories have 300 points
FMPEC_TARGET = 0.25  # seconds, FMPEC on a 300-point 3-D trajectory
PAPER_FMPEC = (0.424, 0.680)  # the paper's FMPEC times (Experiment IX), seconds

#: The two regulations of Step C: FMPEC parameters.
REGULATIONS = {"minimal (default)": {}, "paper's Step C": {"regulation": "paper"}}

#: The variants behind FMPEC's defaults: (label, FMPEC parameters).
FMPEC_VARIANTS = (
    ("paper's Step C, dominant rules only", {"membership_threshold": 1.0}),
    ("paper's Step C, global consequents", {"consequent": "global"}),
    ("minimal, origin = start", {"regulation": "minimal", "origin": None}),
    ("paper's Step C, origin = start", {"origin": None}),
)


# ---------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------


def _bent_demos(dim, start, end, bend, lift, seed):
    """Noisy demonstrations of a bent line from ``start`` to ``end``."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, FMPEC_POINTS)
    start, end = np.asarray(start, float)[:dim], np.asarray(end, float)[:dim]
    demos = []
    for _ in range(FMPEC_DEMOS):
        path = start + np.outer(t, end - start)
        path[:, 1] += bend * np.sin(np.pi * t)
        if dim == 3:
            path[:, 2] += lift * np.sin(np.pi * t)
        path += 0.03 * rng.standard_normal(dim) + 0.005 * rng.standard_normal(
            path.shape
        )
        demos.append(path)
    X = np.tile(t, FMPEC_DEMOS)[:, None]
    return X, np.concatenate(demos), np.repeat(np.arange(FMPEC_DEMOS), FMPEC_POINTS)


def _scaled_cloud(shape, scale, centre, outliers, seed, n_points=3000):
    """(cloud, clean cloud) of a synthetic shape, scaled and moved."""
    cloud, inliers = make_point_cloud(
        shape,
        n_points,
        outlier_fraction=outliers,
        random_state=seed,
        return_inlier_mask=True,
    )
    cloud = centre + scale * cloud
    return cloud, cloud[inliers]


def _letter_scene(dim, shape, outliers, seed):
    """The letter G (unit size; 3-D: in a tilted plane) and an obstacle on the
    far part of the default T2FMP's path, as in Fig. 13."""
    X, y, groups = make_letter_demos(
        "G", n_demos=FMPEC_DEMOS, n_points=FMPEC_POINTS, random_state=seed
    )
    y = y / 10.0
    if dim == 3:
        y = y @ np.array([[1.0, 0.0], [0.0, np.cos(0.6)], [0.0, np.sin(0.6)]]).T
    t2fmp = Type2FuzzyRegressor(FMPEC_RULES, random_state=seed)
    trajectory = t2fmp.fit(X, y, groups=groups).predict(X[groups == 0])
    far = trajectory[np.argmax(np.linalg.norm(trajectory - trajectory[0], axis=1))]
    size = 0.15 if shape in ("disk", "sphere") else 0.25
    return X, y, groups, *_scaled_cloud(shape, size, far, outliers, seed, 2000)


# name: (dim, start, end, bend, lift, shape, scale, outliers, origin)
# fmt: off
CROSSING = {
    "disk (2-D, convex)":
        (2, (-2, -0.3), (2, 0.3), 0.2, 0, "disk", 0.6, 0, (0, 1.6)),
    "c (2-D, non-convex)": (2, (-2, -0.3), (2, 0.1), 0.2, 0, "c", 0.7, 0, (0, 1.6)),
    "c, 10 % outliers": (2, (-2, -0.3), (2, 0.1), 0.2, 0, "c", 0.7, 0.1, (0, 1.6)),
    "sphere (3-D, convex)":
        (3, (-2, -0.3, 0), (2, 0.3, 0), 0.2, 0.1, "sphere", 0.6, 0, (0, 1.5, 0.5)),
    "box (3-D, convex)":
        (3, (-2, -0.3, 0), (2, 0.3, 0), 0.2, 0.1, "box", 0.5, 0, (0, 1.5, 1.0)),
    "cup (3-D, non-convex)":
        (3, (-2, -0.3, 0), (2, 0.3, 0), 0.2, 0.1, "cup", 0.6, 0, (0, 0, 2.0)),
    "torus (3-D, non-convex)":
        (3, (-2, 0.3, 0), (2, 0.5, 0), 0.1, 0, "torus", 0.7, 0, (0, -1.5, 0.8)),
    "torus, 10 % outliers":
        (3, (-2, 0.3, 0), (2, 0.5, 0), 0.1, 0, "torus", 0.7, 0.1, (0, -1.5, 0.8)),
}
# fmt: on

LETTER_SCENES = (
    ("letter G, disk obstacle (2-D)", 2, "disk", 0.0),
    ("letter G, c obstacle, 10 % outliers (2-D)", 2, "c", 0.1),
    ("letter G, sphere obstacle (3-D)", 3, "sphere", 0.0),
)

#: The scenes of ``t2fmp demo``: (name, dimension, shape, outlier fraction).
DEMO_SCENES = (
    ("demo: letter G across a C, 10 % outliers (2-D)", 2, "c", 0.1),
    ("demo: letter G across a rabbit-like surface (3-D)", 3, "bunny_like", 0.0),
)


def fmpec_scenes(args):
    """Scenes ``(name, X, y, groups, cloud, clean, origin, step_d)``; data note."""
    seed = args.seed
    scenes = []
    names = ("disk (2-D, convex)", "sphere (3-D, convex)") if args.quick else CROSSING
    for name in names:
        dim, start, end, bend, lift, shape, scale, outliers, origin = CROSSING[name]
        X, y, groups = _bent_demos(dim, start, end, bend, lift, seed)
        cloud, clean = _scaled_cloud(shape, scale, 0.0, outliers, seed)
        scenes.append(
            (name, X, y, groups, cloud, clean, np.array(origin, float), False)
        )
    for name, dim, shape, outliers in (
        LETTER_SCENES[:1] if args.quick else LETTER_SCENES
    ):
        scenes.append((name, *_letter_scene(dim, shape, outliers, seed), None, True))
    if not args.quick:
        context = DemoContext(letter="G", seed=seed)
        for name, dim, shape, outliers in DEMO_SCENES:
            scenes.append(
                (name, *demo_scene(context, dim, shape, outliers), None, True)
            )
    folder = shared_data_dir()
    bunny = None if folder is None else folder / "pointclouds-probreg" / "bunny-x.txt"
    if bunny is not None and bunny.is_file() and not args.quick:
        scan = load_point_cloud(bunny)
        X, y, groups = _bent_demos(3, (-3, 0, 0), (3, 0.3, 0.2), 0.2, 0.2, seed)
        origin = np.array([0, 0, 3.0])
        scenes.append(
            ("bunny-x scan (3-D, real)", X, y, groups, scan, scan, origin, False)
        )
        note = (
            "The real scan (`pointclouds-probreg/bunny-x.txt` of the shared data "
            "folder) is read where it lies, not copied."
        )
    else:
        note = "Real bunny scan not used (quick run, or shared data absent)."
    return scenes, note


# ---------------------------------------------------------------------------
# Fits and rows
# ---------------------------------------------------------------------------


def _environment(cloud, seed):
    env = EnvironmentClassifier(ENVIRONMENT["n_clusters"], gain=ENVIRONMENT["gain"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return env.set_params(random_state=seed).fit(cloud)


def _fmpec_fit(X, y, groups, env, origin, **params):
    """A fitted FMPEC with the benchmark's T2FMP and a fitted environment."""
    fmpec = FMPEC(
        Type2FuzzyRegressor(FMPEC_RULES, random_state=0),
        env,
        origin=origin,
        evaluation_inputs=FMPEC_POINTS,
        **params,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # non-convergence is reported in the table
        return fmpec.fit(X, y, groups=groups)


def smoothness_columns(report, reference):
    """The refinement ratios and the RMS acceleration and jerk of a regulated path
    (a :func:`regulation_report`), and the latter two against the learnt path's."""
    return {
        "velocity ratio": report["velocity ratio"],
        "acceleration ratio": report["acceleration ratio"],
        "RMS acceleration": report["RMS acceleration"],
        "RMS acceleration / learnt": (
            report["RMS acceleration"] / reference["RMS acceleration"]
        ),
        "RMS jerk": report["RMS jerk"],
        "RMS jerk / learnt": report["RMS jerk"] / reference["RMS jerk"],
    }


def _row(fmpec, clean, learnt, reference):
    """Columns of one fitted FMPEC, against the user's learnt T2FMP."""
    report = regulation_report(fmpec, clean, learnt=learnt)
    return {
        "iterations": fmpec.n_iter_,
        "converged (certified)": fmpec.converged_,
        "certified min Γ": fmpec.min_score_,
        "clearance": report["clearance"],
        "clearance (learnt)": reference["clearance"],
        "free part moved / W [%]": 100.0 * report["free part moved / W"],
        "max change / W [%]": 100.0 * report["max change / W"],
        "length ratio": report["length ratio"],
        "self-crossings (learnt → regulated)": (
            f"{reference['self-crossings']} → {report['self-crossings']}"
        ),
        "more self-crossings": report["self-crossings"] > reference["self-crossings"],
        **smoothness_columns(report, reference),
        "scale ω": fmpec.scale_,
    }


def _scene_rows(scene, args, repeat):
    """Rows of one scene (every regulation and Step D) and its paths for the
    figure."""
    name, X, y, groups, cloud, clean, origin, step_d = scene
    env = _environment(cloud, args.seed)
    tc = time_callable(
        lambda: Type2FuzzyRegressor(FMPEC_RULES, random_state=0).fit(
            X, y, groups=groups
        ),
        repeat=repeat,
    )
    rows, paths, learnt, reference = [], {}, None, None
    for label, params in REGULATIONS.items():
        for keep_shape in (False, True) if step_d else (False,):
            fit = partial(
                _fmpec_fit, X, y, groups, env, origin, keep_shape=keep_shape, **params
            )
            timing = time_callable(fit, repeat=repeat, min_time=0.0)
            fmpec = fit()
            if learnt is None:  # the user's T2FMP: the reference of every row
                learnt = fmpec.original_estimator_
                reference = regulation_report(fmpec, clean, learnt, learnt)
                paths["learnt T2FMP"] = fmpec.original_trajectory_
            rows.append(
                {
                    "scene": name,
                    "regulation": label,
                    "Step D": keep_shape,
                    "N_P": len(cloud),
                    "T FMPEC [s]": timing.median,
                    "Tc T2FMP [s]": tc.median,
                    "T / Tc": timing.median / tc.median,
                    "certified min Γ (learnt)": reference["certified min Γ"],
                    **_row(fmpec, clean, learnt, reference),
                }
            )
            if not keep_shape:
                paths[label] = fmpec.trajectory_
    return rows, (name, cloud, paths)


# ---------------------------------------------------------------------------
# Tables and the figure
# ---------------------------------------------------------------------------


def _summary(table):
    """Per regulation and Step D: the targets over all scenes."""
    grouped = table.groupby(["regulation", "Step D"], sort=False)
    return pd.DataFrame(
        {
            "scenes": grouped.size(),
            "converged (certified)": grouped["converged (certified)"].sum(),
            "worst certified min Γ": grouped["certified min Γ"].min(),
            "max free part moved / W [%]": grouped["free part moved / W [%]"].max(),
            "max length ratio": grouped["length ratio"].max(),
            "scenes with more self-crossings": grouped["more self-crossings"].sum(),
            "min velocity ratio": grouped["velocity ratio"].min(),
            "min acceleration ratio": grouped["acceleration ratio"].min(),
            "median RMS acceleration / learnt": grouped[
                "RMS acceleration / learnt"
            ].median(),
            "median RMS jerk / learnt": grouped["RMS jerk / learnt"].median(),
            "median iterations": grouped["iterations"].median(),
            "median T [s]": grouped["T FMPEC [s]"].median(),
        }
    )


def _variant_rows(scenes, args):
    """One fit per scene and variant (without Step D)."""
    rows = []
    for name, X, y, groups, cloud, clean, origin, _ in progress(scenes, "variants"):
        env = _environment(cloud, args.seed)
        learnt = None
        for label, params in FMPEC_VARIANTS:
            params = {"regulation": "paper", **params}
            start = time.perf_counter()
            fmpec = _fmpec_fit(
                X,
                y,
                groups,
                env,
                params.pop("origin", origin),
                **params,
            )
            elapsed = time.perf_counter() - start
            if learnt is None:  # the user's T2FMP, as the default regulation keeps it
                learnt = Type2FuzzyRegressor(FMPEC_RULES, random_state=0)
                learnt.fit(X, y, groups=groups)
                reference = regulation_report(fmpec, clean, learnt, learnt)
            row = _row(fmpec, clean, learnt, reference)
            rows.append({"variant": label, "scene": name, "T [s]": elapsed, **row})
    return pd.DataFrame(rows)


def _letter_sweep(args):
    """FMPEC on every letter crossing a noisy C: both regulations, Step D."""
    rows = []
    for letter in progress(LETTERS, "letters"):
        X, y, groups = make_letter_demos(
            letter, n_demos=FMPEC_DEMOS, n_points=FMPEC_POINTS, random_state=args.seed
        )
        y = y / 10.0
        t2fmp = Type2FuzzyRegressor(FMPEC_RULES, random_state=0)
        path = t2fmp.fit(X, y, groups=groups).predict(X[groups == 0])
        reach = np.minimum(
            np.linalg.norm(path - path[0], axis=1),
            np.linalg.norm(path - path[-1], axis=1),
        )
        cloud, clean = _scaled_cloud("c", 0.25, path[np.argmax(reach)], 0.1, 0, 2000)
        env = _environment(cloud, args.seed)
        learnt = reference = None
        for label, params in REGULATIONS.items():
            for keep_shape in (False, True):
                start = time.perf_counter()
                fmpec = _fmpec_fit(
                    X, y, groups, env, None, keep_shape=keep_shape, **params
                )
                elapsed = time.perf_counter() - start
                if learnt is None:
                    learnt = fmpec.original_estimator_
                    reference = regulation_report(fmpec, clean, learnt, learnt)
                rows.append(
                    {
                        "letter": letter,
                        "regulation": label,
                        "Step D": keep_shape,
                        "T FMPEC [s]": elapsed,
                        "certified min Γ (learnt)": reference["certified min Γ"],
                        **_row(fmpec, clean, learnt, reference),
                    }
                )
    table = pd.DataFrame(rows)
    collided = table["certified min Γ (learnt)"] < 1.0
    summary = _summary(table[collided].rename(columns={"letter": "scene"}))
    failed = table[collided & ~table["converged (certified)"]]
    summary["not converged"] = [
        " ".join(
            failed[(failed["regulation"] == r) & (failed["Step D"] == d)]["letter"]
        )
        or "-"
        for r, d in summary.index
    ]
    summary.insert(1, "letters colliding", int(collided.sum() / 4))
    return summary


def plot_scenes(path, scenes, dpi=90):
    """One panel per scene: the cloud, the learnt and the regulated paths.

    3-D scenes are drawn in the plane of the learnt path's two principal axes.

    Returns
    -------
    path : pathlib.Path or None
        The file written, or None without matplotlib.
    """
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return None
    n_cols = 4
    n_rows = int(np.ceil(len(scenes) / n_cols))
    fig = Figure(figsize=(4.2 * n_cols, 3.6 * n_rows), layout="constrained")
    axes = fig.subplots(n_rows, n_cols, squeeze=False).ravel()
    styles = {
        "learnt T2FMP": {"color": "0.3", "ls": "--", "lw": 1.2},
        "minimal (default)": {"color": "tab:orange", "lw": 1.8},
        "paper's Step C": {"color": "tab:purple", "lw": 1.2},
    }
    for ax, (name, cloud, paths) in zip(axes, scenes, strict=False):
        frame = plane_frame(paths["learnt T2FMP"])
        shown = cloud[:: max(1, cloud.shape[0] // 2000)] @ frame.T
        ax.scatter(*shown.T, s=0.5, c="c", label="point cloud")
        for label, trajectory in paths.items():
            ax.plot(*(trajectory @ frame.T).T, label=label, **styles[label])
        ax.plot(*(paths["learnt T2FMP"][0] @ frame.T), "go", ms=5, label="start")
        projected = " (principal plane)" if cloud.shape[1] == 3 else ""
        ax.set_title(name + projected, fontsize=8)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
        ax.legend(fontsize=6, loc="best")
    for ax in axes[len(scenes) :]:
        ax.set_visible(False)
    fig.suptitle("FMPEC: learnt and regulated paths (300 evaluation inputs)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


NOTES = f"""\
T2FMP: `Type2FuzzyRegressor({FMPEC_RULES})` (its defaults: global consequents,
proportional intervals, softening 3) on {FMPEC_DEMOS} noisy demonstrations of
{FMPEC_POINTS} points; FMPEC with its defaults (ψ = 5 % of the trajectory's width W,
max_iter 20), the origin p_o given per scene (the start for the letters),
{FMPEC_POINTS} evaluation inputs; environment
`EnvironmentClassifier({ENVIRONMENT["n_clusters"]}, gain={ENVIRONMENT["gain"]})`
fitted beforehand. Two regulations: the minimal change of the learnt T2FMP (the
default) and the paper's Step C (re-identification on the demonstrations, on a clone
with the printed memberships and local consequents). Every measure is against the
user's learnt T2FMP (the default fit), sampled on 2001 inputs: `certified min Γ`
is FMPEC's certificate along the whole path (≥ 1: free, between evaluation inputs
too), `clearance` the smallest distance to the clean cloud (kd-tree) of a path free
by Γ and minus its penetration depth into Γ < 1 otherwise (`signed_clearance`,
negative for a colliding path), `free part moved` the largest deviation where the
learnt path is at least {FREE_MARGIN:g} W from the clean cloud, `length ratio` and
`self-crossings` (in the plane of the learnt path) against the learnt path,
`velocity ratio` and `acceleration ratio` the refinement test (1000 and 4000 points:
about 4 for a C² trajectory, about 1 with velocity jumps), RMS acceleration and jerk
on the fine grid. `T FMPEC` is
`FMPEC.fit` end to end (T2FMP identification included), median of the repeats after
a warm-up; `Tc` the T2FMP identification alone. One BLAS/OpenMP thread (`--threads`)."""


def fmpec_section(args, writer=None):
    """FMPEC on 2-D and 3-D scenes; written to ``bench_environment_fmpec``."""
    writer = ResultsWriter.from_args(
        args,
        "bench_environment_fmpec",
        "FMPEC: collision avoidance of 300-point trajectories (Experiment VI, Fig. 13)",
        notes=NOTES,
    )
    repeat = 1 if args.quick else 3
    scenes, data_note = fmpec_scenes(args)
    start = time.perf_counter()  # the first fit of the process sets cvxpy up
    name, X, y, groups, cloud, _, origin, _ = scenes[0]
    _fmpec_fit(X, y, groups, _environment(cloud, args.seed), origin, regulation="paper")
    first_fit = time.perf_counter() - start
    rows, figures = [], []
    for scene in progress(scenes, "fmpec"):
        scene_rows, figure = _scene_rows(scene, args, repeat)
        rows += scene_rows
        figures.append(figure)
    table = pd.DataFrame(rows)
    writer.add_table(
        _summary(table),
        heading="Summary: the targets over all scenes",
        notes=(
            "Targets of the default: converged (certified) everywhere, the free part "
            f"moved by at most 2 % of W, velocity and acceleration ratios about 4 "
            "(C²), length at most 1.5 times the learnt one, no more self-crossings. "
            f"{data_note} The first FMPEC fit of the process took {first_fit:.3f} s "
            "(imports, cvxpy's one-time set-up for the paper's Step C)."
        ),
        float_format="{:.3g}",
    )
    writer.add_table(
        table.set_index(["scene", "regulation", "Step D"]),
        heading="Per scene",
        float_format="{:.3g}",
    )
    three_d = table[[("3-D" in n) for n in table["scene"]]]
    writer.add_table(
        three_d.set_index(["scene", "regulation", "Step D"])[
            ["T FMPEC [s]", "converged (certified)"]
        ].assign(
            **{
                "T / target": three_d["T FMPEC [s]"].to_numpy() / FMPEC_TARGET,
                "T / paper (0.424 s)": three_d["T FMPEC [s]"].to_numpy()
                / PAPER_FMPEC[0],
            }
        ),
        heading="Speed on 3-D scenes against the target",
        notes=(
            f"Target: ≤ {FMPEC_TARGET} s end to end on a 300-point 3-D trajectory. The "
            f"paper reports {PAPER_FMPEC[0]}-{PAPER_FMPEC[1]} s (MATLAB, Intel "
            "i7-7700HQ, Experiment IX): a ratio across machines, for orientation only."
        ),
        float_format="{:.3g}",
    )
    if not args.quick:
        variants = _variant_rows(scenes, args)
        writer.add_table(
            _summary(
                variants.rename(columns={"T [s]": "T FMPEC [s]"}).assign(
                    regulation=variants["variant"], **{"Step D": False}
                )
            ),
            heading="Variants behind the defaults (without Step D)",
            notes=(
                "One fit per scene, max_iter 20. `dominant rules only`: the paper's "
                "Step C regulates only the rules L_r,ab of greatest membership on "
                "the colliding segment, as printed (the default adds those whose "
                "membership reaches 0.1 there); `global consequents`: the paper's "
                "Step C with the T2FMP's default estimation, all rules refitted "
                "together; `origin = start`: p_o left at its default."
            ),
            float_format="{:.3g}",
        )
        writer.add_table(
            _letter_sweep(args),
            heading="Every letter, a C with 10 % outliers across it",
            notes=(
                "The letter (unit size) of `make_letter_demos`, 5 demonstrations of "
                f"{FMPEC_POINTS} points; a thick C of a quarter of the letter's size "
                "(2000 points, 10 % outliers) centred on the point of the default "
                "T2FMP's path farthest from both ends; origin and anchor: the start. "
                "Letters whose learnt path is certified free are left out. One fit "
                "per letter and mode."
            ),
            float_format="{:.3g}",
        )
    plot_scenes(Path(args.output_dir) / "bench_environment_fmpec.png", figures)
    writer.write()
