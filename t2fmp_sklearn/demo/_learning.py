"""Demonstration sections: G-K clustering and the T2FMP reproduction (Table IV)."""

import time

import numpy as np
import pandas as pd

from ..baselines import GMRRegressor
from ..cluster import GKClustering
from ..datasets import make_letter_demos
from ..fuzzy import PAPER_PARAMETERS, Type2FuzzyRegressor
from ..metrics import (
    band_coverage,
    demonstration_median,
    refinement_test,
    rms_acceleration,
    rms_jerk,
    smoothness,
    trajectory_error,
)
from ._context import speed

#: The configurations of the reproduction section: the defaults, the type-1 model
#: (crisp memberships and coefficients), and the paper's printed identification.
REPRODUCTION_VARIANTS = {
    "T2FMP": {},
    "Type-1": {"membership_spread": 0.0, "output_spread": False},
    "T2FMP (paper-exact)": dict(PAPER_PARAMETERS),
    "Type-1 (paper-exact)": {
        **PAPER_PARAMETERS,
        "membership_spread": 0.0,
        "output_spread": False,
    },
}


def _ellipse(center, covariance, n_std=2.0, n_points=60):
    """Points of the ``n_std`` ellipse of a 2-D covariance."""
    eigenvalues, eigenvectors = np.linalg.eigh(covariance)
    angle = np.linspace(0.0, 2.0 * np.pi, n_points)
    circle = np.stack([np.cos(angle), np.sin(angle)])
    return center + (eigenvectors @ (n_std * np.sqrt(eigenvalues)[:, None] * circle)).T


def clustering_section(context):
    """G-K clustering of (t, x) pairs of embedded letter demonstrations."""
    X, y, groups = make_letter_demos(
        context.letter, n_demos=12, random_state=context.seed
    )
    data = np.c_[X[:, 0], y[:, 0]]
    start = time.perf_counter()
    gk = GKClustering(n_clusters=8, random_state=context.seed).fit(data)
    elapsed = time.perf_counter() - start
    spread = np.sqrt(np.linalg.eigvalsh(gk.covariances_))
    table = pd.DataFrame(
        {
            "centre t [s]": gk.cluster_centers_[:, 0],
            "centre x": gk.cluster_centers_[:, 1],
            "major std": spread[:, 1],
            "minor std": spread[:, 0],
            "share of samples": np.bincount(gk.labels_, minlength=8) / len(data),
        },
        index=pd.Index(range(8), name="cluster"),
    )
    notes = (
        f"{len(np.unique(groups))} demonstrations x {len(data) // 12} points of letter "
        f"{context.letter}, 8 clusters: fitted in {1e3 * elapsed:.1f} ms, "
        f"{gk.n_iter_} iterations, converged={gk.converged_}, J={gk.objective_:.4g}."
    )

    def draw(plt):
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.scatter(data[:, 0], data[:, 1], c=gk.labels_, s=3, cmap="tab10")
        for center, cov in zip(gk.cluster_centers_, gk.covariances_, strict=True):
            ax.plot(*_ellipse(center, cov).T, "k-", lw=1)
        ax.plot(*gk.cluster_centers_.T, "k*", ms=10)
        ax.set(xlabel="t [s]", ylabel="x", title="G-K clusters of (t, x)")
        return fig

    context.figure("clustering", draw)
    return "Gustafson-Kessel clustering of letter demonstrations", table, notes


def held_out_band(model, X, y, groups):
    """Coverage of the ±1.96σ band and Et on held-out demonstrations.

    Leave-one-demonstration-out: each demonstration predicted at its own inputs by
    a clone of ``model`` fitted on the others.

    Returns
    -------
    coverage, error : float
        The fraction of held-out values within ±1.96σ (95 % for a calibrated
        band) and the mean held-out Et.
    """
    from sklearn.base import clone

    covered, errors = [], []
    for held in np.unique(groups):
        train = groups != held
        fold = clone(model).fit(X[train], y[train], groups=groups[train])
        mean, std = fold.predict(X[~train], return_std=True)
        covered.append(band_coverage(y[~train], mean, std))
        errors.append(trajectory_error(y[~train], mean))
    return float(np.mean(covered)), float(np.mean(errors))


def reproduction_section(context):
    """Learn a letter with the T2FMP and its variants: Tc, Et, St (Table IV)."""
    X, y, groups = make_letter_demos(
        context.letter, n_demos=12, random_state=context.seed
    )
    t = X[groups == 0]
    rows, fitted = {}, {}
    models = {
        name: Type2FuzzyRegressor(n_clusters=8, random_state=context.seed, **params)
        for name, params in REPRODUCTION_VARIANTS.items()
    }
    models["GMR"] = GMRRegressor(8, random_state=context.seed)
    for name, model in models.items():
        coverage, held_out_error = held_out_band(model, X, y, groups)
        start = time.perf_counter()
        model.fit(X, y, groups=groups)
        elapsed = time.perf_counter() - start
        trajectory = model.predict(t)
        fitted[name] = model
        refined = refinement_test(model.predict, t.min(), t.max(), n_points=1000)
        rows[name] = {
            "Tc [ms]": 1e3 * elapsed,
            "Et": trajectory_error(y, trajectory, groups=groups),
            "held-out Et": held_out_error,
            "held-out 95 % band": coverage,
            "St": smoothness(trajectory),
            "RMS acc": refined.acceleration,
            "RMS jerk": refined.jerk,
            "v-step ratio": refined.velocity_ratio,
        }
    median = demonstration_median(y, groups)
    rows["pointwise median (Et floor)"] = {
        "Tc [ms]": np.nan,
        "Et": trajectory_error(y, median, groups=groups),
        "held-out Et": np.nan,
        "held-out 95 % band": np.nan,
        "St": smoothness(median),
        "RMS acc": rms_acceleration(median, t),
        "RMS jerk": rms_jerk(median, t),
        "v-step ratio": np.nan,
    }
    table = pd.DataFrame(rows).T
    table.index.name = "model"
    notes = (
        f"12 embedded demonstrations of {context.letter}, 8 rules per output (GMR: 8 "
        "components). Et: mean distance to the demonstrations; held-out Et and "
        "held-out 95 % band: leave-one-demonstration-out, the mean distance to the "
        "held-out demonstration and the share of its values within ±1.96σ of "
        "predict(X, return_std=True) (0.95 for a band that means what it says: the "
        "T2FMP's calibrated band; the paper-exact rows draw Eq. (19)); St: the paper's "
        "smoothness (mean squared step, lower is smoother); RMS acc and RMS jerk of "
        "the trajectory on 4 000 time steps; v-step ratio: how much the largest "
        "velocity step shrinks from 1 000 to 4 000 time steps (about 4 for a smooth "
        "trajectory, about 1 where the velocity jumps, as with the printed clips of "
        "Eq. (9)). The pointwise geometric median is the smallest Et possible."
    )

    def draw(plt):
        model = fitted["T2FMP"]
        mean, std = model.predict(t, return_std=True)
        fig, axes = plt.subplots(1, 4, figsize=(17, 3.8))
        for h in np.unique(groups):
            demo = y[groups == h]
            axes[0].plot(demo[:, 0], demo[:, 1], color="0.75", lw=0.8)
            for r in range(2):
                axes[r + 1].plot(t[:, 0], demo[:, r], color="0.75", lw=0.8)
        axes[0].plot(mean[:, 0], mean[:, 1], "r-", lw=2, label="T2FMP")
        axes[0].set(title=f"letter {context.letter}", xlabel="x", ylabel="y")
        axes[0].legend(loc="best")
        coverage = rows["T2FMP"]["held-out 95 % band"]
        for r, label in enumerate("xy"):
            ax = axes[r + 1]
            ax.fill_between(
                t[:, 0],
                mean[:, r] - 1.96 * std[:, r],
                mean[:, r] + 1.96 * std[:, r],
                color="g",
                alpha=0.25,
                label=f"±1.96σ, calibrated (held-out: {100 * coverage:.0f} % inside)",
            )
            ax.plot(t[:, 0], mean[:, r], "r-", lw=2)
            ax.set(xlabel="t [s]", ylabel=label)
        axes[1].legend(loc="best")
        dense = np.linspace(t.min(), t.max(), 2000)[:, None]
        for name, style in (
            ("T2FMP (paper-exact)", "0.6"),
            ("GMR", "b"),
            ("T2FMP", "r"),
        ):
            axes[3].plot(
                dense[:, 0],
                speed(fitted[name], dense),
                color=style,
                lw=1.2,
                label=name,
            )
        axes[3].set(xlabel="t [s]", ylabel="speed ‖dξ/dt‖", title="velocity profile")
        axes[3].legend(loc="best", fontsize=8)
        fig.tight_layout()
        return fig

    context.figure("reproduction", draw)
    return "T2FMP reproduction of letter demonstrations", table, notes


