"""G-K clustering of letter demonstrations
=======================================

The clusters follow the trajectory segments.

Fits `GKClustering` on (t, x) pairs of 12 embedded demonstrations of the letter G and
prints, for each cluster, its centre and the spread along its main axes: elongated
clusters (major std much larger than minor std) are the straight pieces of the
trajectory that the T2FMP will describe with one linear local model each.
"""

import os

import numpy as np
import pandas as pd

from t2fmp_sklearn import GKClustering
from t2fmp_sklearn.datasets import make_letter_demos

X, y, groups = make_letter_demos("G", n_demos=12, random_state=0)
data = np.c_[X[:, 0], y[:, 0]]
gk = GKClustering(n_clusters=8, random_state=0).fit(data)

spread = np.sqrt(np.linalg.eigvalsh(gk.covariances_))
table = pd.DataFrame(
    {
        "t": gk.cluster_centers_[:, 0],
        "x": gk.cluster_centers_[:, 1],
        "major std": spread[:, 1],
        "minor std": spread[:, 0],
    }
)
print(table.round(3).to_string())
print(f"iterations: {gk.n_iter_}, converged: {gk.converged_}, J = {gk.objective_:.4g}")

if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
    import matplotlib.pyplot as plt

    plt.scatter(data[:, 0], data[:, 1], c=gk.labels_, s=3, cmap="tab10")
    plt.plot(*gk.cluster_centers_.T, "k*")
    plt.xlabel("t [s]")
    plt.ylabel("x")
    plt.show()
