"""Demonstrations of different lengths and speeds: raw time stamps vs time alignment.

Data: :func:`t2fmp_sklearn.datasets.make_retimed_demos`, 12 demonstrations of a
letter, each re-timed (140-320 samples at 100 Hz, the speed varying along the
stroke); the first 8 are learnt, the last 4 held out. Each method (GMR, T2FMP,
8 components) is fitted three ways:

- ``synchronised``: on the 8 demonstrations before their re-timing (the floor);
- ``raw time``: on the re-timed demonstrations and their raw time stamps;
- ``aligned``: on the re-timed demonstrations aligned in time (GMR on
  ``align_demonstrations``' output; T2FMP with ``time_alignment="dtw"``);
  GMR also with the DBA barycenter as the reference.

Scores: the shape error of the learnt path (400 points over the fitted time
range) against the mean path of the 4 held-out demonstrations (synchronised):
the symmetric mean nearest distance, blind to timing. Et on the fit's own axis
(the distance to the demonstrations it learnt from, at their inputs), the
refinement ratios, RMS acceleration and jerk of the learnt trajectory, and the
fit time (alignment included). Targets: T2FMP aligned <= 1.3x the synchronised
T2FMP's shape error and <= 0.25x the raw-time GMR's; GMR aligned <= 1.3x the
synchronised GMR's.

Outside ``--quick``, a second table compares the two DTW libraries evaluated
(dtaidistance, the one used; tslearn when installed) on the same series.
"""

import importlib.util
import subprocess
import sys
import time
import warnings

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main, time_callable
from _letters import threads_note
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.alignment import align_demonstrations
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_retimed_demos
from t2fmp_sklearn.metrics import (
    demonstration_mean,
    refinement_test,
    shape_error,
    trajectory_error,
)

LETTERS = ["G", "A", "S", "E", "C", "B"]
QUICK_LETTERS = ["G"]
N_DEMOS, N_TRAIN, N_COMPONENTS = 12, 8, 8

#: Method -> factory(seed); the aligned T2FMP aligns inside fit.
FACTORIES = {
    "GMR": lambda seed, **kw: GMRRegressor(N_COMPONENTS, random_state=seed),
    "T2FMP": lambda seed, **kw: Type2FuzzyRegressor(
        N_COMPONENTS, random_state=seed, **kw
    ),
}


def _case(letter, seed):
    """Training sets (synchronised, re-timed) and the held-out mean path."""
    X, y, groups = make_retimed_demos(letter, N_DEMOS, random_state=seed)
    Xs, ys, gs = make_letter_demos(letter, N_DEMOS, random_state=seed)
    held = gs >= N_TRAIN
    train, train_sync = groups < N_TRAIN, gs < N_TRAIN
    return {
        "synchronised": (Xs[train_sync], ys[train_sync], gs[train_sync]),
        "re-timed": (X[train], y[train], groups[train]),
        "mean path": demonstration_mean(ys[held], gs[held]),
    }


def _fits(case, seed):
    """(method, data, fit) -> (fitted model, training data on its axis, seconds)."""
    retimed = case["re-timed"]
    plans = {
        ("GMR", "synchronised"): (FACTORIES["GMR"](seed), case["synchronised"], None),
        ("GMR", "raw time"): (FACTORIES["GMR"](seed), retimed, None),
        ("GMR", "aligned"): (FACTORIES["GMR"](seed), retimed, "medoid"),
        ("GMR", "aligned (DBA)"): (FACTORIES["GMR"](seed), retimed, "barycenter"),
        ("T2FMP", "synchronised"): (
            FACTORIES["T2FMP"](seed),
            case["synchronised"],
            None,
        ),
        ("T2FMP", "raw time"): (FACTORIES["T2FMP"](seed), retimed, None),
        ("T2FMP", "aligned"): (
            FACTORIES["T2FMP"](seed, time_alignment="dtw"),
            retimed,
            None,
        ),
    }
    fitted = {}
    for key, (model, (X, y, groups), reference) in plans.items():
        start = time.perf_counter()
        if reference is not None:
            X, y, groups, *_ = align_demonstrations(X, y, groups, reference=reference)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            model.fit(X, y, groups=groups)
        seconds = time.perf_counter() - start
        if getattr(model, "alignment_reference_", None) is not None:
            X, y, groups, *_ = align_demonstrations(X, y, groups)
        fitted[key] = (model, (X, y, groups), seconds)
    return fitted


def _scores(model, data, mean_path, seconds):
    X, y, groups = data
    start, stop = float(X[:, 0].min()), float(X[:, 0].max())
    path = model.predict(np.linspace(start, stop, 400)[:, None])
    refined = refinement_test(model.predict, start, stop, n_points=1000)
    return {
        "shape error": shape_error(path, mean_path),
        "Et (own axis)": trajectory_error(y, model.predict(X), groups=groups),
        "velocity ratio": refined.velocity_ratio,
        "acceleration ratio": refined.acceleration_ratio,
        "RMS acc": refined.acceleration,
        "RMS jerk": refined.jerk,
        "fit s": seconds,
    }


def measure(letters, seeds):
    """One row per letter, seed, method and data, with the shape-error ratios."""
    rows = []
    for letter, seed in progress(
        [(letter, s) for letter in letters for s in seeds], "cases"
    ):
        case = _case(letter, seed)
        for (method, data), (model, own, seconds) in _fits(case, seed).items():
            scores = _scores(model, own, case["mean path"], seconds)
            rows.append(
                {
                    "letter": letter,
                    "seed": seed,
                    "method": method,
                    "data": data,
                    **scores,
                }
            )
    frame = pd.DataFrame(rows).set_index(["letter", "seed", "method", "data"])
    shape = frame["shape error"]
    sync = shape.xs("synchronised", level="data")
    raw_gmr = shape.xs(("GMR", "raw time"), level=("method", "data"))
    frame["shape/synchronised"] = (
        shape / sync.reindex(frame.index.droplevel("data")).to_numpy()
    )
    frame["shape/raw GMR"] = (
        shape / raw_gmr.reindex(frame.index.droplevel(["method", "data"])).to_numpy()
    )
    return frame


def summary(frame):
    """Per method and data: median and worst ratios over letters and seeds."""
    grouped = frame.groupby(level=["method", "data"], sort=False)
    table = pd.DataFrame(
        {
            "median shape error": grouped["shape error"].median(),
            "median shape/synchronised": grouped["shape/synchronised"].median(),
            "max shape/synchronised": grouped["shape/synchronised"].max(),
            "median shape/raw GMR": grouped["shape/raw GMR"].median(),
            "max shape/raw GMR": grouped["shape/raw GMR"].max(),
            "median Et (own axis)": grouped["Et (own axis)"].median(),
            "min acceleration ratio": grouped["acceleration ratio"].min(),
            "median RMS acc": grouped["RMS acc"].median(),
            "median RMS jerk": grouped["RMS jerk"].median(),
            "median fit s": grouped["fit s"].median(),
        }
    )
    targets = {
        ("T2FMP", "aligned"): lambda r: (
            (r["median shape/synchronised"] <= 1.3)
            & (r["median shape/raw GMR"] <= 0.25)
        ),
        ("GMR", "aligned"): lambda r: r["median shape/synchronised"] <= 1.3,
    }
    table["target met"] = ""
    for key, met in targets.items():
        table.loc[key, "target met"] = "yes" if bool(met(table.loc[key])) else "no"
    return table


_COLD_START = """
import sys, time, warnings
warnings.filterwarnings("ignore")
import numpy as np
rng = np.random.default_rng(0)
a, b = rng.normal(size=(250, 2)), rng.normal(size=(200, 2))
start = time.perf_counter()
if sys.argv[1] == "tslearn":
    from tslearn.metrics import dtw_path
    dtw_path(a, b)
else:
    from dtaidistance import dtw, dtw_ndim
    dtw.best_path(dtw_ndim.warping_paths_fast(a, b)[1])
print(time.perf_counter() - start)
"""


def _cold_start(library):
    """Seconds to import a library and compute one path in a fresh process."""
    out = subprocess.run(
        [sys.executable, "-c", _COLD_START, library],
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def library_table(seed):
    """dtaidistance vs tslearn on 10 re-timed G demonstrations (standardised)."""
    from dtaidistance import dtw, dtw_barycenter, dtw_ndim
    from tslearn.barycenters import dtw_barycenter_averaging
    from tslearn.metrics import cdist_dtw, dtw_path

    X, y, groups = make_retimed_demos("G", 10, random_state=seed)
    z = (y - y.mean(axis=0)) / y.std(axis=0)
    demos = [np.ascontiguousarray(z[groups == h]) for h in range(10)]
    medoid = int(np.argmin(cdist_dtw(demos).sum(axis=1)))

    def dd_paths():
        return [
            np.array(dtw.best_path(dtw_ndim.warping_paths_fast(demos[0], d)[1]))
            for d in demos
        ]

    def ts_paths():
        return [np.array(dtw_path(demos[0], d)[0]) for d in demos]

    def inertia(average):
        return sum(dtw_path(average, d)[1] ** 2 for d in demos)

    dd_dba = np.asarray(
        dtw_barycenter.dba_loop(demos, c=demos[medoid], max_it=30, thr=1e-5, use_c=True)
    )
    ts_dba = dtw_barycenter_averaging(
        demos, barycenter_size=len(demos[medoid]), init_barycenter=demos[medoid]
    )
    same = all(
        np.array_equal(a, b) for a, b in zip(dd_paths(), ts_paths(), strict=True)
    )
    rows = {
        "dtaidistance": {
            "10 paths ms": time_callable(dd_paths, repeat=5).median * 1e3,
            "distance matrix ms": time_callable(
                lambda: dtw_ndim.distance_matrix_fast(demos, parallel=False), repeat=5
            ).median
            * 1e3,
            "DBA ms": time_callable(
                lambda: dtw_barycenter.dba_loop(
                    demos, c=demos[medoid], max_it=30, thr=1e-5, use_c=True
                ),
                repeat=3,
            ).median
            * 1e3,
            "DBA inertia / medoid's": inertia(dd_dba) / inertia(demos[medoid]),
            "cold start s": np.median([_cold_start("dtaidistance") for _ in range(3)]),
        },
        "tslearn": {
            "10 paths ms": time_callable(ts_paths, repeat=5).median * 1e3,
            "distance matrix ms": time_callable(
                lambda: cdist_dtw(demos), repeat=5
            ).median
            * 1e3,
            "DBA ms": time_callable(
                lambda: dtw_barycenter_averaging(
                    demos,
                    barycenter_size=len(demos[medoid]),
                    init_barycenter=demos[medoid],
                ),
                repeat=3,
            ).median
            * 1e3,
            "DBA inertia / medoid's": inertia(ts_dba) / inertia(demos[medoid]),
            "cold start s": np.median([_cold_start("tslearn") for _ in range(3)]),
        },
    }
    table = pd.DataFrame(rows).T
    table["identical paths"] = "yes" if same else "no"
    table.index.name = "library"
    return table


def main(args):
    letters = QUICK_LETTERS if args.quick else LETTERS
    seeds = [args.seed] if args.quick else [args.seed + i for i in range(4)]
    frame = measure(letters, seeds)
    writer = ResultsWriter.from_args(
        args,
        "bench_alignment",
        "Re-timed demonstrations: raw time stamps vs time alignment",
        libraries=("numpy", "scipy", "scikit-learn", "dtaidistance", "tslearn"),
        notes=(
            f"Data: make_retimed_demos, letters {', '.join(letters)}, seeds "
            f"{seeds[0]}..{seeds[-1]}; {N_TRAIN} of {N_DEMOS} demonstrations "
            f"learnt, the other {N_DEMOS - N_TRAIN} held out; {N_COMPONENTS} "
            "components. Shape error: symmetric mean nearest distance between the "
            "learnt path (400 points over the fitted time range) and the mean "
            "path of the held-out demonstrations before re-timing. Ratios: to the "
            "same method fitted on the synchronised demonstrations, and to GMR on "
            "the raw time stamps, of the same letter and seed. Et (own axis): the "
            "distance to the learnt demonstrations at their inputs (raw, aligned "
            "or synchronised); it does not compare across rows. Refinement on "
            "1000 and 4000 points of the fitted range; RMS acc and jerk on the "
            "fine grid (position units per s² and s³). Fit s: one fit, alignment "
            "included (not repeated; for scale only). Targets: T2FMP aligned "
            "median shape <= 1.3x synchronised and <= 0.25x raw GMR; GMR aligned "
            f"<= 1.3x synchronised.\n\n{threads_note()}"
        ),
    )
    writer.add_table(summary(frame), heading="Summary over letters and seeds")
    if not args.quick and importlib.util.find_spec("tslearn") is not None:
        writer.add_table(
            library_table(args.seed),
            heading="DTW libraries",
            notes=(
                "10 re-timed G demonstrations, outputs standardised. Paths: each "
                "demonstration against the first; medians of repeated runs "
                "(time_callable). DBA started from the medoid, 30 iterations at "
                "most; inertia: the sum of squared DTW distances to the "
                "demonstrations, over the medoid's. Cold start: import and one "
                "path in a fresh process (tslearn compiles with numba), median "
                "of 3."
            ),
        )
    writer.add_table(frame.reset_index(), heading="Every letter and seed")
    writer.write()


if __name__ == "__main__":
    run_main(main)
