"""What the type-2 interval buys: held-out coverage of the band, interval score, and a
bad demonstration.

Leave-one-demonstration-out on 15 letters (the PbDlib 2Dletters when present, else
the embedded letters), the first H = 7 to 10 demonstrations of each (7, 8, 9, 10 in
turn over the letters), 200 points each, 8 components or rules. Every held-out
demonstration is predicted at its own inputs by a fit on the others.

Conditions (``CONDITIONS``):

- ``clean``: the demonstrations as recorded;
- ``noise 1 %`` / ``3 %`` / ``5 %``: i.i.d. Gaussian noise of that fraction of the
  extent (the largest coordinate range of all demonstrations) on every output;
- ``1 bad`` / ``2 bad``: one or two demonstrations (drawn per letter) with a slow
  drift, ``0.15 · extent · phase · u`` (phase from 0 to 1 along the
  demonstration, ``u`` a random unit direction). The bad demonstrations stay in
  every training set and are never held out: the measures are on the consistent
  demonstrations.

Measures, per held-out demonstration, pooled over folds and coordinates: ``Et``
(mean distance to the held-out demonstration as recorded; ``Et clean`` to the same
demonstration without the noise), coverage of the 80 % and 95 % bands (``±1.28σ``,
``±1.96σ``; the methods' own intervals for MAPIE), the 95 % interval (Winkler)
score (``t2fmp_sklearn.metrics.winkler_score``) and the fit time. Ratios ``/GMR``
are to GMR on the same folds.

Methods: ``T2FMP`` (defaults: calibrated band, robust demonstration weights),
``T2FMP (robust off)`` (``robust_threshold=None``), ``T2FMP (Eq. 19 band)``
(``band="paper"``), ``Type-1`` (``membership_spread=0, output_spread=False``, the
same band and weights), the paper-exact T2FMP and Type-1 (``PAPER_PARAMETERS``),
``GMR``, ``KMP`` (defaults relative to the data), ``ProMP`` (movement_primitives),
``HSMM`` (8 states, hmmlearn),
``GMR + MAPIE`` (MAPIE's ``CrossConformalRegressor``, CV+ with
``GroupKFold(5)`` over the demonstrations, absolute residual score, one regressor
per output; extra ``bench``), and ``T2FMP (bad demos dropped)``, the default fitted
without the bad demonstrations: what a perfect detector of them would give.

Also: the fit time of the default T2FMP against ``GaussianMixture(8)`` on letter G
(12 demonstrations) in the same run; the leave-one-out residuals of the closed form
(fixed antecedents) against full refits; the weights the robust fit gives the bad
demonstrations.
"""

import time
import warnings

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main, time_callable
from _letters import load_letter, threads_note
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import (
    GMRRegressor,
    HSMMRegressor,
    KMPRegressor,
    ProMPRegressor,
)
from t2fmp_sklearn.fuzzy import PAPER_PARAMETERS, leave_one_out_residuals
from t2fmp_sklearn.metrics import trajectory_error

LETTERS = list("ABCDEGPQRSTUVWZ")
QUICK_LETTERS = ["A", "G"]

#: Condition -> (noise as a fraction of the extent, number of bad demonstrations).
CONDITIONS = {
    "clean": (0.0, 0),
    "noise 1 %": (0.01, 0),
    "noise 3 %": (0.03, 0),
    "noise 5 %": (0.05, 0),
    "1 bad": (0.0, 1),
    "2 bad": (0.0, 2),
}
QUICK_CONDITIONS = ["clean", "1 bad"]

#: Drift of a bad demonstration at its end, as a fraction of the extent.
DRIFT = 0.15

N_COMPONENTS = 8

#: The Gaussian half-widths of the 80 % and 95 % bands.
Z80, Z95 = 1.2815515655446004, 1.959963984540054


def _t2fmp(**params):
    def make(seed):
        return Type2FuzzyRegressor(N_COMPONENTS, random_state=seed, **params)

    return make


TYPE1 = {"membership_spread": 0.0, "output_spread": False}

#: Method -> factory ``seed -> estimator`` (MAPIE is built in :func:`_mapie`).
METHODS = {
    "T2FMP": _t2fmp(),
    "T2FMP (robust off)": _t2fmp(robust_threshold=None),
    "T2FMP (Eq. 19 band)": _t2fmp(band="paper"),
    "Type-1": _t2fmp(**TYPE1),
    "T2FMP (paper-exact)": _t2fmp(**PAPER_PARAMETERS),
    "Type-1 (paper-exact)": _t2fmp(**PAPER_PARAMETERS, **TYPE1),
    "GMR": lambda seed: GMRRegressor(N_COMPONENTS, random_state=seed),
    "KMP": lambda seed: KMPRegressor(N_COMPONENTS, random_state=seed),
    "ProMP": lambda seed: ProMPRegressor(),
    "HSMM": lambda seed: HSMMRegressor(N_COMPONENTS),
    "GMR + MAPIE": None,
    "T2FMP (bad demos dropped)": _t2fmp(),
}

#: The methods fitted without the bad demonstrations (what a perfect detector of
#: them would give).
WITHOUT_BAD = {"T2FMP (bad demos dropped)"}
QUICK_METHODS = ["T2FMP", "Type-1", "T2FMP (paper-exact)", "GMR"]


class _MapieGMR:
    """GMR conformalised by MAPIE's cross-conformal CV+, one per output."""

    def __init__(self, seed):
        self.seed = seed

    def fit(self, X, y, groups):
        try:
            from mapie.regression import CrossConformalRegressor
        except ImportError as exc:
            raise ImportError(
                'MAPIE is needed: pip install "t2fmp-sklearn[bench]".'
            ) from exc
        from sklearn.model_selection import GroupKFold

        self.regressors_ = []
        for r in range(y.shape[1]):
            regressor = CrossConformalRegressor(
                GMRRegressor(N_COMPONENTS, random_state=self.seed),
                confidence_level=[0.8, 0.95],
                method="plus",
                cv=GroupKFold(n_splits=min(5, len(np.unique(groups)))),
            )
            regressor.fit_conformalize(X, y[:, r], groups=groups)
            self.regressors_.append(regressor)
        return self

    def intervals(self, X):
        """Mean and the 80 % and 95 % intervals, each (n, n_outputs)."""
        means, bounds = [], []
        for regressor in self.regressors_:
            mean, pis = regressor.predict_interval(X)  # pis: (n, 2, 2 levels)
            means.append(mean)
            bounds.append(pis)
        mean = np.stack(means, axis=1)
        pis = np.stack(bounds, axis=1)  # (n, O, 2, 2)
        return (
            mean,
            (pis[:, :, 0, 0], pis[:, :, 1, 0]),
            (pis[:, :, 0, 1], pis[:, :, 1, 1]),
        )


def _interval_measures(y, lower95, upper95, lower80, upper80):
    """Coverages at 80 % and 95 % and the 95 % interval score of intervals."""
    inside95 = (y >= lower95) & (y <= upper95)
    inside80 = (y >= lower80) & (y <= upper80)
    miss = np.maximum(lower95 - y, 0.0) + np.maximum(y - upper95, 0.0)
    winkler = np.mean(upper95 - lower95 + (2.0 / 0.05) * miss)
    return float(np.mean(inside80)), float(np.mean(inside95)), float(winkler)


def corrupted(demos, condition, rng):
    """The demonstrations under a condition, and the indices of the bad ones."""
    noise, n_bad = CONDITIONS[condition]
    y = demos.y.copy()
    extent = float(np.max(np.ptp(y, axis=0)))
    if noise:
        y += rng.normal(scale=noise * extent, size=y.shape)
    labels = np.unique(demos.groups)
    bad = rng.choice(labels, size=n_bad, replace=False) if n_bad else np.array([])
    for label in bad:
        rows = np.flatnonzero(demos.groups == label)
        direction = rng.normal(size=y.shape[1])
        direction /= np.linalg.norm(direction)
        phase = np.linspace(0.0, 1.0, rows.size)
        y[rows] += DRIFT * extent * phase[:, None] * direction
    return y, set(bad.tolist())


def _fold(method, factory, X, y, groups, held, seed, bad=()):
    """Fit on every demonstration but ``held`` (and ``bad`` for the methods of
    :data:`WITHOUT_BAD`); mean, intervals and fit time."""
    train = groups != held
    if method in WITHOUT_BAD:
        train &= ~np.isin(groups, list(bad))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        warnings.simplefilter("ignore", UserWarning)  # the discarded-demo warning
        start = time.perf_counter()
        if method == "GMR + MAPIE":
            model = _MapieGMR(seed).fit(X[train], y[train], groups[train])
            elapsed = time.perf_counter() - start
            mean, i80, i95 = model.intervals(X[groups == held])
            return mean, i80, i95, elapsed, None
        model = factory(seed).fit(X[train], y[train], groups=groups[train])
        elapsed = time.perf_counter() - start
    mean, std = model.predict(X[groups == held], return_std=True)
    i80 = (mean - Z80 * std, mean + Z80 * std)
    i95 = (mean - Z95 * std, mean + Z95 * std)
    weights = getattr(model, "demonstration_weights_", None)
    if weights is not None:
        weights = dict(zip(np.unique(groups[train]).tolist(), weights, strict=True))
    return mean, i80, i95, elapsed, weights


def evaluate_letter(letter, index, condition, methods, seed, quick):
    """Rows (one per method) of one letter under one condition."""
    n_demos = 7 + index % 4
    demos = load_letter(letter, n_demos, seed=seed)
    rng = np.random.default_rng([seed, index, list(CONDITIONS).index(condition)])
    y, bad = corrupted(demos, condition, rng)
    X, groups, clean = demos.X, demos.groups, demos.y
    held_out = [h for h in np.unique(groups).tolist() if h not in bad]
    if quick:
        held_out = held_out[:3]
    rows = []
    for method in methods:
        parts = {"Et": [], "Et clean": [], "c80": [], "c95": [], "W95": [], "fit": []}
        bad_weights, good_weights = [], []
        for held in held_out:
            mean, i80, i95, elapsed, weights = _fold(
                method, METHODS[method], X, y, groups, held, seed, bad
            )
            rows_held = groups == held
            target = y[rows_held]
            c80, c95, w95 = _interval_measures(target, *i95, *i80)
            parts["Et"].append(trajectory_error(target, mean))
            parts["Et clean"].append(trajectory_error(clean[rows_held], mean))
            parts["c80"].append(c80)
            parts["c95"].append(c95)
            parts["W95"].append(w95)
            parts["fit"].append(elapsed)
            if weights is not None:
                bad_weights += [weights[b] for b in bad if b in weights]
                good_weights += [w for g, w in weights.items() if g not in bad]
        rows.append(
            {
                "letter": letter,
                "H": n_demos,
                "condition": condition,
                "method": method,
                "Et": float(np.mean(parts["Et"])),
                "Et clean": float(np.mean(parts["Et clean"])),
                "coverage 80 %": float(np.mean(parts["c80"])),
                "coverage 95 %": float(np.mean(parts["c95"])),
                "Winkler 95 %": float(np.mean(parts["W95"])),
                "fit [ms]": 1e3 * float(np.median(parts["fit"])),
                "weight of bad demos": float(np.mean(bad_weights))
                if bad_weights
                else np.nan,
                "min weight of other demos": float(np.min(good_weights))
                if good_weights
                else np.nan,
            }
        )
    return rows


def _with_ratios(table):
    """Et and Winkler relative to GMR on the same letter and condition, and Et
    relative to the same method's clean fit."""
    key = ["letter", "condition"]
    gmr = table.loc[table.method == "GMR", key + ["Et clean", "Winkler 95 %"]]
    joined = table.merge(gmr, on=key, how="left", suffixes=("", " GMR"))
    table = table.assign(
        **{
            "Et / GMR": (joined["Et clean"] / joined["Et clean GMR"]).to_numpy(),
            "Winkler / GMR": (
                joined["Winkler 95 %"] / joined["Winkler 95 % GMR"]
            ).to_numpy(),
        }
    )
    clean = table.loc[table.condition == "clean", ["letter", "method", "Et clean"]]
    joined = table.merge(
        clean, on=["letter", "method"], how="left", suffixes=("", " c")
    )
    own = (joined["Et clean"] / joined["Et clean c"]).to_numpy()
    return table.assign(**{"Et / own clean": own})


def summary(table):
    """Per condition and method: means over letters, and the worst letter."""
    grouped = table.groupby(["condition", "method"], sort=False)
    return pd.DataFrame(
        {
            "coverage 80 %": grouped["coverage 80 %"].mean(),
            "coverage 95 %": grouped["coverage 95 %"].mean(),
            "min cov 95 %": grouped["coverage 95 %"].min(),
            "max cov 95 %": grouped["coverage 95 %"].max(),
            "Winkler / GMR": grouped["Winkler / GMR"].mean(),
            "max Winkler / GMR": grouped["Winkler / GMR"].max(),
            "Et / GMR": grouped["Et / GMR"].mean(),
            "max Et / GMR": grouped["Et / GMR"].max(),
            "Et / own clean (median)": grouped["Et / own clean"].median(),
            "max Et / own clean": grouped["Et / own clean"].max(),
            "fit [ms]": grouped["fit [ms]"].median(),
        }
    )


def type2_versus_type1(table):
    """Et (clean and as recorded) of the T2FMPs over their type-1 variants."""
    rows = []
    pairs = [("T2FMP", "Type-1"), ("T2FMP (paper-exact)", "Type-1 (paper-exact)")]
    for condition in table.condition.unique():
        part = table[table.condition == condition].set_index(["letter", "method"])
        for two, one in pairs:
            if two not in part.index.levels[1] or one not in part.index.levels[1]:
                continue
            for column in ("Et", "Et clean"):
                ratio = (
                    part.xs(two, level="method")[column]
                    / part.xs(one, level="method")[column]
                )
                rows.append(
                    {
                        "condition": condition,
                        "pair": f"{two} / {one}",
                        "Et of": column,
                        "mean ratio": float(ratio.mean()),
                        "min ratio": float(ratio.min()),
                        "max ratio": float(ratio.max()),
                        "letters where type-2 is lower": int((ratio < 1.0).sum()),
                        "letters": int(ratio.size),
                    }
                )
    return pd.DataFrame(rows)


def fit_time_ratio(seed, repeat):
    """The default T2FMP's fit against GaussianMixture(8) on G, 12 demonstrations."""
    demos = load_letter("G", 12, seed=seed)
    joint = np.c_[demos.X, demos.y]
    model = Type2FuzzyRegressor(N_COMPONENTS, random_state=seed)
    mixture = GaussianMixture(N_COMPONENTS, covariance_type="full", random_state=seed)
    ours, theirs = [], []
    for _ in range(repeat):  # alternated, so that both see the same machine load
        ours.append(
            time_callable(
                lambda: model.fit(demos.X, demos.y, groups=demos.groups), repeat=3
            ).median
        )
        theirs.append(time_callable(lambda: mixture.fit(joint), repeat=3).median)
    return pd.DataFrame(
        {
            "T2FMP fit [ms]": [1e3 * float(np.median(ours))],
            "GaussianMixture(8) fit [ms]": [1e3 * float(np.median(theirs))],
            "ratio": [float(np.median(ours) / np.median(theirs))],
        },
        index=pd.Index([demos.source], name="data"),
    )


def closed_form_check(letters, seed):
    """RMS of the closed-form leave-one-out residuals over those of full refits."""
    rows = []
    for index, letter in enumerate(letters):
        demos = load_letter(letter, 7 + index % 4, seed=seed)
        X, y, groups = demos.X, demos.y, demos.groups
        refit = np.empty_like(y)
        for held in np.unique(groups):
            train = groups != held
            model = Type2FuzzyRegressor(
                N_COMPONENTS, random_state=seed, robust_threshold=None
            )
            model.fit(X[train], y[train], groups=groups[train])
            refit[~train] = y[~train] - model.predict(X[~train])
        full = Type2FuzzyRegressor(
            N_COMPONENTS, random_state=seed, robust_threshold=None
        ).fit(X, y, groups=groups)
        closed = leave_one_out_residuals(full, X, y, groups)
        rows.append(
            {
                "letter": letter,
                "H": int(np.unique(groups).size),
                "RMS closed form / RMS refit": float(
                    np.sqrt(np.mean(closed**2) / np.mean(refit**2))
                ),
            }
        )
    return pd.DataFrame(rows).set_index("letter")


def targets(table, timing):
    """The issue's targets against the measurements of this run."""
    default = table[table.method == "T2FMP"]
    clean = default[default.condition == "clean"]
    bad = default[default.condition == "1 bad"]
    rows = [
        (
            "coverage 95 % averaged over shapes (clean)",
            clean["coverage 95 %"].mean(),
            "0.93-0.97",
            0.93 <= clean["coverage 95 %"].mean() <= 0.97,
        ),
        (
            "coverage 95 % on every shape (clean), lowest",
            clean["coverage 95 %"].min(),
            ">= 0.88",
            clean["coverage 95 %"].min() >= 0.88,
        ),
        (
            "coverage 95 % on every shape (clean), highest",
            clean["coverage 95 %"].max(),
            "<= 0.995",
            clean["coverage 95 %"].max() <= 0.995,
        ),
        (
            "coverage 80 % averaged over shapes (clean)",
            clean["coverage 80 %"].mean(),
            "0.77-0.83",
            0.77 <= clean["coverage 80 %"].mean() <= 0.83,
        ),
        (
            "Winkler 95 % / GMR averaged (clean)",
            clean["Winkler / GMR"].mean(),
            "<= 0.95",
            clean["Winkler / GMR"].mean() <= 0.95,
        ),
        (
            "Winkler 95 % / GMR worst shape (clean)",
            clean["Winkler / GMR"].max(),
            "<= 1.05",
            clean["Winkler / GMR"].max() <= 1.05,
        ),
        (
            "one bad demo: Et / clean fit, median",
            bad["Et / own clean"].median(),
            "<= 1.03",
            bad["Et / own clean"].median() <= 1.03,
        ),
        (
            "one bad demo: Et / clean fit, worst shape",
            bad["Et / own clean"].max(),
            "<= 1.08",
            bad["Et / own clean"].max() <= 1.08,
        ),
        (
            "clean: Et / GMR worst shape",
            clean["Et / GMR"].max(),
            "<= 1",
            clean["Et / GMR"].max() <= 1.0,
        ),
        (
            "fit / GaussianMixture(8)",
            float(timing["ratio"].iloc[0]),
            "<= 0.4",
            float(timing["ratio"].iloc[0]) <= 0.4,
        ),
    ]
    if bad.empty:
        rows = [row for row in rows if "bad" not in row[0]]
    return pd.DataFrame(rows, columns=["target", "measured", "limit", "met"]).set_index(
        "target"
    )


def main(args):
    letters = QUICK_LETTERS if args.quick else LETTERS
    conditions = QUICK_CONDITIONS if args.quick else list(CONDITIONS)
    methods = QUICK_METHODS if args.quick else list(METHODS)
    rows = []
    jobs = [(i, letter, c) for c in conditions for i, letter in enumerate(letters)]
    for index, letter, condition in progress(jobs, "letter x condition"):
        rows += evaluate_letter(
            letter, index, condition, methods, args.seed, args.quick
        )
    table = _with_ratios(pd.DataFrame(rows))
    timing = fit_time_ratio(args.seed, 2 if args.quick else 7)
    check = closed_form_check(letters[:1] if args.quick else letters[:4], args.seed)
    sources = sorted(
        {load_letter(letter, 7).source.split(" ")[0] for letter in letters}
    )
    writer = ResultsWriter.from_args(
        args,
        "bench_uncertainty",
        "Uncertainty and robustness: the band on held-out demonstrations",
        notes=__doc__.split("\n\n", 1)[1]
        + "\n\nData: "
        + ", ".join(sources)
        + " letters. "
        + threads_note(),
    )
    writer.add_table(targets(table, timing), heading="Targets")
    writer.add_table(summary(table), heading="Summary: means over letters")
    writer.add_table(
        type2_versus_type1(table),
        heading="Type-2 against type-1 (the paper's Table V direction)",
        notes="Ratios below 1: the type-2 model's held-out Et is lower.",
    )
    writer.add_table(
        table[table.method == "T2FMP"][
            ["letter", "condition", "weight of bad demos", "min weight of other demos"]
        ].set_index(["letter", "condition"]),
        heading="Robust weights of the default T2FMP",
        notes="Mean weight of the bad demonstrations over the folds, and the "
        "smallest weight of a consistent one.",
    )
    writer.add_table(timing, heading="Fit time against GaussianMixture, same run")
    writer.add_table(
        check,
        heading="Closed-form leave-one-out residuals against full refits",
        notes="The band is calibrated on residuals of the model identified without "
        "each demonstration, antecedents fixed (no refit); the refits re-cluster.",
    )
    writer.add_table(
        table.set_index(["condition", "letter", "method"]),
        heading="Every letter, condition and method",
    )
    writer.write()


if __name__ == "__main__":
    run_main(main)
