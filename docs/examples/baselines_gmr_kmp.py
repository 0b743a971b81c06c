"""Baselines: GMR and KMP
======================

Gaussian mixture regression and kernelized movement primitives.

Learns the letter G from twelve synthetic demonstrations with GMR and KMP
(8 components each, as in the T2FMP paper's comparison), scores both with the
trajectory error Et and the smoothness St, modulates the KMP through three
via-points (one with a free output), and superposes the modulated and the
original KMP with hand-set priorities. Runs in a few seconds with no arguments
and needs no data files.

Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib installed) to also draw the
trajectories.
"""

import os

import numpy as np

from t2fmp_sklearn.baselines import GMRRegressor, KMPRegressor, kmp_superpose
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import modulation_error, smoothness, trajectory_error

VIA_TIMES = np.array([[0.4], [1.0], [1.6]])
# NaN leaves that output free: at t = 1 only x is prescribed.
VIA_POINTS = np.array([[-8.0, 6.0], [0.0, np.nan], [6.0, -2.0]])


def reproduce(X, y, groups):
    """Fit both baselines and print Et and St of their trajectories."""
    times = X[groups == 0]
    gmr = GMRRegressor(n_components=8, random_state=0).fit(X, y, groups)
    kmp = KMPRegressor(n_components=8, random_state=0).fit(X, y, groups)
    trajectories = {}
    for name, model in (("GMR", gmr), ("KMP", kmp)):
        mean, std = model.predict(times, return_std=True)
        trajectories[name] = (mean, std)
        print(
            f"{name}: Et {trajectory_error(y, mean, groups=groups):.3f}, "
            f"St {smoothness(mean):.4f}, mean std {std.mean():.3f}"
        )
    return times, kmp, trajectories


def modulate(kmp, times):
    """Pass the KMP through the via-points and report how far it moved."""
    original = kmp.predict(times)
    moved = kmp.modulate(VIA_TIMES, VIA_POINTS)
    miss = np.nanmax(np.abs(moved.predict(VIA_TIMES) - VIA_POINTS))
    print(
        f"modulated KMP: {moved.reference_inputs_.shape[0]} reference points, "
        f"largest via-point miss {miss:.1e}, "
        f"Em {modulation_error(original, moved.predict(times)):.3f}"
    )
    unchanged = np.array_equal(kmp.predict(times), original)
    print(f"original KMP unchanged: {unchanged}")
    return moved


def superpose(moved, kmp, times):
    """Follow the modulated KMP until t = 0.8, the original after t = 1.2."""
    first = np.clip((1.2 - times[:, 0]) / 0.4, 0.0, 1.0)
    both = kmp_superpose([moved, kmp], np.column_stack([first, 1.0 - first]), times)
    fused = both.predict(times)
    early, late = times[:, 0] < 0.6, times[:, 0] > 1.4
    print(
        "superposed KMP: mean distance to the modulated one before t = 0.6: "
        f"{np.linalg.norm(fused - moved.predict(times), axis=1)[early].mean():.3f}, "
        "to the original after t = 1.4: "
        f"{np.linalg.norm(fused - kmp.predict(times), axis=1)[late].mean():.3f}"
    )
    return fused


def plot(y, groups, trajectories, moved, times, fused):
    """Draw demonstrations, reproductions with bands, modulation and superposition."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.3))
    for ax in axes:
        for h in np.unique(groups):
            ax.plot(*y[groups == h].T, color="0.8", lw=0.8)
        ax.set(aspect="equal")
    for (name, (mean, std)), color in zip(
        trajectories.items(), ("tab:blue", "tab:orange"), strict=True
    ):
        axes[0].plot(*mean.T, color=color, label=name)
        axes[0].fill_between(
            mean[:, 0],
            mean[:, 1] - std[:, 1],
            mean[:, 1] + std[:, 1],
            color=color,
            alpha=0.15,
        )
    axes[0].legend()
    axes[0].set(title="reproduction (±1 std in y)")
    axes[1].plot(*trajectories["KMP"][0].T, ":", color="tab:orange")
    axes[1].plot(*moved.predict(times).T, color="tab:orange")
    axes[1].plot(*VIA_POINTS[[0, 2]].T, "o", color="tab:red")
    axes[1].axvline(VIA_POINTS[1, 0], color="tab:red", lw=0.8)
    axes[1].set(title="KMP modulation (x only at t = 1)")
    axes[2].plot(*fused.T, color="tab:green")
    axes[2].set(title="KMP superposition")
    plt.show()


if __name__ == "__main__":
    X, y, groups = make_letter_demos("G", n_demos=12, random_state=0)
    times, kmp, trajectories = reproduce(X, y, groups)
    moved = modulate(kmp, times)
    fused = superpose(moved, kmp, times)
    if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('plotting skipped: pip install "t2fmp-sklearn[plot]"')
        else:
            plot(y, groups, trajectories, moved, times, fused)
