"""A band that means what it says, and a bad demonstration
=======================================================

``predict(X, return_std=True)`` returns a calibrated standard deviation: held-out
demonstrations fall within ``±1.96σ`` about 95 % of the time. This example checks
it leave-one-demonstration-out on an embedded letter, beside Eq. (19) as printed
(``band="paper"``), then spoils one demonstration with a slow drift and shows the
robust identification recognising it (``demonstration_weights_``).

The interval (Winkler) score charges a band's width and every miss. On this embedded
letter the wider band of Eq. (19) over-covers and still scores better; on the real
letters of ``benchmarks/bench_uncertainty.py`` it scores 1.10x GMR's where the
calibrated band scores 1.01x (``benchmarks/results/bench_uncertainty.md``).
"""

import os
import warnings

import numpy as np
import pandas as pd

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import band_coverage, trajectory_error, winkler_score

X, y, groups = make_letter_demos("S", n_demos=10, random_state=0)


def held_out(**params):
    """Coverage at 80 % and 95 %, interval score and Et on held-out demos."""
    measures = []
    for held in np.unique(groups):
        train = groups != held
        model = Type2FuzzyRegressor(8, random_state=0, **params)
        model.fit(X[train], y[train], groups=groups[train])
        mean, std = model.predict(X[~train], return_std=True)
        measures.append(
            [
                band_coverage(y[~train], mean, std, level=0.8),
                band_coverage(y[~train], mean, std, level=0.95),
                winkler_score(y[~train], mean, std),
                trajectory_error(y[~train], mean),
            ]
        )
    return np.mean(measures, axis=0)


columns = ["covered 80 %", "covered 95 %", "Winkler 95 %", "held-out Et"]
table = pd.DataFrame(
    {
        "calibrated (default)": held_out(),
        "Eq. (19) as printed": held_out(band="paper"),
    },
    index=columns,
).T
print(table.round(3).to_string())

# %%
# A slow drift of 30 % of the letter's extent on demonstration 3. Its weight falls
# (a demonstration whose weight falls under 0.1 is also named in a warning), and
# the reproduction stays closer to the nine consistent ones.
extent = np.ptp(y, axis=0).max()
drifted = y.copy()
rows = groups == 3
drifted[rows] += 0.3 * extent * np.linspace(0, 1, rows.sum())[:, None] * [0.6, 0.8]
with warnings.catch_warnings():
    warnings.simplefilter("ignore", UserWarning)
    robust = Type2FuzzyRegressor(8, random_state=0).fit(X, drifted, groups=groups)
plain = Type2FuzzyRegressor(8, random_state=0, robust_threshold=None)
plain.fit(X, drifted, groups=groups)
consistent = groups != 3
t = X[groups == 0]
print("demonstration weights:", robust.demonstration_weights_.round(2))
for name, model in (("robust (default)", robust), ("every demo alike", plain)):
    error = trajectory_error(y[consistent], np.tile(model.predict(t), (9, 1)),
                             groups=groups[consistent])
    print(f"{name}: Et to the consistent demonstrations {error:.3f}")

if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
    import matplotlib.pyplot as plt

    model = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
    mean, std = model.predict(t, return_std=True)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for r, (ax, name) in enumerate(zip(axes, "xy", strict=True)):
        for h in np.unique(groups):
            ax.plot(t[:, 0], y[groups == h, r], color="0.8", lw=0.8)
        ax.fill_between(t[:, 0], mean[:, r] - 1.96 * std[:, r],
                        mean[:, r] + 1.96 * std[:, r], alpha=0.3, label="±1.96σ")
        ax.plot(t[:, 0], mean[:, r], "r", lw=2, label="T2FMP")
        ax.set(xlabel="t [s]", ylabel=name)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    plt.show()
