"""The divergence-smoothness trade of via-point modulation: sweeps and fronts.

Each method is modulated through the same via-points with a sweep of the knobs that
trade divergence for smoothness: the T2FMP's ``smoothing`` (``via_coef="smooth"``)
and ``via_width`` (``via_coef="global"``), its number of rules (refitted, the
counterpart of a kernel width) and a smaller fuzzifier under crisp via rules; KMP's
kernel parameter ``γ`` (refitted at each
value, as a multiple of its data-scaled default); ProMP's via-point variance (a
multiple of the squared extent). Each setting gives one point (Em,
RMS jerk); a method's front is its set of points that no other point of the same
method beats in both.

Two jerks: that of the modulated trajectory (as a robot executes it), and that of
the change, the modulated minus the method's own learned trajectory (what the
modulation adds). The first also holds the learned trajectory's own jerk, which a
wide KMP kernel lowers by blurring the letter itself; the second compares the
modulations alone.

A front *dominates* another when every point of the other is matched or beaten in
both coordinates by some point of the first (weak Pareto dominance of the sets).
Only settings that pass through the via-points (within :data:`EXACT` of the extent)
enter the fronts: a ProMP with a via-point variance above 0 diverges less because it
misses them. A method may reach lower Em than the T2FMP does at any setting; the
share of its front dominated *within the T2FMP's range of Em* says how the two
compare where both have settings.
"""

import numpy as np
import pandas as pd
from sklearn.base import clone

from t2fmp_sklearn import GKClustering
from t2fmp_sklearn.metrics import modulation_error, rms_jerk

#: T2FMP settings: name -> modulator parameters (the default marked).
T2FMP_SWEEP = {
    "smooth, smoothing=0": {"via_coef": "smooth", "smoothing": 0.0},
    "smooth, smoothing=0.01": {"via_coef": "smooth", "smoothing": 0.01},
    "smooth, smoothing=0.03": {"via_coef": "smooth", "smoothing": 0.03},
    "smooth, smoothing=0.1 (default)": {"via_coef": "smooth", "smoothing": 0.1},
    "smooth, smoothing=0.3": {"via_coef": "smooth", "smoothing": 0.3},
    "smooth, smoothing=1": {"via_coef": "smooth", "smoothing": 1.0},
    "smooth, smoothing=3": {"via_coef": "smooth", "smoothing": 3.0},
    "smooth, smoothing=10": {"via_coef": "smooth", "smoothing": 10.0},
    "global, via_width=0.25": {"via_coef": "global", "via_width": 0.25},
    "global, via_width=0.5": {"via_coef": "global", "via_width": 0.5},
    "global, via_width=1": {"via_coef": "global", "via_width": 1.0},
    "global, via_width=2": {"via_coef": "global", "via_width": 2.0},
}
T2FMP_DEFAULT = "smooth, smoothing=0.1 (default)"

#: Rule counts of the refitted T2FMP (the default's is the benchmark's), each
#: modulated with these ``smoothing`` values: the rules' width is the T2FMP's
#: counterpart of KMP's kernel width.
T2FMP_RULES = (4, 6, 14, 20, 28, 40)
T2FMP_RULE_SMOOTHING = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
#: The smaller sweep of ``--quick``.
QUICK_RULES = (6, 20)
QUICK_RULE_SMOOTHING = (0.0, 0.1, 1.0)

#: Fuzzifiers below the default 2 (lighter tails of the memberships), refitted, with
#: the crisp via rules of ``via_coef="global"`` at these widths.
T2FMP_FUZZIFIERS = (1.5,)
T2FMP_FUZZIFIER_WIDTHS = (0.25, 0.5, 1.0)

#: Largest via-point error, relative to the extent, of a setting on a front.
EXACT = 1e-4

#: KMP's γ as multiples of its data-scaled default.
KMP_GAMMA_FACTORS = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)

#: ProMP's via-point variance as multiples of the squared extent.
PROMP_VARIANCES = (0.0, 1e-5, 1e-4, 1e-3, 1e-2)


def front_mask(points):
    """Which points no other point beats in both coordinates (lower is better).

    Parameters
    ----------
    points : ndarray of shape (n, 2)

    Returns
    -------
    mask : ndarray of shape (n,) of bool
    """
    a, b = points[:, None, :], points[None, :, :]
    beaten = np.all(b <= a, axis=2) & np.any(b < a, axis=2)  # [i, j]: j beats i
    return ~beaten.any(axis=1)


def _beaten_by(points, i):
    """Which points beat point ``i`` in both coordinates."""
    return np.all(points <= points[i], axis=1) & np.any(points < points[i], axis=1)


def dominated_fraction(ours, theirs):
    """Fraction of the points ``theirs`` that some point of ``ours`` matches or
    beats in both coordinates."""
    covered = np.all(ours[:, None, :] <= theirs[None, :, :], axis=2).any(axis=0)
    return float(covered.mean())


#: The two fronts: name -> the jerk column they plot against Em.
JERKS = {"trajectory": "RMS jerk", "change": "change RMS jerk"}


def _point(learned, modulated, times, fine):
    """Em against the method's own learned path, the RMS jerks on ``fine``."""
    em = modulation_error(learned.predict(times), modulated.predict(times))
    path = modulated.predict(fine[:, None])
    change = path - learned.predict(fine[:, None])
    return em, rms_jerk(path, fine), rms_jerk(change, fine)


def sweep_rows(fitted, X, y, groups, via, extent, quick=False):
    """One row per (method, setting): Em, RMS jerk, via error.

    Parameters
    ----------
    fitted : dict
        ``"T2FMP"`` (a fitted TrajectoryModulator), ``"KMP"`` and ``"ProMP"``
        (fitted baselines), as :func:`bench_modulation.letter_case` fits them.
    X, y, groups : the demonstrations of the letter.
    via : tuple (inputs, outputs)
    extent : float
    quick : bool, default=False
        The smaller sweep of the rule counts.

    Returns
    -------
    rows : list of dict
    """
    times = np.unique(X)[:, None]
    fine = np.linspace(times.min(), times.max(), 8000)
    rows = []

    def add(method, setting, learned, modulated, value):
        em, jerk, change = _point(learned, modulated, times, fine)
        gap = np.max(np.abs(modulated.predict(via[0]) - via[1])) / extent
        rows.append(
            {
                "method": method,
                "setting": setting,
                "knob": value,
                "Em": em,
                "RMS jerk": jerk,
                "change RMS jerk": change,
                "via error / extent": float(gap),
            }
        )

    base = fitted["T2FMP"]
    defaults = base.get_params(deep=False)
    for setting, params in T2FMP_SWEEP.items():
        modulated = base.set_params(**params).modulate(*via)
        base.set_params(**defaults)
        value = params.get("smoothing", params.get("via_width"))
        add("T2FMP", setting, base.estimator_, modulated, value)
    rule_counts, smoothings = (
        (QUICK_RULES, QUICK_RULE_SMOOTHING)
        if quick
        else (T2FMP_RULES, T2FMP_RULE_SMOOTHING)
    )
    for n_rules in rule_counts:
        refit = clone(base).set_params(estimator__n_clusters=n_rules)
        refit.fit(X, y, groups=groups)
        for smoothing in smoothings:
            modulated = refit.set_params(smoothing=smoothing).modulate(*via)
            setting = f"{n_rules} rules, smoothing={smoothing:g}"
            add("T2FMP", setting, refit.estimator_, modulated, smoothing)
    for fuzzifier in () if quick else T2FMP_FUZZIFIERS:
        refit = clone(base).set_params(
            estimator__clusterer=GKClustering(fuzzifier=fuzzifier, tol=1e-2)
        )
        refit.fit(X, y, groups=groups)
        for width in T2FMP_FUZZIFIER_WIDTHS:
            modulated = refit.set_params(via_coef="global", via_width=width).modulate(
                *via
            )
            setting = f"m={fuzzifier:g}, global, via_width={width:g}"
            add("T2FMP", setting, refit.estimator_, modulated, width)
    kmp = fitted["KMP"]
    for factor in KMP_GAMMA_FACTORS:
        refit = clone(kmp).set_params(gamma=factor * kmp.gamma_).fit(X, y)
        add("KMP", f"γ = {factor:g} x default", refit, refit.modulate(*via), factor)
    promp = fitted["ProMP"]
    for variance in PROMP_VARIANCES:
        modulated = promp.modulate(*via, via_covariance=variance * extent**2)
        add("ProMP", f"via variance {variance:g} extent²", promp, modulated, variance)
    return rows


def front_summary(rows, jerk="change RMS jerk"):
    """Per letter: the fronts, whether the T2FMP's dominates, where the default is.

    Parameters
    ----------
    rows : DataFrame
        :func:`sweep_rows` of every letter, with ``source`` and ``letter``.
    jerk : str, default="change RMS jerk"
        The column set against Em (one of :data:`JERKS`).

    Returns
    -------
    summary : DataFrame
        Indexed by (source, letter).
    """
    out = []
    exact = rows[rows["via error / extent"] <= EXACT]
    for (source, letter), group in exact.groupby(["source", "letter"], sort=False):
        points = {
            method: part[["Em", jerk]].to_numpy()
            for method, part in group.groupby("method", sort=False)
        }
        fronts = {m: p[front_mask(p)] for m, p in points.items()}
        t2fmp = group[group.method == "T2FMP"].reset_index(drop=True)
        on_front = front_mask(points["T2FMP"])
        default = int(np.flatnonzero(t2fmp.setting == T2FMP_DEFAULT)[0])
        reach = fronts["T2FMP"][:, 0].min()
        entry = {"source": source, "letter": letter}
        for other in ("KMP", "ProMP"):
            if other not in fronts:
                continue
            theirs = fronts[other]
            share = dominated_fraction(fronts["T2FMP"], theirs)
            entry[f"{other} front dominated (share)"] = share
            entry[f"T2FMP dominates {other}"] = share == 1.0
            within = theirs[theirs[:, 0] >= reach]
            entry[f"{other}: share within T2FMP's Em range"] = (
                dominated_fraction(fronts["T2FMP"], within) if len(within) else np.nan
            )
        entry["T2FMP's lowest Em"] = reach
        if "KMP" in fronts:
            entry["KMP's lowest Em"] = fronts["KMP"][:, 0].min()
        # The default among the modulation settings of its own primitive (the
        # knobs of TrajectoryModulator), and among every setting (other rule
        # counts included).
        own = t2fmp.setting.isin(list(T2FMP_SWEEP)).to_numpy()
        own_front = front_mask(points["T2FMP"][own])
        entry["default on its primitive's front"] = bool(
            own_front[int(np.flatnonzero(t2fmp.setting[own] == T2FMP_DEFAULT)[0])]
        )
        entry["default on T2FMP front"] = bool(on_front[default])
        entry["T2FMP settings on its front"] = f"{on_front.sum()} of {on_front.size}"
        if not on_front[default]:
            beaten = _beaten_by(points["T2FMP"], default)
            entry["default beaten by"] = ", ".join(t2fmp.setting[beaten])
        else:
            entry["default beaten by"] = "-"
        out.append(entry)
    return pd.DataFrame(out).set_index(["source", "letter"])


def plot_fronts(rows, path, jerk="change RMS jerk"):
    """Em against a jerk per letter, every setting and each method's front."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    cases = list(rows.groupby(["source", "letter"], sort=False))
    n_cols = min(len(cases), 6)
    n_rows = -(-len(cases) // n_cols)
    fig, axes = plt.subplots(
        n_rows, n_cols, figsize=(3.2 * n_cols, 3.0 * n_rows), squeeze=False
    )
    styles = {"T2FMP": "tab:red", "KMP": "tab:blue", "ProMP": "tab:green"}
    for ax, ((source, letter), group) in zip(axes.ravel(), cases, strict=False):
        for method, part in group.groupby("method", sort=False):
            p = part[["Em", jerk]].to_numpy()
            ax.plot(*p.T, "o", ms=3, color=styles[method], alpha=0.4)
            exact = p[part["via error / extent"].to_numpy() <= EXACT]
            front = exact[front_mask(exact)]
            front = front[np.argsort(front[:, 0])]
            ax.plot(*front.T, "-", color=styles[method], label=method)
            if method == "T2FMP":
                default = part[part.setting == T2FMP_DEFAULT][["Em", jerk]]
                ax.plot(*default.to_numpy().T, "*", ms=11, color="k")
        ax.set(
            xscale="log",
            yscale="log",
            xlabel="Em",
            ylabel=jerk,
            title=f"{letter} ({source.split()[0]})",
        )
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    for ax in axes.ravel()[len(cases) :]:
        ax.set_visible(False)
    axes[0, 0].legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
