"""Sections of ``t2fmp demo``: via-point modulation and trajectory superposition.

Each section is ``section(context) -> (title, table, notes)`` and may draw a figure
through ``context.figure(name, draw)`` (see :class:`~t2fmp_sklearn.demo.DemoContext`);
both fit on the embedded letter demonstrations. The figures show the paths, the
outputs over time and the velocity profiles (from the analytic
``predict_derivatives``).
"""

import time

import numpy as np
import pandas as pd
from sklearn.frozen import FrozenEstimator

from ..datasets import make_letter_demos
from ..fuzzy import Type2FuzzyRegressor
from ..metrics import modulation_error, refinement_test, smoothness
from ..primitives import TrajectoryModulator, TrajectorySuperposition
from ._context import speed

# Via-points at these fractions of the duration, off the learned trajectory by
# _OFFSET of the letter's extent along its normal, on alternating sides.
_FRACTIONS = (0.2, 0.5, 0.8)
_SIGNS = (1.0, -1.0, 1.0)
_OFFSET = 0.1
# Samples of the velocity profiles.
_N_PROFILE = 1000


def _learned(context):
    """A T2FMP (10 clusters) fitted on 12 embedded demonstrations of the letter."""
    X, y, groups = make_letter_demos(
        context.letter, n_demos=12, random_state=context.seed
    )
    primitive = Type2FuzzyRegressor(10, random_state=context.seed)
    modulator = TrajectoryModulator(primitive).fit(X, y, groups=groups)
    return modulator, np.unique(X)[:, None], (X, y)


def _via_points(times, learned):
    """Via-points pushed off the learned trajectory along its normal."""
    extent = float(np.max(np.ptp(learned, axis=0)))
    velocity = np.gradient(learned, axis=0)
    normal = np.c_[-velocity[:, 1], velocity[:, 0]]
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    index = np.round(np.asarray(_FRACTIONS) * (len(times) - 1)).astype(int)
    offset = _OFFSET * extent * normal[index] * np.asarray(_SIGNS)[:, None]
    return times[index], learned[index] + offset, extent


def _median_time(func, repeat=25):
    """Median wall-clock time of ``func()`` over ``repeat`` calls, in seconds."""
    func()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def _velocity_axis(ax):
    """Labels and legend of a figure's velocity profile."""
    ax.set(xlabel="t [s]", ylabel="speed ‖dξ/dt‖", title="Velocity profile")
    ax.legend(fontsize=8)


def _met(inputs, targets, reached, label=""):
    """The columns of a table of points to pass through: where, what, how close."""
    return {
        "t [s]": inputs[:, 0],
        f"x{label}": targets[:, 0],
        f"y{label}": targets[:, 1],
        "error": np.linalg.norm(reached - targets, axis=1),
    }


def _smoothness_notes(learned, modulated, times):
    """RMS acceleration and jerk, and the refinement ratios, as text."""
    start, stop = float(times.min()), float(times.max())
    before = refinement_test(learned.predict, start, stop, n_points=2000)
    after = refinement_test(modulated.predict, start, stop, n_points=2000)
    return (
        f"RMS acceleration {after.acceleration:.0f} "
        f"(learned {before.acceleration:.0f}), "
        f"RMS jerk {after.jerk:.3g} (learned {before.jerk:.3g}); refinement ratios "
        f"{after.velocity_ratio:.2f} (velocity) and {after.acceleration_ratio:.2f} "
        "(acceleration), 4 for a C² trajectory"
    )


def modulation_section(context):
    """Modulation through three via-points (Algorithm 2; the paper's Fig. 8)."""
    learned_modulator, times, _ = _learned(context)
    learned = learned_modulator.predict(times)
    via_inputs, via_outputs, extent = _via_points(times, learned)
    elapsed = _median_time(
        lambda: learned_modulator.modulate(via_inputs, via_outputs).predict(times)
    )
    modulator = learned_modulator.modulate(via_inputs, via_outputs)
    modulated = modulator.predict(times)
    reached = modulator.predict(via_inputs)
    table = pd.DataFrame(
        {
            **_met(via_inputs, via_outputs, reached, " target"),
            "x reached": reached[:, 0],
            "y reached": reached[:, 1],
            "speed": speed(modulator, via_inputs),
            "learned speed": speed(learned_modulator, via_inputs),
        },
        index=pd.Index(range(len(via_inputs)), name="via-point"),
    )
    notes = (
        f"Letter {context.letter}, 12 demonstrations, 10 clusters; via-points at "
        f"{', '.join(f'{f:.0%}' for f in _FRACTIONS)} of the duration, "
        f"{_OFFSET:.0%} of the extent off the learned trajectory; "
        f'via_coef="{modulator.via_coef}" (the learned rules, re-estimated by '
        "constrained least squares). "
        f"Tm (modulate + predict of {len(times)} points) = {1e3 * elapsed:.2f} ms, "
        f"Em = {modulation_error(learned, modulated):.3f}, "
        f"St = {smoothness(modulated):.4f} (learned: {smoothness(learned):.4f}); "
        f"{_smoothness_notes(learned_modulator, modulator, times)}."
    )
    profile = np.linspace(times.min(), times.max(), _N_PROFILE)[:, None]
    speeds = [speed(learned_modulator, profile), speed(modulator, profile)]

    def draw(plt):
        fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
        axes[0].plot(*learned.T, "k:", label="learned oξ")
        axes[0].plot(*modulated.T, "r-", label="modulated mξ")
        axes[0].plot(*via_outputs.T, "bo", mfc="none", label="via-points")
        axes[0].set(xlabel="x", ylabel="y", title="Modulation (Fig. 8)")
        axes[0].set_aspect("equal", adjustable="datalim")
        axes[0].legend(fontsize=8)
        for k, name in enumerate("xy"):
            ax = axes[k + 1]
            ax.plot(times[:, 0], learned[:, k], "k:")
            ax.plot(times[:, 0], modulated[:, k], "r-")
            ax.plot(via_inputs[:, 0], via_outputs[:, k], "bo", mfc="none")
            ax.set(xlabel="t [s]", ylabel=name)
        axes[3].plot(profile[:, 0], speeds[0], "k:", label="learned")
        axes[3].plot(profile[:, 0], speeds[1], "r-", label="modulated")
        for t in via_inputs[:, 0]:
            axes[3].axvline(t, color="b", lw=0.5)
        _velocity_axis(axes[3])
        fig.tight_layout()
        return fig

    context.figure("modulation", draw)
    return "Via-point modulation (Algorithm 2)", table, notes


def superposition_section(context):
    """Superposition of three candidates, one keypoint each (the paper's Fig. 10)."""
    learned_modulator, times, (X, y) = _learned(context)
    learned = learned_modulator.predict(times)
    keypoint_inputs, keypoint_outputs, _ = _via_points(times, learned)
    candidates = [
        (
            f"candidate {u}",
            FrozenEstimator(
                learned_modulator.modulate(
                    keypoint_inputs[u : u + 1], keypoint_outputs[u : u + 1]
                )
            ),
        )
        for u in range(len(keypoint_inputs))
    ]
    superposition = TrajectorySuperposition(candidates).fit(X, y)
    elapsed = _median_time(lambda: superposition.predict(times))
    superposed = superposition.predict(times)
    reached = superposition.predict(keypoint_inputs)
    priority = superposition.candidate_memberships(keypoint_inputs)
    table = pd.DataFrame(
        {
            **_met(keypoint_inputs, keypoint_outputs, reached),
            "priority of its candidate": np.diag(priority),
        },
        index=pd.Index([name for name, _ in candidates], name="keypoint of"),
    )
    notes = (
        f"Three candidates modulated from the same T2FMP of letter {context.letter}, "
        f"one keypoint each; priorities from Eq. (24) with the joint input-output "
        f"distance. Superposition of {len(times)} points in {1e3 * elapsed:.2f} ms; "
        f"St = {smoothness(superposed):.4f}; "
        f"{_smoothness_notes(learned_modulator, superposition, times)}."
    )
    candidate_outputs = [c.predict(times) for _, c in candidates]
    memberships = superposition.candidate_memberships(times)
    profile = np.linspace(times.min(), times.max(), _N_PROFILE)[:, None]
    speeds = [speed(c, profile) for _, c in candidates]
    superposed_speed = speed(superposition, profile)

    def draw(plt):
        fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
        for u, outputs in enumerate(candidate_outputs):
            axes[0].plot(*outputs.T, ":", label=f"candidate {u}")
            axes[0].plot(*keypoint_outputs[u], "o", mfc="none", color=f"C{u}")
        axes[0].set(xlabel="x", ylabel="y", title="Candidates (Fig. 10, top)")
        axes[1].plot(*superposed.T, "k-", label="superposed")
        axes[1].plot(*keypoint_outputs.T, "ro", mfc="none", label="keypoints")
        axes[1].set(xlabel="x", ylabel="y", title="Superposition (Fig. 10, bottom)")
        for ax in axes[:2]:
            ax.set_aspect("equal", adjustable="datalim")
            ax.legend(fontsize=8)
        for u in range(len(candidates)):
            axes[2].plot(times[:, 0], memberships[:, u], label=f"candidate {u}")
        axes[2].set(xlabel="t [s]", ylabel="priority μ_u (Eq. 24)")
        axes[2].legend(fontsize=8)
        for u, candidate_speed in enumerate(speeds):
            axes[3].plot(profile[:, 0], candidate_speed, ":", color=f"C{u}")
        axes[3].plot(profile[:, 0], superposed_speed, "k-", label="superposed")
        _velocity_axis(axes[3])
        fig.tight_layout()
        return fig

    context.figure("superposition", draw)
    return "Trajectory superposition (Eqs. 23-25)", table, notes
