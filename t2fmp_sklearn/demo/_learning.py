"""Demonstration sections: G-K clustering and the T2FMP reproduction (Table IV)."""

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
from ..plotting import TrajectoryDisplay, VelocityProfileDisplay
from ._context import POSITION_UNIT, TIME_UNIT, timed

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
    gk, elapsed = timed(
        lambda: GKClustering(n_clusters=8, random_state=context.seed).fit(data)
    )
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
        fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
        ax.scatter(
            data[:, 0],
            data[:, 1],
            c=gk.labels_,
            s=3,
            cmap="tab10",
            label="samples (colour: cluster)",
        )
        label = "2σ ellipse of a cluster"
        for center, cov in zip(gk.cluster_centers_, gk.covariances_, strict=True):
            ax.plot(*_ellipse(center, cov).T, "k-", lw=1, label=label)
            label = None
        ax.plot(*gk.cluster_centers_.T, "k*", ms=10, ls="none", label="centres")
        ax.set(
            xlabel=f"t [{TIME_UNIT}]",
            ylabel=f"x [{POSITION_UNIT}]",
            title="G-K clusters of (t, x)",
        )
        ax.legend(loc="upper left", bbox_to_anchor=(1.04, 1.0), fontsize="small")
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
        _, elapsed = timed(lambda model=model: model.fit(X, y, groups=groups))
        trajectory = model.predict(t)
        fitted[name] = model
        refined = refinement_test(model.predict, t.min(), t.max(), n_points=1000)
        rows[name] = {
            "Tc [ms]": 1e3 * elapsed,
            "Et": trajectory_error(y, trajectory, groups=groups),
            "held-out Et": held_out_error,
            "held-out 95 % band": coverage,
            "St": smoothness(trajectory),
            "RMS acceleration": refined.acceleration,
            "RMS jerk": refined.jerk,
            "velocity ratio": refined.velocity_ratio,
        }
    median = demonstration_median(y, groups)
    rows["pointwise median (Et floor)"] = {
        "Tc [ms]": np.nan,
        "Et": trajectory_error(y, median, groups=groups),
        "held-out Et": np.nan,
        "held-out 95 % band": np.nan,
        "St": smoothness(median),
        "RMS acceleration": rms_acceleration(median, t),
        "RMS jerk": rms_jerk(median, t),
        "velocity ratio": np.nan,
    }
    table = pd.DataFrame(rows).T
    table.index.name = "model"
    notes = (
        f"12 embedded demonstrations of {context.letter}, 8 rules per output (GMR: 8 "
        "components). Tc: the time of fit with one BLAS thread (threadpoolctl, as "
        "every time of the demo: on matrices this small, a second BLAS thread "
        "costs more in synchronisation than it saves, several times more for "
        "GMR's fit on a busy machine). Et: mean distance to the demonstrations; "
        "held-out Et and "
        "held-out 95 % band: leave-one-demonstration-out, the mean distance to the "
        "held-out demonstration and the share of its values within ±1.96σ of "
        "predict(X, return_std=True) (0.95 for a band that means what it says: the "
        "T2FMP's calibrated band; the paper-exact rows draw Eq. (19)); St: the paper's "
        "smoothness (mean squared step, lower is smoother); RMS acceleration and "
        "RMS jerk of the trajectory on 4 000 time steps; velocity ratio (the "
        "refinement test): how much the largest velocity step shrinks from 1 000 to "
        "4 000 time steps (about 4 for a smooth trajectory, about 1 where the "
        "velocity jumps, as with the printed clips of Eq. (9)). The pointwise "
        "geometric median is the smallest Et possible."
    )

    def draw(plt):
        units = {"output_unit": POSITION_UNIT, "input_unit": TIME_UNIT}
        fig = plt.figure(figsize=(17, 5), layout="constrained")
        path, outputs, profile = fig.subfigures(1, 3, width_ratios=[1.2, 1, 1])
        display = TrajectoryDisplay.from_estimator(
            fitted["T2FMP"],
            X,
            y,
            groups=groups,
            inputs=t,
            name="T2FMP",
            ax=path.subplots(),
            **units,
        )
        display.ax_.set_title(f"letter {context.letter}")
        TrajectoryDisplay.from_estimator(
            fitted["T2FMP"],
            X,
            y,
            groups=groups,
            inputs=t,
            name="T2FMP",
            kind="time",
            ax=outputs.subplots(2, 1, sharex=True),
            **units,
        ).ax_[0].set_title("outputs and their band")
        dense = np.linspace(t.min(), t.max(), 2000)[:, None]
        axes = profile.subplots(2, 1, sharex=True)
        for name, colour in (
            ("T2FMP (paper-exact)", "0.6"),
            ("GMR", "tab:blue"),
            ("T2FMP", "tab:red"),
        ):
            VelocityProfileDisplay.from_estimator(
                fitted[name],
                dense,
                name=name,
                ax=axes,
                line_kwargs={"color": colour, "lw": 1.2},
                **units,
            )
        axes[0].set_title("velocity profile")
        return fig

    context.figure("reproduction", draw)
    return "T2FMP reproduction of letter demonstrations", table, notes
