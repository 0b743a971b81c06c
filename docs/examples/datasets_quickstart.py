"""Demonstrations and point clouds
===============================

A quickstart with the package's own demonstration data and point clouds.

Generates handwriting-like demonstrations of the letter G, shows the layout the
estimators expect (``X`` time, ``y`` positions, ``groups`` demonstration ids),
round-trips them through a CSV file, and builds a non-convex 3-D point cloud with
outliers. Runs in well under a second with no arguments and needs no data files.

Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib installed) to also draw the data.
"""

import os
import tempfile
from pathlib import Path

import numpy as np

from t2fmp_sklearn.datasets import (
    LETTERS,
    load_demonstrations,
    make_letter_demos,
    make_point_cloud,
)


def describe_letters():
    """Generate letter demonstrations and print their layout and variability."""
    X, y, groups = make_letter_demos("G", n_demos=8, random_state=0)
    n_demos = groups.max() + 1
    demos = y.reshape(n_demos, -1, 2)
    print(f"available letters: {''.join(LETTERS)}")
    print(f"letter G: X {X.shape}, y {y.shape}, groups {groups.shape}, {n_demos} demos")
    print(f"time grid: t[0] = {X[0, 0]:.2f}, dt = {X[1, 0] - X[0, 0]:.2f} s")
    spread = np.linalg.norm(demos.std(axis=0), axis=1)
    print(f"spread across demos: mean {spread.mean():.2f}, max {spread.max():.2f}")
    return X, y, groups


def csv_round_trip():
    """Write demonstrations as a long-format CSV and read them back."""
    frame = make_letter_demos(
        "A", n_demos=3, n_points=100, random_state=1, as_frame=True
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "letter_a.csv"
        frame.to_csv(path, index=False)
        X, y, groups = load_demonstrations(path)
    same = np.allclose(y, frame[["x", "y"]].to_numpy())
    print(f"CSV round trip of {len(frame)} rows, columns {list(frame.columns)}: {same}")


def describe_point_cloud():
    """Build a torus cloud with 5 % outliers and print its extent."""
    points, inliers = make_point_cloud(
        "torus",
        3000,
        outlier_fraction=0.05,
        noise=0.01,
        random_state=0,
        return_inlier_mask=True,
    )
    low, high = points[inliers].min(axis=0), points[inliers].max(axis=0)
    print(
        f"torus: {len(points)} points, {int((~inliers).sum())} outliers, "
        f"clean extent {np.round(low, 2)} .. {np.round(high, 2)}"
    )
    return points, inliers


def plot(X, y, groups, points, inliers):
    """Draw the demonstrations and the point cloud (needs matplotlib)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(9, 4))
    ax = fig.add_subplot(1, 2, 1)
    for h in np.unique(groups):
        ax.plot(*y[groups == h].T, lw=0.8)
    ax.set(title="make_letter_demos('G')", aspect="equal")
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    ax.scatter(*points[inliers].T, s=1)
    ax.scatter(*points[~inliers].T, s=3, c="red")
    ax.set(title="make_point_cloud('torus')")
    plt.show()


if __name__ == "__main__":
    X, y, groups = describe_letters()
    csv_round_trip()
    points, inliers = describe_point_cloud()
    if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('plotting skipped: pip install "t2fmp-sklearn[plot]"')
        else:
            plot(X, y, groups, points, inliers)
