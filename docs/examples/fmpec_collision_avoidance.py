"""Collision avoidance with FMPEC
==============================

Bend a learned trajectory around a point cloud.

Learns a T2FMP from five noisy demonstrations, finds with
:class:`~t2fmp_sklearn.environment.EnvironmentClassifier` (Eq. (29)) where its
reproduction enters the collision area of a point cloud, and regulates it with
:class:`~t2fmp_sklearn.environment.FMPEC` (Algorithm 3 of the paper): by default
the least change of the learnt T2FMP that clears the obstacle, with and without
Step D (keep the shape), and, for comparison, the paper's Step C:

- 2-D: the letter G crossing a thick C (non-convex) with 10 % outliers, every
  mode (origin and anchor at the start);
- 3-D: a bent line through a torus, pushed towards a sensor above it, without
  Step D (a copy of a line scaled about its start cannot pass an obstacle that
  lies between its start and its end).

Prints one line per scene and mode: iterations, whether the whole path is
certified free (between its evaluation inputs too), its certified min Γ (>= 1:
free), its clearance (``signed_clearance``: the smallest distance to the shape's
points, the outliers excluded, of a path free by Γ; minus the penetration depth of a
colliding path, as the original's), how far the learnt path moved where it is
clearly free (at least a fifth of its width from the shape, in % of the width; a
scaled copy with Step D moves everywhere) and the time of ``FMPEC.fit`` (T2FMP
included). Runs in a few seconds with no arguments and needs no data files.

Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib installed) to also draw the 2-D
scene: the cloud, the boundary Γ = 1 and the trajectories.
"""

import os
import time
import warnings

import numpy as np
from scipy.spatial import cKDTree

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_point_cloud
from t2fmp_sklearn.environment import FMPEC, EnvironmentClassifier, signed_clearance

#: Modes: label -> FMPEC parameters.
MODES = {
    "FMPEC": {},
    "FMPEC+D": {"keep_shape": True},
    "paper": {"regulation": "paper"},
}


def letter_scene():
    """Letter G (unit size) and a C with outliers across its upper-left part."""
    X, y, groups = make_letter_demos("G", n_demos=5, n_points=300, random_state=0)
    y = y / 10.0
    cloud, inliers = make_point_cloud(
        "c", 2000, outlier_fraction=0.1, random_state=0, return_inlier_mask=True
    )
    cloud = np.array([-0.7, 0.5]) + 0.25 * cloud
    return X, y, groups, cloud, cloud[inliers], None  # origin: the start


def torus_scene():
    """A bent 3-D line through a torus, and a sensor above the torus."""
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 300)
    demos = [
        np.c_[4 * t - 2, 0.3 + 0.2 * t + 0.1 * np.sin(np.pi * t), 0 * t]
        + 0.03 * rng.standard_normal(3)
        for _ in range(5)
    ]
    X, y = np.tile(t, 5)[:, None], np.concatenate(demos)
    cloud = 0.7 * make_point_cloud("torus", 3000, random_state=0)
    return X, y, np.repeat(np.arange(5), 300), cloud, cloud, np.array([0, -1.5, 0.8])


def free_part_moved(learnt, regulated, clean):
    """Largest move where the learnt path is a fifth of its width from the shape,
    in % of the width."""
    width = np.ptp(learnt, axis=0).max()
    free = cKDTree(clean).query(learnt)[0] >= 0.2 * width
    return 100 * np.linalg.norm(regulated - learnt, axis=1)[free].max() / width


def regulate(name, scene, modes=tuple(MODES)):
    """Fit the environment, then FMPEC in each mode; print one row per mode."""
    X, y, groups, cloud, clean, origin = scene
    env = EnvironmentClassifier(n_clusters=20, gain=2.0, random_state=0).fit(cloud)
    dense = np.linspace(X.min(), X.max(), 2001)[:, None]
    results, learnt = {}, None
    for mode in modes:
        fmpec = FMPEC(
            Type2FuzzyRegressor(n_clusters=8, random_state=0),
            env,
            origin=origin,
            **MODES[mode],
        )
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # converged_ is printed instead
            fmpec.fit(X, y, groups=groups)
        elapsed = time.perf_counter() - start
        if learnt is None:  # the user's T2FMP, kept by the default regulation
            learnt = fmpec.original_estimator_.predict(dense)
            print(
                f"{name:7s} {'original':>8s} {'':>5s} {'':>5s} "
                f"{env.score_samples(learnt).min():6.2f} "
                f"{signed_clearance(env, learnt, clean):9.3f}"
            )
        path = fmpec.predict(dense)
        print(
            f"{name:7s} {mode:>8s} {fmpec.n_iter_:5d} {fmpec.converged_!s:>5s} "
            f"{fmpec.min_score_:6.2f} {signed_clearance(env, path, clean):9.3f} "
            f"{free_part_moved(learnt, path, clean):8.2f} {1e3 * elapsed:7.0f}"
        )
        results[mode] = fmpec
    return env, cloud, results


def plot(env, cloud, results):
    """The 2-D scene: cloud, boundary Γ = 1, original and regulated trajectories."""
    import matplotlib.pyplot as plt

    xx, yy = np.meshgrid(np.linspace(-1.3, 1.1, 250), np.linspace(-1.2, 1.1, 250))
    gamma = env.score_samples(np.c_[xx.ravel(), yy.ravel()]).reshape(xx.shape)
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.scatter(*cloud.T, s=1, c="c")
    ax.contour(xx, yy, gamma, levels=[1.0], colors="black")
    ax.plot(*results["FMPEC"].original_trajectory_.T, "k", label="learnt T2FMP")
    ax.plot(*results["FMPEC"].trajectory_.T, color="orange", label="FMPEC")
    ax.plot(*results["FMPEC+D"].trajectory_.T, "r", label="FMPEC + Step D")
    ax.plot(*results["paper"].trajectory_.T, color="purple", label="paper's Step C")
    ax.set(aspect="equal", title="Collision avoidance (Γ = 1 in black)")
    ax.legend(loc="lower left")
    plt.show()


if __name__ == "__main__":
    print(
        f"{'scene':7s} {'mode':>8s} {'iter':>5s} {'free':>5s} {'min Γ':>6s} "
        f"{'clearance':>9s} {'moved%':>8s} {'time[ms]':>7s}"
    )
    fitted = regulate("letter", letter_scene())
    regulate("torus", torus_scene(), modes=("FMPEC",))
    if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('plotting skipped: pip install "t2fmp-sklearn[plot]"')
        else:
            plot(*fitted)
