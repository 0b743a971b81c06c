"""Tuned comparison: every method's main hyper-parameters chosen by cross-validation.

Letters A (H = 10) and G (H = 12), the PbDlib demonstrations when present (else the
embedded letters), 200 points. For every method, ``GridSearchCV`` over the same
number of candidate settings (the budget: 6, 2 in quick mode), scored by minus Et
(``get_scorer("neg_trajectory_error")``) with leave-one-demonstration-out
(``GroupKFold`` with one fold per demonstration; the demonstration labels are routed
to the estimators' ``fit`` by scikit-learn's metadata routing). The best setting is
refitted on all demonstrations; its Et, refinement ratios, RMS acceleration and jerk
are given beside the chosen values, and beside the same of the method's defaults.

Grids (each of 6 settings):

- GMR: ``n_components`` in 4 ... 16;
- HSMM: ``n_states`` in 4 ... 16;
- KMP: ``n_components`` in {8, 12} x ``gamma`` in {"scale", 6 (the KMP authors'),
  240};
- ProMP: ``n_weights_per_dim`` in 10 ... 50;
- DMP: ``n_weights_per_dim`` in {20, 50, 100} x (``alpha_y``, ``beta_y``) in
  {(25, 6.25), (50, 12.5)} (critically damped);
- T2FMP: ``n_clusters`` in 4 ... 16.
"""

import time

import pandas as pd
from _harness import ResultsWriter, progress, run_main
from _letters import LETTERS_IV, N_DEMOS_IV, load_letter, resample, threads_note
from sklearn import config_context
from sklearn.model_selection import GridSearchCV, GroupKFold

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import (
    DMPRegressor,
    GMRRegressor,
    HSMMRegressor,
    KMPRegressor,
    ProMPRegressor,
)
from t2fmp_sklearn.metrics import get_scorer, refinement_test, trajectory_error

BUDGET = 6
QUICK_BUDGET = 2


def searches(seed):
    """Method -> (estimator, list of candidate settings, in the order tried)."""
    sizes = [4, 6, 8, 10, 12, 16]
    dmp_gains = [(25.0, 6.25), (50.0, 12.5)]
    return {
        "GMR": (
            GMRRegressor(random_state=seed),
            [{"n_components": n} for n in sizes],
        ),
        "HSMM": (
            HSMMRegressor(),
            [{"n_states": n} for n in sizes],
        ),
        "KMP": (
            KMPRegressor(random_state=seed),
            [
                {"n_components": n, "gamma": g}
                for n in (8, 12)
                for g in ("scale", 6.0, 240.0)
            ],
        ),
        "ProMP": (
            ProMPRegressor(),
            [{"n_weights_per_dim": n} for n in (10, 15, 20, 30, 40, 50)],
        ),
        "DMP": (
            DMPRegressor(),
            [
                {"n_weights_per_dim": n, "alpha_y": a, "beta_y": b}
                for n in (20, 50, 100)
                for a, b in dmp_gains
            ],
        ),
        "T2FMP": (
            Type2FuzzyRegressor(random_state=seed),
            [{"n_clusters": n} for n in sizes],
        ),
    }


def _as_grid(settings):
    """A list of settings as the one-point grids GridSearchCV takes."""
    return [{name: [value] for name, value in s.items()} for s in settings]


def _quality(model, demos):
    """Et, refinement ratios, RMS acceleration and jerk of a fitted model."""
    query = demos.query()
    refined = refinement_test(model.predict, query.min(), query.max(), n_points=2000)
    return {
        "Et": trajectory_error(demos.y, model.predict(query), groups=demos.groups),
        "velocity ratio": refined.velocity_ratio,
        "acceleration ratio": refined.acceleration_ratio,
        "RMS acc": refined.acceleration,
        "RMS jerk": refined.jerk,
    }


def tune(name, estimator, settings, demos):
    """One method's search; the row of the results table."""
    estimator = estimator.set_fit_request(groups=True)
    search = GridSearchCV(
        estimator,
        _as_grid(settings),
        cv=GroupKFold(n_splits=demos.n_demos),
        scoring=get_scorer("neg_trajectory_error").set_score_request(groups=True),
    )
    start = time.perf_counter()
    search.fit(demos.X, demos.y, groups=demos.groups)
    elapsed = time.perf_counter() - start
    default = estimator.__class__().set_params(
        **{k: v for k, v in estimator.get_params().items() if k == "random_state"}
    )
    default.fit(demos.X, demos.y, groups=demos.groups)
    tuned = _quality(search.best_estimator_, demos)
    base = _quality(default, demos)
    row = {
        "method": name,
        "chosen": ", ".join(f"{k}={v!r}" for k, v in search.best_params_.items()),
        "CV Et (left-out demo)": -search.best_score_,
        "search [s]": elapsed,
    }
    row |= {f"tuned {k}": v for k, v in tuned.items()}
    row["default Et"] = base["Et"]
    return row


def main(args):
    budget = QUICK_BUDGET if args.quick else BUDGET
    n_points = 50 if args.quick else 200
    letters = LETTERS_IV[:1] if args.quick else LETTERS_IV
    writer = ResultsWriter.from_args(
        args,
        "bench_tuned",
        "Tuned comparison: GridSearchCV, leave-one-demonstration-out, equal budget",
        notes=(
            f"Budget: {budget} candidate settings per method (the first {budget} "
            "of each grid of the module notes). Score: minus Et on the left-out "
            "demonstration (GroupKFold, one fold per demonstration); the best "
            "setting is refitted on all demonstrations: `tuned Et` is its Et on "
            "them, `default Et` that of the method's defaults, `tuned / GMR`: "
            "the ratio of tuned Et to tuned GMR's. Refinement ratios on 2000 "
            "over 8000 points (4 for a C² trajectory), RMS acceleration and "
            f"jerk on the 8000. {threads_note()}"
        ),
    )
    with config_context(enable_metadata_routing=True):
        for letter in progress(letters, "letters"):
            demos = load_letter(letter, N_DEMOS_IV[letter], seed=args.seed)
            demos = resample(demos, n_points)
            if args.quick:
                demos = demos.first(3)
            rows = [
                tune(name, estimator, settings[:budget], demos)
                for name, (estimator, settings) in searches(args.seed).items()
            ]
            table = pd.DataFrame(rows).set_index("method")
            table["tuned / GMR"] = table["tuned Et"] / table.loc["GMR", "tuned Et"]
            writer.add_table(
                table,
                heading=f"Letter {letter}",
                notes=f"{demos.source}; {demos.n_demos} demonstrations.",
                float_format="{:.4g}",
            )
    writer.write()
    return 0


if __name__ == "__main__":
    run_main(main)
