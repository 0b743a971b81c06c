"""Sections of ``t2fmp demo``: via-point modulation and trajectory superposition.

Each section is ``section(context) -> (title, table, notes)`` and may draw a figure
through ``context.figure(name, draw)`` (see :class:`~t2fmp_sklearn.demo.DemoContext`);
both fit on the embedded letter demonstrations. The figures show the paths, the
outputs over time and the velocity profiles (from the analytic
``predict_derivatives``).
"""

import numpy as np
import pandas as pd
from sklearn.frozen import FrozenEstimator

from ..datasets import make_letter_demos
from ..fuzzy import Type2FuzzyRegressor
from ..metrics import modulation_error, refinement_test, smoothness
from ..plotting import TrajectoryDisplay, VelocityProfileDisplay
from ..primitives import TrajectoryModulator, TrajectorySuperposition
from ._context import POSITION_UNIT, TIME_UNIT, median_time, speed

# Via-points at these fractions of the duration, off the learned trajectory by
# _OFFSET of the letter's extent along its normal, on alternating sides.
_FRACTIONS = (0.2, 0.5, 0.8)
_SIGNS = (1.0, -1.0, 1.0)
_OFFSET = 0.1
# Samples of the velocity profiles.
_N_PROFILE = 1000
# Units of the figures' axes.
_UNITS = {"output_unit": POSITION_UNIT, "input_unit": TIME_UNIT}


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


def _velocity_profiles(axes, inputs, entries):
    """Speed and acceleration of every ``(estimator, name, line style)`` on ``axes``."""
    for estimator, name, style in entries:
        VelocityProfileDisplay.from_estimator(
            estimator, inputs, name=name, ax=axes, line_kwargs=style, **_UNITS
        )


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
        f"RMS jerk {after.jerk:.3g} (learned {before.jerk:.3g}); velocity ratio "
        f"{after.velocity_ratio:.2f} and acceleration ratio "
        f"{after.acceleration_ratio:.2f} (the refinement test, 4 for a C² trajectory)"
    )


def modulation_section(context):
    """Modulation through three via-points (Algorithm 2; the paper's Fig. 8)."""
    learned_modulator, times, _ = _learned(context)
    learned = learned_modulator.predict(times)
    via_inputs, via_outputs, extent = _via_points(times, learned)
    elapsed = median_time(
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

    def draw(plt):
        fig = plt.figure(figsize=(17, 5), layout="constrained")
        path, outputs, velocity = fig.subfigures(1, 3, width_ratios=[1.2, 1, 1])
        path_ax = path.subplots()
        output_axes = outputs.subplots(2, 1, sharex=True)
        velocity_axes = velocity.subplots(2, 1, sharex=True)
        via = (via_inputs, via_outputs)
        for trajectory, estimator, name, style in (
            (learned, learned_modulator, "learnt", {"color": "k", "ls": ":"}),
            (modulated, modulator, "modulated", {"color": "tab:red"}),
        ):
            display = TrajectoryDisplay(
                inputs=times,
                trajectory=trajectory,
                via_points=via if estimator is modulator else None,
                estimator_name=name,
                **_UNITS,
            )
            display.plot(path_ax, line_kwargs=style)
            display.plot(output_axes, kind="time", line_kwargs=style)
            _velocity_profiles(velocity_axes, profile, [(estimator, name, style)])
        path_ax.set_title("Modulation through via-points (Fig. 8)")
        velocity_axes[0].set_title("Velocity profile")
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
    blended = TrajectorySuperposition(candidates, method="priority").fit(X, y)
    elapsed = median_time(
        lambda: TrajectorySuperposition(candidates).fit(X, y).predict(times)
    )
    superposed = superposition.predict(times)
    reached = superposition.predict(keypoint_inputs)
    priority = blended.candidate_memberships(keypoint_inputs)
    table = pd.DataFrame(
        {
            **_met(keypoint_inputs, keypoint_outputs, reached),
            "error, Eq. (24) blend": np.linalg.norm(
                blended.predict(keypoint_inputs) - keypoint_outputs, axis=1
            ),
            "priority of its candidate": np.diag(priority),
        },
        index=pd.Index([name for name, _ in candidates], name="keypoint of"),
    )
    notes = (
        f"Three candidates modulated from the same T2FMP of letter {context.letter}, "
        "one keypoint each. Superposed by re-estimating the learned primitive "
        "through all keypoints at once (the default, method='joint'): "
        f"{superposition.method_}; fit and {len(times)} points in "
        f"{1e3 * elapsed:.2f} ms; St = {smoothness(superposed):.4f}; "
        f"{_smoothness_notes(learned_modulator, superposition, times)}. "
        "Blended by the priorities of Eq. (24) with the joint input-output distance "
        f"(method='priority'): {_smoothness_notes(learned_modulator, blended, times)}."
    )
    candidate_outputs = [c.predict(times) for _, c in candidates]
    memberships = blended.candidate_memberships(times)
    blended_path = blended.predict(times)
    profile = np.linspace(times.min(), times.max(), _N_PROFILE)[:, None]

    def draw(plt):
        fig = plt.figure(figsize=(18, 5), layout="constrained")
        panels = fig.subfigures(1, 4)
        candidate_ax, superposed_ax = panels[0].subplots(), panels[1].subplots()
        for u, outputs in enumerate(candidate_outputs):
            TrajectoryDisplay(
                inputs=times,
                trajectory=outputs,
                via_points=(keypoint_inputs[u : u + 1], keypoint_outputs[u : u + 1]),
                estimator_name=f"candidate {u}",
                **_UNITS,
            ).plot(
                candidate_ax,
                via_label=f"keypoint {u}",
                line_kwargs={"ls": ":", "color": f"C{u}"},
                via_kwargs={"color": f"C{u}"},
            )
        candidate_ax.set_title("Candidates (Fig. 10, top)")
        TrajectoryDisplay(
            inputs=times,
            trajectory=superposed,
            via_points=(keypoint_inputs, keypoint_outputs),
            estimator_name="superposed",
            **_UNITS,
        ).plot(
            superposed_ax,
            via_label="keypoints",
            line_kwargs={"color": "k"},
            via_kwargs={"color": "tab:red"},
        )
        TrajectoryDisplay(
            inputs=times,
            trajectory=blended_path,
            estimator_name="Eq. (24) blend",
            **_UNITS,
        ).plot(superposed_ax, line_kwargs={"color": "0.5", "ls": "--"})
        superposed_ax.set_title("Superposition (Fig. 10, bottom)")
        priority_ax = panels[2].subplots()
        for u in range(len(candidates)):
            priority_ax.plot(times[:, 0], memberships[:, u], label=f"candidate {u}")
        priority_ax.set(
            xlabel=f"t [{TIME_UNIT}]", ylabel="priority of the candidate (Eq. 24)"
        )
        priority_ax.legend(
            loc="upper left", bbox_to_anchor=(1.04, 1.0), fontsize="small"
        )
        velocity_axes = panels[3].subplots(2, 1, sharex=True)
        profiles = [
            (candidate, name, {"ls": ":", "color": f"C{u}"})
            for u, (name, candidate) in enumerate(candidates)
        ]
        profiles += [
            (superposition, "superposed", {"color": "k"}),
            (blended, "Eq. (24) blend", {"color": "0.5", "ls": "--"}),
        ]
        _velocity_profiles(velocity_axes, profile, profiles)
        velocity_axes[0].set_title("Velocity profile")
        return fig

    context.figure("superposition", draw)
    return "Trajectory superposition (Eqs. 23-25)", table, notes
