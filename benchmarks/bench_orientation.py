"""Full poses: orientation learnt as rotation vectors at the mean rotation.

Pose demonstrations (:func:`~t2fmp_sklearn.datasets.make_pose_demos`: a letter in
a tilted plane, the tool turning about the plane's normal by the given yaw, random
quaternion signs) are learnt by a T2FMP and by GMR, each inside
``TransformedTargetRegressor(transformer=QuaternionTangentSpace([3, 4, 5, 6]))``,
on 8 demonstrations, and compared with 4 held-out ones:

- the mean geodesic angle to the held-out orientations (degrees) and its ratio to
  GMR's; the largest deviation of a reproduced quaternion from unit norm; the
  smallest ``q_k · q_(k+1)`` between neighbouring samples (a sign flip gives a
  value near -1); the largest gap of the positions to a position-only T2FMP;
- the largest angle of a demonstrated orientation from the reference (the chart's
  reach) and whether the transformer warned, over yaw spans up to 330°, to place
  the warning threshold;
- via-poses: the gaps at three via-poses (positions relative to the extent,
  angles in radians) and the refinement ratio of the angular velocity (its
  largest step between neighbouring samples on 500 and on 2 000 points).

Targets (230° of yaw): unit to 1e-9, no sign flip, error <= 2° and <= 1.1x GMR's,
positions equal; via-poses met to 1e-6; angular-velocity ratio about 4.
"""

import warnings

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, run_main
from _letters import threads_note
from scipy.spatial.transform import Rotation
from sklearn.compose import TransformedTargetRegressor

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.metrics import angular_velocity, geodesic_angle
from t2fmp_sklearn.orientation import QuaternionTangentSpace
from t2fmp_sklearn.primitives import TrajectoryModulator

YAWS = [180.0, 230.0, 260.0, 290.0, 330.0]
QUICK_YAWS = [230.0]
N_COMPONENTS = 8


def pose_primitive(regressor):
    return TransformedTargetRegressor(
        regressor=regressor,
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    )


def _sign_continuity(poses, groups):
    """Smallest ``q_k · q_(k+1)`` within each demonstration's samples."""
    dots = [
        np.sum(q[1:] * q[:-1], axis=1).min()
        for q in (poses[groups == g, 3:] for g in np.unique(groups))
    ]
    return float(min(dots))


def yaw_row(yaw, seed):
    """Errors of T2FMP and GMR on held-out pose demonstrations at one yaw span."""
    X, Y, groups = make_pose_demos(
        n_demos=8, yaw=yaw, random_signs=True, random_state=seed
    )
    X_test, Y_test, groups_test = make_pose_demos(
        n_demos=4, yaw=yaw, random_signs=True, random_state=seed + 1000
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fuzzy = pose_primitive(Type2FuzzyRegressor(N_COMPONENTS, random_state=seed))
        fuzzy.fit(X, Y, groups=groups)
    warned = any("tangent chart" in str(w.message) for w in caught)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gmr = pose_primitive(GMRRegressor(N_COMPONENTS, random_state=seed)).fit(X, Y)
    poses, gmr_poses = fuzzy.predict(X_test), gmr.predict(X_test)
    error = np.degrees(geodesic_angle(Y_test[:, 3:], poses[:, 3:]).mean())
    gmr_error = np.degrees(geodesic_angle(Y_test[:, 3:], gmr_poses[:, 3:]).mean())
    positions = Type2FuzzyRegressor(N_COMPONENTS, random_state=seed).fit(
        X, Y[:, :3], groups=groups
    )
    return {
        "yaw (°)": yaw,
        "seed": seed,
        "reach (°)": fuzzy.transformer_.max_angle_,
        "warned": warned,
        "T2FMP error (°)": error,
        "GMR error (°)": gmr_error,
        "ratio to GMR": error / gmr_error,
        "max |‖q‖-1|": np.abs(np.linalg.norm(poses[:, 3:], axis=1) - 1.0).max(),
        "min q·q'": _sign_continuity(poses, groups_test),
        "position gap": np.abs(poses[:, :3] - positions.predict(X_test)).max(),
    }


def _largest_angular_step(predict, n_points):
    t = np.linspace(0.05, 1.95, n_points)
    omega = angular_velocity(t, predict(t[:, None])[:, 3:])
    return np.abs(np.diff(omega, axis=0)).max()


def via_pose_row(seed):
    """Gaps at three via-poses and the angular-velocity refinement ratio."""
    X, Y, groups = make_pose_demos(n_demos=8, random_signs=True, random_state=seed)
    plane = Rotation.from_euler("xy", [30.0, -20.0], degrees=True)
    turn = Rotation.from_euler("z", [[-60.0], [40.0]], degrees=True)
    quaternions = (plane * turn).as_quat()
    via_inputs = np.array([[0.5], [1.2], [1.6]])
    via_poses = np.array(
        [
            [2.0, -3.0, np.nan, *quaternions[0]],
            [np.nan, np.nan, np.nan, *(-quaternions[1])],
            [0.0, 1.0, 6.0, *[np.nan] * 4],
        ]
    )
    modulator = TrajectoryModulator(
        pose_primitive(Type2FuzzyRegressor(N_COMPONENTS, random_state=seed)),
        via_inputs=via_inputs,
        via_outputs=via_poses,
    ).fit(X, Y, groups=groups)
    poses = modulator.predict(via_inputs)
    fixed = ~np.isnan(via_poses[:, :3])
    gap = np.abs(poses[:, :3] - np.nan_to_num(via_poses[:, :3]))[fixed].max()
    angles = geodesic_angle(poses[:2, 3:], via_poses[:2, 3:])
    coarse = _largest_angular_step(modulator.predict, 500)
    fine = _largest_angular_step(modulator.predict, 2000)
    return {
        "seed": seed,
        "position gap / extent": gap / np.ptp(Y[:, :3]),
        "angle gap (rad)": angles.max(),
        "ω-step ratio": coarse / fine,
        "largest ω-step (rad/s, 2000 points)": fine,
    }


def main(args):
    n_seeds = 1 if args.quick else 3
    seeds = [args.seed + i for i in range(n_seeds)]
    yaws = QUICK_YAWS if args.quick else YAWS
    cases = [(yaw, seed) for yaw in yaws for seed in seeds]
    rows = [yaw_row(yaw, seed) for yaw, seed in progress(cases, "yaw spans")]
    table = pd.DataFrame(rows).groupby("yaw (°)").agg(
        {
            "reach (°)": "max",
            "warned": "any",
            "T2FMP error (°)": "mean",
            "GMR error (°)": "mean",
            "ratio to GMR": "max",
            "max |‖q‖-1|": "max",
            "min q·q'": "min",
            "position gap": "max",
        }
    )
    via = pd.DataFrame([via_pose_row(seed) for seed in seeds]).set_index("seed")
    writer = ResultsWriter.from_args(
        args,
        "bench_orientation",
        "Full poses: orientation error, unit quaternions, via-poses",
        notes=(
            f"Data: make_pose_demos (letter S, 200 points per demonstration, "
            "random quaternion signs), 8 training demonstrations (seed s) and 4 "
            f"held-out ones (seed s + 1000); seeds {seeds[0]}..{seeds[-1]}; "
            f"{N_COMPONENTS} components. Errors: mean geodesic angle to the "
            "held-out orientations, the mean over the seeds; `ratio to GMR` the "
            "largest over the seeds. `reach`: the largest angle of a training "
            "orientation from the mean rotation; `warned`: QuaternionTangentSpace "
            "warned (warn_angle=150°). `position gap`: largest difference to a "
            "position-only T2FMP.\n\n" + threads_note()
        ),
    )
    writer.add_table(table, heading="Held-out reproduction by yaw span")
    writer.add_table(
        via,
        heading="Via-poses (230° of yaw)",
        notes=(
            "Three via-poses: a position with z free and an orientation; an "
            "orientation alone (given with the opposite quaternion sign); a "
            "position alone. `ω-step ratio`: largest angular-velocity step on 500 "
            "over 2 000 points of [0.05, 1.95] s (about 4 when ω is continuous)."
        ),
    )
    writer.write()


if __name__ == "__main__":
    run_main(main)
