"""Section of ``t2fmp demo``: a letter written with a tool whose orientation turns.

The pose demonstrations (:func:`~t2fmp_sklearn.datasets.make_pose_demos`, 230° of
yaw, random quaternion signs) are learnt by a T2FMP and by GMR in the tangent space
of :class:`~t2fmp_sklearn.orientation.QuaternionTangentSpace`, compared on held-out
demonstrations by the geodesic angle, and the T2FMP is modulated through two
via-poses. The figure draws the path in 3-D with the tool's frame along it.
"""

import warnings

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation
from sklearn.compose import TransformedTargetRegressor

from ..baselines import GMRRegressor
from ..datasets import make_pose_demos
from ..fuzzy import Type2FuzzyRegressor
from ..metrics import geodesic_angle
from ..orientation import QuaternionTangentSpace
from ..plotting import TrajectoryDisplay
from ..primitives import TrajectoryModulator
from ._context import POSITION_UNIT

#: The table's columns: the error to held-out demonstrations, and the gap at the
#: via-poses of a modulation (a different measure, in a column of its own).
_HELD_OUT = "held-out orientation error (°)"
_VIA = "via-pose angle (°)"

# Frames drawn along the path, and their length relative to the letter's extent.
_N_FRAMES = 14
_FRAME_LENGTH = 0.08


def _pose_primitive(regressor):
    return TransformedTargetRegressor(
        regressor=regressor,
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    )


def _via_poses(learnt, times):
    """Two via-poses: a turned tool at 30 % and a moved tool at 70 % of the time."""
    index = np.round(np.array([0.3, 0.7]) * (len(times) - 1)).astype(int)
    poses = learnt[index].copy()
    turn = Rotation.from_euler("z", [[25.0], [-25.0]], degrees=True)
    poses[:, 3:] = (Rotation.from_quat(poses[:, 3:]) * turn).as_quat()
    poses[1, :3] += 0.1 * np.ptp(learnt[:, :3], axis=0).max()
    return times[index], poses


def _draw_frames(plt, paths, frames, via):
    """The paths in 3-D, the via-poses, and the tool's x (red) and y (green) axes
    along the first path."""
    fig = plt.figure(figsize=(8, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    times, _ = via
    for k, (label, path) in enumerate(paths.items()):
        TrajectoryDisplay(
            inputs=np.arange(len(path))[:, None],
            trajectory=path[:, :3],
            via_points=(times, via[1][:, :3]) if k == 0 else None,
            output_unit=POSITION_UNIT,
            estimator_name=label,
        ).plot(
            ax,
            legend=False,
            via_label="via-poses (positions)",
            line_kwargs={"color": f"C{k}"},
        )
    positions, rotations, length = frames
    for axis, colour, name in ((0, "tab:red", "x"), (1, "tab:green", "y")):
        directions = rotations.as_matrix()[:, :, axis] * length
        ax.quiver(
            *positions.T,
            *directions.T,
            color=colour,
            linewidth=1.2,
            label=f"tool {name} axis",
        )
    ax.set_title("Learnt and modulated poses")
    ax.legend(loc="upper left", bbox_to_anchor=(1.04, 1.0), fontsize="small")
    return fig


def orientation_section(context):
    """Full poses: orientation error to GMR, unit quaternions, via-poses met."""
    X, Y, groups = make_pose_demos(
        context.letter, n_demos=8, random_signs=True, random_state=context.seed
    )
    X_test, Y_test, _ = make_pose_demos(
        context.letter, n_demos=4, random_signs=True, random_state=context.seed + 1
    )
    rows = {}
    fuzzy = _pose_primitive(Type2FuzzyRegressor(8, random_state=context.seed))
    fuzzy.fit(X, Y, groups=groups)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gmr = _pose_primitive(GMRRegressor(8, random_state=context.seed)).fit(X, Y)
    for name, model in (("T2FMP", fuzzy), ("GMR", gmr)):
        poses = model.predict(X_test)
        rows[name] = {
            _HELD_OUT: np.degrees(geodesic_angle(Y_test[:, 3:], poses[:, 3:]).mean()),
            _VIA: np.nan,
            "max |‖q‖-1|": np.abs(np.linalg.norm(poses[:, 3:], axis=1) - 1).max(),
        }
    times = np.unique(X)[:, None]
    learnt = fuzzy.predict(times)
    via_inputs, via_poses = _via_poses(learnt, times)
    modulator = TrajectoryModulator(
        fuzzy, via_inputs=via_inputs, via_outputs=via_poses
    ).fit(X, Y, groups=groups)
    reached = modulator.predict(via_inputs)
    rows["T2FMP, two via-poses"] = {
        _HELD_OUT: np.nan,
        _VIA: np.degrees(geodesic_angle(via_poses[:, 3:], reached[:, 3:]).max()),
        "max |‖q‖-1|": np.abs(np.linalg.norm(reached[:, 3:], axis=1) - 1).max(),
    }
    modulated = modulator.predict(times)
    index = np.linspace(0, len(times) - 1, _N_FRAMES).round().astype(int)
    length = _FRAME_LENGTH * np.ptp(learnt[:, :3], axis=0).max()
    frames = (modulated[index, :3], Rotation.from_quat(modulated[index, 3:]), length)
    context.figure(
        "orientation_frames",
        lambda plt: _draw_frames(
            plt,
            {"modulated": modulated, "learnt": learnt},
            frames,
            (via_inputs, via_poses),
        ),
    )
    ratio = rows["T2FMP"][_HELD_OUT] / rows["GMR"][_HELD_OUT]
    notes = (
        f"{_HELD_OUT}: the mean geodesic angle to 4 held-out demonstrations (230° "
        "of yaw, random quaternion signs); via-pose angle: the largest geodesic "
        "angle between a via-pose asked and the pose reached at its time. "
        f"T2FMP/GMR error ratio {ratio:.3f}; the rotation vectors reach "
        f"{fuzzy.transformer_.max_angle_:.0f}° from the mean rotation."
    )
    return "Full poses: a turning tool", pd.DataFrame(rows).T, notes
