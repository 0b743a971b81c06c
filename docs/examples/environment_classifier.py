"""Environment classification
==========================

Tell collision from free space around point clouds.

Fits :class:`~t2fmp_sklearn.environment.EnvironmentClassifier` (Eqs. (26)-(29) of
the paper: 20 fuzzy clusters, gain 2) to a non-convex 2-D cloud (a thick C) and a
3-D surface (a torus), clean and with 10 % outliers, and compares its decisions
with the exact answer given by the distances to the clean cloud: positions inside
or touching the shape should be collision (-1), positions farther than a tenth of
the cloud's width should be free (+1). Prints one line per cloud. Runs in a few
seconds with no arguments and needs no data files.

Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib installed) to also draw the C, its
cluster centres and the boundary ``Γ = 1``.
"""

import os
import time

import numpy as np
from scipy.spatial import cKDTree

from t2fmp_sklearn.datasets import make_point_cloud
from t2fmp_sklearn.environment import EnvironmentClassifier


def queries_and_truth(clean, n_queries, rng):
    """Positions around the cloud and their distance to it, in units of its width."""
    low, high = clean.min(axis=0), clean.max(axis=0)
    width = np.max(high - low)
    queries = rng.uniform(
        low - 0.25 * width, high + 0.25 * width, (n_queries, clean.shape[1])
    )
    return queries, cKDTree(clean).query(queries)[0] / width


def classify(shape, outlier_fraction, rng):
    """Fit on one cloud, then score the decisions against the exact answer."""
    clean = make_point_cloud(shape, 5000, random_state=0)
    cloud = make_point_cloud(
        shape, 5000, outlier_fraction=outlier_fraction, random_state=0
    )
    queries, distance = queries_and_truth(clean, 10000, rng)
    start = time.perf_counter()
    env = EnvironmentClassifier(n_clusters=20, gain=2.0, random_state=0).fit(cloud)
    fit_time = time.perf_counter() - start
    start = time.perf_counter()
    labels = env.predict(queries)
    predict_time = time.perf_counter() - start
    near, far = distance <= 0.01, distance >= 0.1
    print(
        f"{shape:6s} {outlier_fraction:9.0%} {env.eta2_:9.4f} "
        f"{np.mean(labels[near] == -1):10.3f} {np.mean(labels[far] == 1):8.3f} "
        f"{1e3 * fit_time:7.0f} {1e3 * predict_time:11.1f}"
    )
    return env, cloud


def plot(env, cloud):
    """Draw a 2-D cloud, its cluster centres and the boundary Γ = 1."""
    import matplotlib.pyplot as plt

    grid = np.linspace(-1.6, 1.6, 300)
    xx, yy = np.meshgrid(grid, grid)
    gamma = env.score_samples(np.c_[xx.ravel(), yy.ravel()]).reshape(xx.shape)
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.scatter(*cloud.T, s=1, c="goldenrod", label="cloud")
    ax.contour(xx, yy, gamma, levels=[1.0], colors="black")
    ax.scatter(*env.cluster_centers_.T, marker="*", c="red", label="centres")
    ax.set(title="Γ = 1 (black): collision inside, free outside", aspect="equal")
    ax.legend(loc="upper right")
    plt.show()


if __name__ == "__main__":
    rng = np.random.default_rng(0)
    print("shape   outliers      η²   near→coll  far→free  fit[ms]  10k pos[ms]")
    fitted = {}
    for shape in ("c", "torus"):
        for fraction in (0.0, 0.1):
            fitted[shape, fraction] = classify(shape, fraction, rng)
    if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('plotting skipped: pip install "t2fmp-sklearn[plot]"')
        else:
            plot(*fitted["c", 0.1])
