"""Deployment speed: the NumPy-only evaluator, predict and fit against their floors.

Letter G, 12 demonstrations (the PbDlib file when present, else the embedded
generator), time input, 2-D output, ``Type2FuzzyRegressor(8)`` with defaults. Every
target is a ratio of two callables timed in the same run, alternately (one run of
ours, one of the peer, the order swapped every repeat) so that the load of a shared
machine falls on both; the ratio is the median of the per-repeat ratios.

- the evaluator of :func:`t2fmp_sklearn.export.load_evaluator` on one point and on
  200 points against ``Type2FuzzyRegressor.predict`` of the same points (targets
  <= 0.1x and <= 0.3x);
- ``Type2FuzzyRegressor.predict`` of 200 and 20 000 points against
  ``LinearRegression.predict`` of the same array (scikit-learn's validation floor;
  targets <= 1.5x and <= 3x);
- ``Type2FuzzyRegressor.fit`` (12 x 200 points) against ``GaussianMixture(8).fit``
  on the joint data (target <= 0.25x), and ``GKClustering(20)`` on the ~11 000-point
  cloud against ``GaussianMixture(20).fit`` (target <= 0.3x).

- the derivatives to order 2 against the position: the evaluators of the T2FMP, a
  modulated T2FMP, a superposition of two (the default joint re-estimation,
  ``superposition``) and the same two blended by Eq. (24) (``blend``) (targets <=
  2x on one point, <= 2.5x on 200 points), and
  ``Type2FuzzyRegressor.predict_derivatives`` (<= 3x);
- a modulation and the prediction of 200 points against the prediction alone
  (target <= 3x); for information, a superposition fitted on frozen candidates and
  the prediction of 200 points.

Beside them, for information: the evaluators of a modulated T2FMP, the two
superpositions and a GMR against their estimators, on one point.

Run from the repository root (writes ``benchmarks/results/deployment.md``/``.csv``)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_deployment.py
"""

import io
import time

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main, shared_data_dir
from _letters import load_letter, resample, threads_note, warm_up
from bench_clustering import cloud_data
from sklearn.frozen import FrozenEstimator
from sklearn.linear_model import LinearRegression
from sklearn.mixture import GaussianMixture

from t2fmp_sklearn import (
    GKClustering,
    TrajectoryModulator,
    TrajectorySuperposition,
    Type2FuzzyRegressor,
)
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.export import export_model, load_evaluator

N_CLUSTERS = 8


def _calls_per_run(func, min_time):
    """Calls of ``func`` (1, 2, 4, ...) that last at least ``min_time`` seconds."""
    number = 1
    while True:
        start = time.perf_counter()
        for _ in range(number):
            func()
        if time.perf_counter() - start >= min_time:
            return number
        number *= 2


def alternate(ours, peer, *, repeat, min_time):
    """Per-call times of two callables timed alternately, and their ratio.

    Returns
    -------
    ours, peer : float
        Median seconds per call.
    ratio : float
        Median over the repeats of ``ours / peer`` measured back to back.
    """
    ours(), peer()  # warm up
    counts = [_calls_per_run(f, min_time) for f in (ours, peer)]
    times = np.empty((repeat, 2))
    for r in range(repeat):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        for k in order:
            func, number = (ours, peer)[k], counts[k]
            start = time.perf_counter()
            for _ in range(number):
                func()
            times[r, k] = (time.perf_counter() - start) / number
    return (
        float(np.median(times[:, 0])),
        float(np.median(times[:, 1])),
        float(np.median(times[:, 0] / times[:, 1])),
    )


def _evaluator(estimator):
    file = io.BytesIO()
    export_model(estimator, file)
    file.seek(0)
    return load_evaluator(file)


def _models(demos, seed):
    """The fitted models and evaluators of the cases."""
    t2fmp = Type2FuzzyRegressor(N_CLUSTERS, random_state=seed)
    t2fmp.fit(demos.X, demos.y, groups=demos.groups)
    modulator = TrajectoryModulator(Type2FuzzyRegressor(N_CLUSTERS, random_state=seed))
    modulator.fit(demos.X, demos.y, groups=demos.groups)
    t = demos.X[:, 0]
    via = np.array([[np.quantile(t, 0.3)], [np.quantile(t, 0.7)]])
    offset = 0.1 * np.ptp(demos.y, axis=0)
    modulated = modulator.modulate(via, t2fmp.predict(via) + offset)
    late = np.array([[np.quantile(t, 0.5)]])
    other = modulator.modulate(late, t2fmp.predict(late) - offset)
    candidates = [("a", FrozenEstimator(modulated)), ("b", FrozenEstimator(other))]
    superposition = TrajectorySuperposition(candidates).fit(demos.X, demos.y)
    blend = TrajectorySuperposition(candidates, method="priority")
    blend.fit(demos.X, demos.y)
    gmr = GMRRegressor(N_CLUSTERS, random_state=seed).fit(demos.X, demos.y)
    return {
        "t2fmp": t2fmp,
        "modulator": modulator,
        "via": (via, t2fmp.predict(via) + offset),
        "modulated": modulated,
        "superposition": superposition,
        "candidates": candidates,
        "blend": blend,
        "gmr": gmr,
        "linear": LinearRegression().fit(demos.X, demos.y),
    }


def _cases(demos, models, cloud, seed, n_long):
    """operation -> (ours, peer name, peer, target or None)."""
    t2fmp, linear = models["t2fmp"], models["linear"]
    evaluators = {
        name: _evaluator(models[name])
        for name in ("t2fmp", "modulated", "superposition", "blend", "gmr")
    }
    span = demos.X[:, 0].min(), demos.X[:, 0].max()
    one = np.array([[0.5 * (span[0] + span[1])]])
    short = np.linspace(*span, 200)[:, None]
    long = np.linspace(*span, n_long)[:, None]
    joint = np.c_[demos.X, demos.y]
    gmm = GaussianMixture(N_CLUSTERS, covariance_type="full", random_state=seed)
    gmm20 = GaussianMixture(20, covariance_type="full", random_state=seed)
    gk20 = GKClustering(20, random_state=seed)
    fit = Type2FuzzyRegressor(N_CLUSTERS, random_state=seed)
    cases = {
        "evaluator, 1 point": (
            lambda: evaluators["t2fmp"].predict(one),
            "Type2FuzzyRegressor.predict, 1 point",
            lambda: t2fmp.predict(one),
            0.1,
        ),
        "evaluator, 200 points": (
            lambda: evaluators["t2fmp"].predict(short),
            "Type2FuzzyRegressor.predict, 200 points",
            lambda: t2fmp.predict(short),
            0.3,
        ),
        "predict, 200 points": (
            lambda: t2fmp.predict(short),
            "LinearRegression.predict, 200 points",
            lambda: linear.predict(short),
            1.5,
        ),
        f"predict, {n_long} points": (
            lambda: t2fmp.predict(long),
            f"LinearRegression.predict, {n_long} points",
            lambda: linear.predict(long),
            3.0,
        ),
        f"fit, 12 x {demos.n_points} points": (
            lambda: fit.fit(demos.X, demos.y, groups=demos.groups),
            "GaussianMixture(8, full).fit on (t, x, y)",
            lambda: gmm.fit(joint),
            0.25,
        ),
        f"GKClustering(20).fit, {len(cloud)} points": (
            lambda: gk20.fit(cloud),
            "GaussianMixture(20, full).fit",
            lambda: gmm20.fit(cloud),
            0.3,
        ),
    }
    # One model object, one blend kernel: the derivatives a controller asks for
    # every tick at about the cost of the position.
    for name in ("t2fmp", "modulated", "superposition", "blend"):
        for label, points, limit in (("1 point", one, 2.0), ("200 points", short, 2.5)):
            cases[f"evaluator of {name}, derivatives to order 2, {label}"] = (
                lambda e=evaluators[name], x=points: e.predict_derivatives(x, order=2),
                f"the evaluator's predict, {label}",
                lambda e=evaluators[name], x=points: e.predict(x),
                limit,
            )
    for label, points in (("1 point", one), ("200 points", short)):
        cases[f"Type2FuzzyRegressor.predict_derivatives(order=2), {label}"] = (
            lambda x=points: t2fmp.predict_derivatives(x, order=2),
            f"Type2FuzzyRegressor.predict, {label}",
            lambda x=points: t2fmp.predict(x),
            3.0,
        )
    modulator, via = models["modulator"], models["via"]
    cases["modulate + predict, 200 points"] = (
        lambda: modulator.modulate(*via).predict(short),
        "TrajectoryModulator.predict, 200 points",
        lambda: modulator.predict(short),
        3.0,
    )
    candidates = models["candidates"]
    cases["superposition fit on frozen candidates + predict, 200 points"] = (
        lambda: TrajectorySuperposition(candidates)
        .fit(demos.X, demos.y)
        .predict(short),
        "TrajectoryModulator.predict, 200 points",
        lambda: modulator.predict(short),
        None,
    )
    for name in ("modulated", "superposition", "blend", "gmr"):
        estimator = models[name]
        cases[f"evaluator of {name}, 1 point"] = (
            lambda e=evaluators[name]: e.predict(one),
            f"{type(estimator).__name__}.predict, 1 point",
            lambda e=estimator: e.predict(one),
            None,
        )
    return cases


def main(args):
    quick = args.quick
    repeat, min_time = (3, 0.0) if quick else (15, 0.05)
    n_long = 2000 if quick else 20_000
    seed = args.seed
    demos = load_letter("G", 12, seed=seed)
    if quick:
        demos = resample(demos, 100)
    cloud, cloud_source = cloud_data(shared_data_dir(), seed)
    if quick:
        cloud = cloud[::10]
    warm_up(["T2FMP", "GMR"])
    models = _models(demos, seed)
    rows, targets = {}, []
    cases = _cases(demos, models, cloud, seed, n_long)
    for operation, (ours, peer, theirs, limit) in progress(cases.items(), "cases"):
        mine, other, ratio = alternate(ours, theirs, repeat=repeat, min_time=min_time)
        rows[operation] = {
            "ours [µs]": 1e6 * mine,
            "peer": peer,
            "peer [µs]": 1e6 * other,
            "ours / peer": ratio,
        }
        if limit is not None:
            targets.append(
                {
                    "target": f"{operation} / {peer}",
                    "measured": ratio,
                    "limit": limit,
                    "status": "PASS" if ratio <= limit else "FAIL",
                }
            )
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "operation"
    writer = ResultsWriter.from_args(
        args,
        "deployment",
        "Deployment: the NumPy-only evaluator, predict and fit against their floors",
        notes=(
            f"Data: {demos.source}, {demos.n_demos} demonstrations of "
            f"{demos.n_points} points; cloud: {cloud_source}, {len(cloud)} points. "
            f"Type2FuzzyRegressor({N_CLUSTERS}) defaults, seed {seed}. Each ratio is "
            f"the median over {repeat} repeats of two back-to-back runs (ours, then "
            "the peer, the order swapped every other repeat), each run at least "
            f"{min_time:g} s of calls; the times are the medians per call. Queries "
            "evenly spaced in time; one point in the middle of the time range. "
            "Evaluators: export_model to memory, load_evaluator.\n\n"
            f"{threads_note()}"
        ),
    )
    writer.add_table(pd.DataFrame(targets).set_index("target"), heading="Targets")
    writer.add_table(table, heading="Measurements")
    writer.write()


if __name__ == "__main__":
    run_main(main)
