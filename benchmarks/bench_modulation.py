"""Via-point modulation (Tables VII, IX of the paper) and superposition (Experiment IV).

Data: the letters B, F, Q, P, R, T (12 demonstrations each, 200 points): the
package's embedded letters, and the PbDlib 2Dletters set when present (found via
``$T2FMP_DATA_DIR`` or ``../shared/data``).

Protocol (Experiment III, Table VII): every method learns each letter; three
via-points at 20 %, 50 % and 80 % of the duration are placed off the learned
T2FMP trajectory by 10 % of the letter's extent along its normal, on alternating
sides (+, -, +), and every method is modulated through the same via-points:

- ``T2FMP``: ``TrajectoryModulator(Type2FuzzyRegressor(10))``, the defaults
  (``via_coef="smooth"``);
- ``T2FMP type-1``: its primitive without intervals (``membership_spread=0``,
  ``output_spread=False``);
- ``T2FMP paper``: ``Type2FuzzyRegressor(10, **PAPER_PARAMETERS)`` and the printed
  Algorithm 2 (``via_coef="min_norm"``: a crisp rule per via-point, the learned
  rules unchanged);
- ``KMP``: ``KMPRegressor(10)``, its defaults (kernel and regularisations relative
  to the data: γ ≈ 60, λ ≈ 0.01 on the letters), its own via-point update;
- ``KMP authors' γ=6 λ=1``: KMP with the settings of the KMP authors' letter
  demonstrations (the previous defaults);
- ``ProMP``: ``ProMPRegressor()`` (movement_primitives), conditioned on the
  via-points (exact positions).

Each modulated trajectory is compared with its own learned one: the via-point
error, Em (mean distance), St (smoothness as printed), the RMS acceleration and
jerk, the refinement ratios (velocity and acceleration steps on 2000 and 8000
points of the demonstrated range: 4 for a C² trajectory), and the RMS
acceleration and jerk of the change itself (modulated minus learned). Tm is the
median time of ``modulate`` + ``predict`` on the 200 time stamps.

Also: the solutions of Eq. (22) and the ``smoothing``/``via_width`` choices
(means over the letters), the speed targets as ratios to one ``predict`` in the
same run (Table IX), the superposition of three candidates (Experiment IV) by the
joint re-estimation (the default) and by Eq. (24)'s blend, with the distance of
Eq. (23) as printed against the joint input-output one, and the divergence-smoothness
front of the T2FMP, KMP and ProMP (``benchmarks/_pareto.py``: the sweeps, the fronts
and their figures ``modulation_pareto_*.png``, every setting in
``modulation_sweeps.csv``).
"""

from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main, shared_data_dir, time_callable
from _pareto import JERKS, front_summary, plot_fronts, sweep_rows
from scipy.spatial.distance import cdist
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import KMPRegressor, ProMPRegressor
from t2fmp_sklearn.datasets import load_demonstrations, make_letter_demos
from t2fmp_sklearn.fuzzy import PAPER_PARAMETERS
from t2fmp_sklearn.metrics import (
    modulation_error,
    refinement_test,
    rms_acceleration,
    rms_jerk,
    smoothness,
)
from t2fmp_sklearn.primitives import TrajectoryModulator, TrajectorySuperposition

LETTERS = ("B", "F", "Q", "P", "R", "T")
FRACTIONS = (0.2, 0.5, 0.8)
SIGNS = (1.0, -1.0, 1.0)
OFFSET = 0.1
N_CLUSTERS = 10
REFINEMENT_POINTS = 2000

# Table VII of the paper: (Tm [s], Em, St) of KMP and T2FMP per letter (its own
# via-points, which are not published: for orientation only).
PAPER_VII = {
    "B": {"KMP": (0.794, 3.600, 0.143), "T2FMP": (1.3e-3, 1.969, 0.151)},
    "F": {"KMP": (0.698, 2.023, 0.075), "T2FMP": (1.1e-3, 0.596, 0.112)},
    "Q": {"KMP": (0.793, 2.814, 0.009), "T2FMP": (1.2e-3, 1.035, 0.010)},
    "P": {"KMP": (0.680, 2.348, 0.085), "T2FMP": (1.2e-3, 0.741, 0.099)},
    "R": {"KMP": (0.684, 2.242, 0.100), "T2FMP": (1.0e-3, 0.553, 0.119)},
    "T": {"KMP": (0.785, 10.178, 0.170), "T2FMP": (1.1e-3, 1.946, 0.168)},
}

KMP_TUNED = "KMP authors' γ=6 λ=1"

_JERK_NOTES = {
    "trajectory": "of the modulated trajectory, the learned trajectory's own jerk "
    "included (a wide KMP kernel lowers it by blurring the letter).",
    "change": "of the change, the modulated minus the method's own learned "
    "trajectory (what the modulation adds).",
}


def methods(seed):
    """The compared methods: name -> unfitted estimator."""
    return {
        "T2FMP": TrajectoryModulator(
            Type2FuzzyRegressor(N_CLUSTERS, random_state=seed)
        ),
        "T2FMP type-1": TrajectoryModulator(
            Type2FuzzyRegressor(
                N_CLUSTERS,
                membership_spread=0.0,
                output_spread=False,
                random_state=seed,
            )
        ),
        "T2FMP paper": TrajectoryModulator(
            Type2FuzzyRegressor(N_CLUSTERS, random_state=seed, **PAPER_PARAMETERS),
            via_coef="min_norm",
        ),
        "KMP": KMPRegressor(N_CLUSTERS, random_state=seed),
        KMP_TUNED: KMPRegressor(
            N_CLUSTERS,
            gamma=6.0,
            mean_regularization=1.0,
            covariance_regularization=60.0,
            via_covariance=1e-6,
            via_replace_distance=5e-4,
            random_state=seed,
        ),
        "ProMP": ProMPRegressor(),
    }


# Eq. (22) and the smoothing choices, on the default primitive.
VARIANTS = {
    "smooth, smoothing=0": {"via_coef": "smooth", "smoothing": 0.0},
    "smooth, smoothing=0.03": {"via_coef": "smooth", "smoothing": 0.03},
    "smooth, smoothing=0.1 (default)": {"via_coef": "smooth", "smoothing": 0.1},
    "smooth, smoothing=0.3": {"via_coef": "smooth", "smoothing": 0.3},
    "smooth, smoothing=1": {"via_coef": "smooth", "smoothing": 1.0},
    "global (crisp rules)": {"via_coef": "global"},
    "global, via_width=0.5": {"via_coef": "global", "via_width": 0.5},
    "global, ζ = 0": {"via_coef": "global", "threshold": 0.0},
    "min_divergence": {"via_coef": "min_divergence"},
    "tangent": {"via_coef": "tangent"},
    "nearest": {"via_coef": "nearest"},
    "min_norm": {"via_coef": "min_norm"},
}


def load_letter(letter, source, data_dir, seed, n_demos):
    """Demonstrations of one letter from the real data or the embedded letters."""
    if source == "PbDlib 2Dletters":
        X, y, groups = load_demonstrations(data_dir / "2Dletters" / f"{letter}.mat")
        keep = groups < n_demos
        return X[keep], y[keep], groups[keep]
    return make_letter_demos(letter, n_demos=n_demos, random_state=seed)


def normals(trajectory):
    """Unit normals of a planar trajectory (its velocity turned by 90 degrees)."""
    velocity = np.gradient(trajectory, axis=0)
    normal = np.c_[-velocity[:, 1], velocity[:, 0]]
    return normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)


def via_points(times, learned, extent, fractions=FRACTIONS, signs=SIGNS):
    """Via-points at fractions of the duration, off the learned trajectory."""
    index = np.round(np.asarray(fractions) * (len(times) - 1)).astype(int)
    offset = OFFSET * extent * normals(learned)[index] * np.asarray(signs)[:, None]
    return times[index], learned[index] + offset


def fit(estimator, X, y, groups):
    if isinstance(estimator, TrajectoryModulator | ProMPRegressor):
        return estimator.fit(X, y, groups=groups)
    return estimator.fit(X, y)


def trajectory_metrics(learned, modulated, times, via, extent):
    """The modulation metrics of one method (see the module notes)."""
    via_inputs, via_outputs = via
    start, stop = float(times.min()), float(times.max())
    after = refinement_test(modulated.predict, start, stop, n_points=REFINEMENT_POINTS)
    before = refinement_test(learned.predict, start, stop, n_points=REFINEMENT_POINTS)
    fine = np.linspace(start, stop, 4 * REFINEMENT_POINTS)
    change = modulated.predict(fine[:, None]) - learned.predict(fine[:, None])
    reference, trajectory = learned.predict(times), modulated.predict(times)
    return {
        "via error / extent": float(
            np.max(np.abs(modulated.predict(via_inputs) - via_outputs)) / extent
        ),
        "Em": modulation_error(reference, trajectory),
        "St": smoothness(trajectory),
        "RMS acceleration": after.acceleration,
        "RMS jerk": after.jerk,
        "velocity ratio": after.velocity_ratio,
        "acceleration ratio": after.acceleration_ratio,
        "learned RMS acceleration": before.acceleration,
        "learned RMS jerk": before.jerk,
        "change RMS acceleration": rms_acceleration(change, fine),
        "change RMS jerk": rms_jerk(change, fine),
    }


def timing_ms(func, repeat, min_time):
    return 1e3 * time_callable(func, repeat=repeat, min_time=min_time).median


def letter_case(X, y, groups, args, timing):
    """Table VII rows of one letter: every method and the T2FMP variants."""
    times = np.unique(X)[:, None]
    fitted = {name: fit(est, X, y, groups) for name, est in methods(args.seed).items()}
    learned_t2fmp = fitted["T2FMP"].predict(times)
    extent = float(np.max(np.ptp(learned_t2fmp, axis=0)))
    via = via_points(times, learned_t2fmp, extent)
    rows, variants = [], []
    for name, estimator in fitted.items():
        learned = estimator.estimator_ if name.startswith("T2FMP") else estimator
        modulated = estimator.modulate(*via)
        row = {"method": name}
        row |= trajectory_metrics(learned, modulated, times, via, extent)
        row["Tm [ms]"] = timing_ms(
            lambda e=estimator: e.modulate(*via).predict(times), *timing
        )
        row["own rules used"] = _own_rules(modulated)
        rows.append(row)
    base = fitted["T2FMP"]
    defaults = base.get_params(deep=False)
    for name, params in VARIANTS.items():
        modulator = base.set_params(**params).modulate(*via)
        base.set_params(**defaults)
        row = {"variant": name}
        row |= trajectory_metrics(base.estimator_, modulator, times, via, extent)
        row["own rules used"] = _own_rules(modulator)
        variants.append(row)
    return fitted, via, extent, pd.DataFrame(rows).set_index("method"), variants


def _own_rules(modulated):
    """Whether a modulator gave some via-point a rule of its own (-: not T2FMP)."""
    rules = getattr(modulated, "via_rules_", None)
    return "-" if rules is None else bool(np.any(rules >= 0))


def paper_columns(letter, table):
    """The paper's Tm, Em, St next to ours, on the T2FMP and KMP rows."""
    paper = pd.DataFrame(
        index=table.index, columns=["Tm [ms]", "Em", "St"], dtype=float
    )
    for method, (tm, em, st) in PAPER_VII[letter].items():
        paper.loc[method] = [1e3 * tm, em, st]
    return paper


def interleaved_ratio(numerator, denominator, rounds, repeat, min_time):
    """Median over rounds of the ratio of two median times measured in turn."""
    ratios, times = [], []
    for _ in range(rounds):
        below = time_callable(denominator, repeat=repeat, min_time=min_time).median
        above = time_callable(numerator, repeat=repeat, min_time=min_time).median
        ratios.append(above / below)
        times.append((1e3 * above, 1e3 * below))
    q25, median, q75 = np.percentile(ratios, [25, 50, 75])
    return median, q75 - q25, np.median(np.array(times), axis=0)


def speed_rows(base, X, via, args, rounds, timing):
    """Table IX: modulate + predict and superposition, as ratios to one predict."""
    times = np.unique(X)[:, None]
    n_long = 2_000 if args.quick else 20_000
    long_times = np.linspace(times.min(), times.max(), n_long)[:, None]
    primitive = base.estimator_
    candidates = [
        (f"c{u}", FrozenEstimator(base.modulate(via[0][u : u + 1], via[1][u : u + 1])))
        for u in range(3)
    ]
    superposition = TrajectorySuperposition(candidates).fit(X, primitive.predict(X))
    blend = TrajectorySuperposition(candidates, method="priority")
    blend.fit(X, primitive.predict(X))
    cases = {
        "modulate + predict, 200 points": (
            lambda: base.modulate(*via).predict(times),
            lambda: primitive.predict(times),
            3.0,
        ),
        f"modulate + predict, {n_long} points": (
            lambda: base.modulate(*via).predict(long_times),
            lambda: primitive.predict(long_times),
            1.5,
        ),
        "superposition of 3 candidates, 200 points": (
            lambda: superposition.predict(times),
            lambda: primitive.predict(times),
            4.0,
        ),
        "superposition of 3 candidates, method='priority', 200 points": (
            lambda: blend.predict(times),
            lambda: primitive.predict(times),
            4.0,
        ),
    }
    rows = []
    for case, (numerator, denominator, target) in cases.items():
        ratio, spread, (above, below) = interleaved_ratio(
            numerator, denominator, rounds, *timing
        )
        rows.append(
            {
                "case": case,
                "time [ms]": above,
                "one predict [ms]": below,
                "ratio": ratio,
                "ratio IQR": spread,
                "target": target,
                "met": bool(ratio <= target),
            }
        )
    return rows


def kmp_speed_rows(args, seed):
    """KMP's via-point update against its own fit, at N reference points.

    The letter G resampled to N points per demonstration (4 demonstrations,
    N = 200 and 2000; 200 and 500 in quick mode), three via-points; ratios of
    median times measured in the same run.
    """
    rows = []
    repeat = 1 if args.quick else 3
    for n in (200, 500) if args.quick else (200, 2000):
        X, y, _ = make_letter_demos("G", n_demos=4, n_points=n, random_state=seed)
        kmp = KMPRegressor(8, random_state=seed)
        fit_time = time_callable(partial(kmp.fit, X, y), repeat=repeat).median
        via_t = np.array([[0.4], [1.0053], [1.6]])
        via_y = kmp.predict(via_t) + 1.0
        modulate_time = time_callable(
            partial(kmp.modulate, via_t, via_y), repeat=3 * repeat, min_time=0.01
        ).median
        target = 0.1 if n == 200 else 0.02
        rows.append(
            {
                "N": n,
                "fit [ms]": 1e3 * fit_time,
                "modulate, 3 via-points [ms]": 1e3 * modulate_time,
                "ratio": modulate_time / fit_time,
                "target": target if n in (200, 2000) else "-",
                "met": bool(modulate_time / fit_time <= target)
                if n in (200, 2000)
                else "-",
            }
        )
    return rows


def superposition_rows(base, X, y, extent, timing):
    """Experiment IV: three candidates, one keypoint each; Eq. (23) variants."""
    times = np.unique(X)[:, None]
    learned = base.predict(times)
    n = len(times)
    via_inputs, via_outputs = via_points(times, learned, extent)
    candidates = [
        (
            f"c{u}",
            FrozenEstimator(
                base.modulate(via_inputs[u : u + 1], via_outputs[u : u + 1])
            ),
        )
        for u in range(3)
    ]
    # A return: the two times, a quarter of the duration apart or more, at which
    # the learned trajectory comes closest to itself. Candidate "b" must be at
    # time t2 where the trajectory is at t1; candidate "a" is pushed off at t1.
    gaps = cdist(learned, learned)
    apart = np.abs(np.arange(n)[:, None] - np.arange(n)[None, :]) > n // 4
    gaps[~apart] = np.inf
    t1, t2 = np.unravel_index(np.argmin(gaps), gaps.shape)
    t3 = (t1 + t2) // 2 if abs(int(t1) - int(t2)) > n // 5 else (t1 + n // 2) % n
    push = OFFSET * extent * normals(learned)
    returning = [
        ("a", base.modulate(times[[t1]], learned[[t1]] + push[[t1]])),
        ("b", base.modulate(times[[t2]], learned[[t1]])),
        ("c", base.modulate(times[[t3]], learned[[t3]] - push[[t3]])),
    ]
    returning = [(name, FrozenEstimator(m)) for name, m in returning]
    figure = "Fig. 10: 3 candidates, 1 keypoint each"
    cases = [
        (f"{figure}, method='joint' (default)", candidates, "joint", "joint"),
        (f"{figure}, method='priority'", candidates, "joint", "priority"),
    ]
    label = f"a return (t={times[t1, 0]:.2f} s and {times[t2, 0]:.2f} s)"
    cases += [
        (f"{label}, method='priority', distance={d!r}", returning, d, "priority")
        for d in ("output", "joint")
    ]
    cases.append((f"{label}, method='joint'", returning, "joint", "joint"))
    fine = np.linspace(times.min(), times.max(), 4_000)[:, None]
    start, stop = float(times.min()), float(times.max())
    rows = []
    for case, members, distance, method in cases:
        superposition = TrajectorySuperposition(
            members, distance=distance, method=method
        ).fit(X, y)
        one = base.modulate(
            superposition.keypoint_inputs_, superposition.keypoint_outputs_
        )
        single = refinement_test(one.predict, start, stop, n_points=REFINEMENT_POINTS)
        largest = max(
            np.linalg.norm(np.diff(c.predict(fine), axis=0), axis=1).max()
            for _, c in members
        )
        result = refinement_test(
            superposition.predict, times.min(), times.max(), n_points=REFINEMENT_POINTS
        )
        own = [
            refinement_test(
                c.predict, times.min(), times.max(), n_points=REFINEMENT_POINTS
            )
            for _, c in members
        ]
        reached = superposition.predict(superposition.keypoint_inputs_)
        rows.append(
            {
                "case": case,
                "keypoint error / extent": float(
                    np.nanmax(np.abs(reached - superposition.keypoint_outputs_))
                    / extent
                ),
                "max step / candidates'": float(
                    np.linalg.norm(
                        np.diff(superposition.predict(fine), axis=0), axis=1
                    ).max()
                    / largest
                ),
                "St": smoothness(superposition.predict(times)),
                "velocity ratio": result.velocity_ratio,
                "acceleration ratio": result.acceleration_ratio,
                "RMS acceleration / candidates'": result.acceleration
                / np.mean([r.acceleration for r in own]),
                "RMS jerk / candidates'": result.jerk / np.mean([r.jerk for r in own]),
                "RMS jerk / one modulation": result.jerk / single.jerk,
                "peak speed / candidates'": _peak_speed(superposition, fine)
                / max(_peak_speed(c, fine) for _, c in members),
                "fit on the candidates + predict / predict": interleaved_ratio(
                    lambda m=members, d=distance, k=method: TrajectorySuperposition(
                        m, distance=d, method=k
                    )
                    .fit(X, y)
                    .predict(times),
                    lambda: base.predict(times),
                    *timing,
                )[0],
            }
        )
    return rows


def _peak_speed(estimator, inputs):
    """The largest speed ‖dξ/dt‖ at ``inputs``, from the analytic derivatives."""
    velocity = estimator.predict_derivatives(inputs, order=1)[1][:, :, 0]
    return float(np.linalg.norm(velocity, axis=1).max())


def summary_table(results):
    """Means over the letters per source and method, and the ratios to KMP."""
    means = results.groupby(["source", "method"], sort=False).mean(numeric_only=True)
    rows = []
    for (source, method), row in means.iterrows():
        entry = {"source": source, "method": method}
        entry |= {
            k: row[k]
            for k in (
                "Em",
                "RMS acceleration",
                "RMS jerk",
                "velocity ratio",
                "acceleration ratio",
            )
        }
        for kmp in ("KMP", KMP_TUNED, "ProMP"):
            reference = means.loc[(source, kmp)]
            for column, short in (
                ("RMS acceleration", "acc"),
                ("RMS jerk", "jerk"),
                ("Em", "Em"),
                ("change RMS acceleration", "change acc"),
                ("change RMS jerk", "change jerk"),
            ):
                entry[f"{short} / {kmp}"] = row[column] / reference[column]
        rows.append(entry)
    return pd.DataFrame(rows).set_index(["source", "method"])


def targets_table(summary, results):
    """Which targets the default T2FMP meets against each KMP line."""
    rows = []
    for source in summary.index.get_level_values(0).unique():
        row = summary.loc[(source, "T2FMP")]
        ours = results[(results.source == source) & (results.method == "T2FMP")]
        exact = bool(ours["via error / extent"].max() <= 1e-6)
        c2 = bool(
            min(ours["velocity ratio"].min(), ours["acceleration ratio"].min()) >= 2.5
        )
        for kmp in ("KMP", KMP_TUNED, "ProMP"):
            rows.append(
                {
                    "source": source,
                    "against": kmp,
                    "via-points exact (<= 1e-6 extent)": exact,
                    "refinement ratios >= 2.5 (every letter)": c2,
                    "Em <= its": bool(row[f"Em / {kmp}"] <= 1.0),
                    "RMS acceleration <= 1.5x": bool(row[f"acc / {kmp}"] <= 1.5),
                    "RMS jerk <= 1.5x": bool(row[f"jerk / {kmp}"] <= 1.5),
                    "change: acceleration <= 1.5x": bool(
                        row[f"change acc / {kmp}"] <= 1.5
                    ),
                    "change: jerk <= 1.5x": bool(row[f"change jerk / {kmp}"] <= 1.5),
                }
            )
    return pd.DataFrame(rows).set_index(["source", "against"])


def main(args):
    data_dir = shared_data_dir()
    sources = ["embedded letters"]
    if data_dir is not None and (data_dir / "2Dletters").is_dir() and not args.quick:
        sources.append("PbDlib 2Dletters")
    letters = LETTERS[:2] if args.quick else LETTERS
    timing = (2, 0.005) if args.quick else (5, 0.05)
    rounds = 2 if args.quick else 9
    n_demos = 4 if args.quick else 12
    writer = ResultsWriter.from_args(
        args,
        "modulation",
        "Tables VII and IX: via-point modulation and superposition of the T2FMP",
        notes=(
            "Via-points at 20 %, 50 % and 80 % of the duration, off the learned "
            "T2FMP trajectory by 10 % of the letter's extent along its normal, on "
            "alternating sides; the same via-points for every method. Each method "
            "is compared with its own learned trajectory. RMS acceleration and jerk "
            f"on {4 * REFINEMENT_POINTS} points of the demonstrated range; "
            "refinement ratios: velocity and acceleration steps on "
            f"{REFINEMENT_POINTS} over {4 * REFINEMENT_POINTS} points (4 for a C² "
            "trajectory, about 1 for a jump); `change`: the modulated minus the "
            "learned trajectory. Tm = `modulate` + `predict` (200 points), median "
            "of repeated calls. The paper's Em and St come from its own via-points "
            "(Fig. 8), which are not published: compare rows within a run."
        ),
    )
    results, variants, speed, superposition, sweeps = [], [], [], [], []
    for source in sources:
        for letter in progress(letters, f"letters ({source})"):
            X, y, groups = load_letter(letter, source, data_dir, args.seed, n_demos)
            fitted, via, extent, table, rows = letter_case(X, y, groups, args, timing)
            writer.add_table(
                table,
                heading=f"Table VII, letter {letter} ({source})",
                paper=paper_columns(letter, table),
                notes=f"{len(np.unique(groups))} demonstrations; extent {extent:.2f}.",
                float_format="{:.4g}",
            )
            results += [
                {"source": source, "letter": letter, "method": m, **r}
                for m, r in table.to_dict("index").items()
            ]
            variants += [{"source": source, "letter": letter, **r} for r in rows]
            if source == sources[-1]:
                speed += [
                    {"source": source, "letter": letter, **r}
                    for r in speed_rows(fitted["T2FMP"], X, via, args, rounds, timing)
                ]
                superposition += [
                    {"source": source, "letter": letter, **r}
                    for r in superposition_rows(
                        fitted["T2FMP"], X, y, extent, (min(rounds, 3), *timing)
                    )
                ]
            sweeps += [
                {"source": source, "letter": letter, **r}
                for r in sweep_rows(fitted, X, y, groups, via, extent, args.quick)
            ]
    results = pd.DataFrame(results)
    summary = summary_table(results)
    writer.add_table(
        summary,
        heading="Summary: means over the letters, ratios to KMP and ProMP (same run)",
        notes="Targets: refinement ratios >= 2.5; RMS acceleration and jerk <= 1.5x "
        "KMP's with Em <= KMP's. `change acc` and `change jerk`: those of the "
        "change of the trajectory, which do not include the learned "
        "primitive's own acceleration.",
        float_format="{:.3g}",
    )
    writer.add_table(
        targets_table(summary, results),
        heading="Targets met by the default T2FMP",
    )
    variants = pd.DataFrame(variants)
    by_variant = variants.groupby(["source", "variant"], sort=False)
    columns = [
        "Em",
        "RMS acceleration",
        "RMS jerk",
        "change RMS acceleration",
        "change RMS jerk",
        "velocity ratio",
        "acceleration ratio",
        "via error / extent",
    ]
    writer.add_table(
        by_variant[columns]
        .mean()
        .join(
            by_variant["own rules used"]
            .sum()
            .astype(int)
            .rename("letters with own rules")
        ),
        heading="Eq. (22): the solutions, smoothing and via_width (means over letters)",
        notes="The default primitive of each letter, the same via-points. `letters "
        "with own rules`: on how many letters some via-point got a rule of its "
        "own (crisp solutions always; `smooth` when the learned rules cannot "
        "follow the via-points).",
        float_format="{:.4g}",
    )
    speed = pd.DataFrame(speed)
    writer.add_table(
        speed.set_index(["source", "letter", "case"]),
        heading="Table IX: speed, as ratios to one predict of the primitive",
        notes=f"Median over {rounds} rounds of the ratio of median times measured in "
        "turn (`OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`); `one predict` is "
        "`Type2FuzzyRegressor.predict` of the learned primitive on the same "
        "inputs. The paper: 1.3 ms (200 points) and 1.9 ms (20 000), MATLAB "
        "on an i7-7700HQ, one via-point.",
        float_format="{:.3g}",
    )
    writer.add_table(
        pd.DataFrame(kmp_speed_rows(args, args.seed)).set_index("N"),
        heading="KMP: via-point update against its own fit",
        notes="`KMPRegressor(8)` on the letter G resampled to N points per "
        "demonstration (4 demonstrations: N reference inputs, 2N unknowns); "
        "`modulate` with 3 via-points (one inserted between grid points) solves "
        "through the fitted factor (a bordered solve, O(N²)); `fit` includes "
        "the GMR reference and both factorisations (O(N³)). Medians of repeated "
        "calls in the same run.",
        float_format="{:.3g}",
    )
    writer.add_table(
        pd.DataFrame(superposition).set_index(["source", "letter", "case"]),
        heading="Superposition (Experiment IV) and the distance of Eq. (23)",
        notes="Three frozen candidates modulated from the default T2FMP, one "
        "keypoint each. `a return`: candidate a is pushed off at t1, candidate "
        "b must pass at t2 where the trajectory is at t1 (the two times, a "
        "quarter of the duration apart or more, where the learned trajectory "
        "comes closest to itself), candidate c is pushed off in between. `max "
        "step / candidates'` on 4 000 points; RMS acceleration and jerk over "
        "the candidates' mean.",
        float_format="{:.4g}",
    )
    sweeps = pd.DataFrame(sweeps)
    for kind, jerk in JERKS.items():
        writer.add_table(
            front_summary(sweeps, jerk),
            heading=f"The modulation Pareto front: Em against the {kind}'s RMS jerk",
            notes="Every method through the same via-points, sweeping its knob: the "
            "T2FMP's `smoothing` (via_coef='smooth') and `via_width` "
            "(via_coef='global'), its number of rules (4 to 40, refitted) and a "
            "fuzzifier of 1.5 under crisp via rules (refitted); "
            "KMP's γ (refitted, multiples of its data-scaled "
            "default); ProMP's via-point variance (multiples of the squared "
            "extent; above 0 it no longer passes through the via-points). "
            f"Jerk: {_JERK_NOTES[kind]} Fronts of the settings that pass "
            "through the via-points (within 1e-4 of the extent; ProMP's above 0 "
            "variance do not, drawn as points only). `share`: the fraction of the "
            "other method's front matched or beaten in both coordinates by a point "
            "of the T2FMP's front; `dominates`: all of it; `within T2FMP's Em "
            "range`: the same share among the other's settings whose Em the "
            "T2FMP reaches. Figure: "
            f"`modulation_pareto_{kind}.png` beside this file (star: the T2FMP's "
            "default), every setting in `modulation_sweeps.csv`. `default on its "
            "primitive's front`: among the modulation settings of the default "
            "primitive (smoothing, via_width); `default on T2FMP front`: among "
            "every setting, other rule counts included.",
            float_format="{:.3g}",
        )
    writer.add_table(
        sweeps.groupby(["source", "method", "setting"], sort=False)[
            ["Em", "RMS jerk", "change RMS jerk", "via error / extent"]
        ].mean(),
        heading="The sweeps: means over the letters",
        float_format="{:.4g}",
    )
    writer.write()
    # Every setting of every letter, for the figures and for other fronts.
    sweeps.to_csv(Path(args.output_dir) / "modulation_sweeps.csv", index=False)
    for kind, jerk in JERKS.items():
        path = Path(args.output_dir) / f"modulation_pareto_{kind}.png"
        plot_fronts(sweeps, path, jerk)


if __name__ == "__main__":
    run_main(main)
