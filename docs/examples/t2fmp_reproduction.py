"""Reproducing a letter
====================

The T2FMP, its type-1 variant and the paper-exact identification on one letter.

Fits the three on 12 embedded demonstrations of the letter A and prints Et (mean
distance to the demonstrations) and St (smoothness), with the pointwise geometric
median of the demonstrations as the smallest Et any trajectory can have.
"""

import os

import pandas as pd

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import demonstration_median, smoothness, trajectory_error

X, y, groups = make_letter_demos("A", n_demos=12, random_state=0)
t = X[groups == 0]
variants = {
    "T2FMP": {},
    "Type-1": {"membership_spread": 0.0, "output_spread": False},
    "T2FMP (paper-exact)": {"antecedent": "paper", "consequent": "local"},
}
rows = {}
for name, params in variants.items():
    model = Type2FuzzyRegressor(n_clusters=8, random_state=0, **params)
    trajectory = model.fit(X, y, groups=groups).predict(t)
    rows[name] = {
        "Et": trajectory_error(y, trajectory, groups=groups),
        "St": smoothness(trajectory),
    }
median = demonstration_median(y, groups)
rows["Et floor (pointwise median)"] = {
    "Et": trajectory_error(y, median, groups=groups),
    "St": smoothness(median),
}
print(pd.DataFrame(rows).T.round(4).to_string())

if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
    import matplotlib.pyplot as plt

    model = Type2FuzzyRegressor(n_clusters=8, random_state=0).fit(X, y, groups=groups)
    trajectory = model.predict(t)
    for h in range(12):
        plt.plot(*y[groups == h].T, color="0.8")
    plt.plot(*trajectory.T, "r", lw=2)
    plt.axis("equal")
    plt.show()
