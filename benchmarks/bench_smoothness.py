"""Smoothness as a robot executes it: velocity and acceleration, not only St.

The paper's St (mean squared position step) cannot see a velocity jump. This
benchmark reproduces hand-drawn shapes (the PbDlib 2Dletters when the shared data
folder holds them, else the embedded letter generator) with every method at the
same component count and measures, on a time grid over the demonstrated range:

- the refinement ratios: the largest velocity and acceleration steps between
  neighbouring samples on 2 000 and on 8 000 points of the same range; they shrink
  about 4x for a C² trajectory and stay near 1 at a velocity (or acceleration)
  jump;
- the RMS acceleration and RMS jerk (on the 8 000 points), beside Et and St.

Methods: the T2FMP defaults; its type-1 variant; the paper-exact identification
(``fuzzy.PAPER_PARAMETERS``); two ablations of the defaults (the printed clip of
Eq. (9), and no softening of Eq. (15)); GMR and KMP. Targets (8 components):
refinement ratios >= 2.5, RMS acceleration <= 1.2x and RMS jerk <= 2x GMR's, Et <=
GMR's.
"""

import warnings

import pandas as pd
from _harness import ResultsWriter, progress, run_main
from _letters import (
    METHODS,
    METHODS_NOTE,
    available_sources,
    load_letter,
    threads_note,
)
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.metrics import refinement_test, smoothness, trajectory_error

#: Shapes: the letters of the paper's experiments and others with loops and corners.
SHAPES = ["A", "G", "S", "E", "B", "F", "Q", "P", "R", "T", "C", "W"]
QUICK_SHAPES = ["G"]

#: Method name -> factory (n_components, seed) -> estimator.
SMOOTHNESS_METHODS = {
    "T2FMP": METHODS["T2FMP"],
    "Type-1": METHODS["Type-1"],
    "T2FMP (paper-exact)": METHODS["T2FMP (paper-exact)"],
    "T2FMP, printed clip of Eq. (9)": lambda n, seed: Type2FuzzyRegressor(
        n, interval="clip", random_state=seed
    ),
    "T2FMP, no softening": lambda n, seed: Type2FuzzyRegressor(
        n, softening=0.0, random_state=seed
    ),
    "GMR": METHODS["GMR"],
    "KMP": METHODS["KMP"],
    "ProMP": METHODS["ProMP"],
    "DMP": METHODS["DMP"],
}

#: Points of the coarse grid of the refinement test (the fine one has 4x more).
GRID = 2000


def measure(model, demos):
    """Et, St, refinement ratios, RMS acceleration and jerk of one fitted model."""
    query = demos.query()
    trajectory = model.predict(query)
    refined = refinement_test(model.predict, query.min(), query.max(), n_points=GRID)
    return {
        "Et": trajectory_error(demos.y, trajectory, groups=demos.groups),
        "St": smoothness(trajectory),
        "velocity ratio": refined.velocity_ratio,
        "acceleration ratio": refined.acceleration_ratio,
        "RMS acc": refined.acceleration,
        "RMS jerk": refined.jerk,
        "largest velocity step": refined.velocity_step,
    }


def shape_table(demos, n_components, seeds):
    """One row per method: the mean over the seeds, and the ratios to GMR."""
    rows = {}
    for name, factory in SMOOTHNESS_METHODS.items():
        per_seed = []
        for seed in seeds:
            model = factory(n_components, seed)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                model.fit(demos.X, demos.y, groups=demos.groups)
            per_seed.append(measure(model, demos))
        rows[name] = pd.DataFrame(per_seed).mean()
    table = pd.DataFrame(rows).T
    for quantity in ("Et", "RMS acc", "RMS jerk"):
        table[f"{quantity}/GMR"] = table[quantity] / table.loc["GMR", quantity]
    table.index.name = "method"
    return table


def summary(tables):
    """Per method and component count: worst and median ratios over the shapes."""
    frame = pd.concat(tables, names=["shape", "components", "method"])
    grouped = frame.groupby(level=["components", "method"], sort=False)
    result = pd.DataFrame(
        {
            "min velocity ratio": grouped["velocity ratio"].min(),
            "min acceleration ratio": grouped["acceleration ratio"].min(),
            "median acc/GMR": grouped["RMS acc/GMR"].median(),
            "max acc/GMR": grouped["RMS acc/GMR"].max(),
            "median jerk/GMR": grouped["RMS jerk/GMR"].median(),
            "max jerk/GMR": grouped["RMS jerk/GMR"].max(),
            "median Et/GMR": grouped["Et/GMR"].median(),
            "max Et/GMR": grouped["Et/GMR"].max(),
        }
    )
    result["targets met"] = (
        (result["min velocity ratio"] >= 2.5)
        & (result["min acceleration ratio"] >= 2.5)
        & (result["max acc/GMR"] <= 1.2)
        & (result["max jerk/GMR"] <= 2.0)
        & (result["max Et/GMR"] <= 1.0)
    )
    return result


def main(args):
    n_seeds = 1 if args.quick else 3
    seeds = [args.seed + i for i in range(n_seeds)]
    shapes = QUICK_SHAPES if args.quick else SHAPES
    source = available_sources(shapes)[0]
    components = (8,) if args.quick else (8, 16)
    tables, sources = {}, {}
    cases = [(shape, k) for shape in shapes for k in components]
    for shape, n_components in progress(cases, "shapes"):
        demos = load_letter(shape, 12, source=source, seed=args.seed)
        sources[shape] = demos.source
        tables[(shape, n_components)] = shape_table(demos, n_components, seeds)
    writer = ResultsWriter.from_args(
        args,
        "bench_smoothness",
        "Smoothness of the reproduction: refinement test, RMS acceleration and jerk",
        notes=(
            f"Data: {source} letters ({', '.join(shapes)}), 12 demonstrations each "
            f"(fewer where the file has fewer); {n_seeds} seed(s) "
            f"({seeds[0]}..{seeds[-1]}), the mean over the seeds. Refinement: the "
            f"largest velocity and acceleration steps on {GRID} and {4 * GRID} "
            "evenly spaced inputs over the demonstrated time range; `velocity "
            "ratio` and `acceleration ratio` are coarse over fine (about 4 for a C² "
            "trajectory, near 1 at a jump). `RMS acc`, `RMS jerk`, `largest velocity "
            "step` on the fine grid, by finite differences, in position units per "
            "s², s³ and s. Ratios to GMR of the same shape and component count. "
            "Targets at 8 components: ratios >= 2.5, RMS acceleration <= 1.2x and "
            "jerk <= 2x GMR's, Et <= GMR's.\n\n"
            "Ablations: `T2FMP, printed clip of Eq. (9)` is the default with "
            "interval='clip'; `T2FMP, no softening` the default with softening=0 "
            "(the memberships of Eq. (15) as printed).\n\n"
            f"{METHODS_NOTE}\n\n{threads_note()}"
        ),
    )
    writer.add_table(
        summary(tables),
        heading="Summary over the shapes",
        notes="Worst (min or max) and median over the shapes of each row's ratios.",
    )
    for (shape, n_components), table in tables.items():
        writer.add_table(
            table, heading=f"{shape} ({sources[shape]}), {n_components} components"
        )
    writer.write()


if __name__ == "__main__":
    run_main(main)
