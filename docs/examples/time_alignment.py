"""Time alignment of re-timed demonstrations
==========================================

Demonstrations of different lengths and speeds, learnt on raw time stamps and
aligned in time.

Twelve demonstrations of the letter G, each re-timed (140 to 320 samples at
100 Hz, the speed varying along the stroke); eight are learnt, four held out.
GMR and the T2FMP are fitted on the raw time stamps and on the demonstrations
aligned by dynamic time warping (``align_demonstrations``, and
``Type2FuzzyRegressor(time_alignment="dtw")``); the shape error of each learnt
path against the held-out demonstrations' mean path is printed, with the
refinement test of the aligned T2FMP (the warps are monotone C² splines, not the
staircase of the raw DTW path). Needs the ``alignment`` extra (dtaidistance);
runs in a few seconds.

Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib installed) to also draw the paths.
"""

import os

import numpy as np

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.alignment import align_demonstrations
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.datasets import make_letter_demos, make_retimed_demos
from t2fmp_sklearn.metrics import demonstration_mean, refinement_test, shape_error

N_TRAIN = 8


def learn(X, y, groups):
    """The four fits, each with the time range it runs on."""
    aligned = align_demonstrations(X, y, groups)
    axis = aligned.X[aligned.groups == aligned.reference]
    t2fmp = Type2FuzzyRegressor(8, time_alignment="dtw", random_state=0)
    return aligned, {
        "GMR, raw time": (GMRRegressor(8, random_state=0).fit(X, y), X),
        "T2FMP, raw time": (
            Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups),
            X,
        ),
        "GMR, aligned": (
            GMRRegressor(8, random_state=0).fit(aligned.X, aligned.y),
            axis,
        ),
        "T2FMP, time_alignment='dtw'": (t2fmp.fit(X, y, groups=groups), axis),
    }


def report(fits, mean_path):
    """Print the shape error of every fit; return the learnt paths."""
    paths = {}
    for name, (model, inputs) in fits.items():
        t = np.linspace(inputs.min(), inputs.max(), 400)[:, None]
        paths[name] = model.predict(t)
        print(f"{name:28s} shape error {shape_error(paths[name], mean_path):.3f}")
    return paths


def smoothness(fits):
    """Refinement test of the aligned T2FMP: C², its steps shrink about 4x."""
    model, axis = fits["T2FMP, time_alignment='dtw'"]
    test = refinement_test(model.predict, axis.min(), axis.max(), n_points=1000)
    print(
        f"aligned T2FMP: velocity and acceleration steps shrink "
        f"{test.velocity_ratio:.2f}x and {test.acceleration_ratio:.2f}x on 4x points"
    )


def plot(y, groups, paths):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 6))
    for h in range(N_TRAIN):
        ax.plot(*y[groups == h].T, color="0.8", lw=0.8)
    for name, path in paths.items():
        ax.plot(*path.T, lw=2, label=name)
    ax.set(aspect="equal", title="Re-timed demonstrations of G")
    ax.legend(loc="lower left", fontsize=8)
    plt.show()


if __name__ == "__main__":
    X, y, groups = make_retimed_demos("G", n_demos=12, random_state=0)
    _, y_sync, g_sync = make_letter_demos("G", n_demos=12, random_state=0)
    mean_path = demonstration_mean(y_sync[g_sync >= N_TRAIN], g_sync[g_sync >= N_TRAIN])
    train = groups < N_TRAIN
    print("lengths:", np.bincount(groups[train]).tolist())
    aligned, fits = learn(X[train], y[train], groups[train])
    paths = report(fits, mean_path)
    smoothness(fits)
    if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('plotting skipped: pip install "t2fmp-sklearn[plot]"')
        else:
            plot(y[train], groups[train], paths)
