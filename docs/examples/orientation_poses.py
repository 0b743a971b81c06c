"""Full poses: a letter written with a turning tool
================================================

Positions and orientations (unit quaternions) learnt together:

1. Generate 8 pose demonstrations (a letter S in a tilted plane, the tool turning by
   230° about the plane's normal), with random quaternion signs, as a recording that
   does not keep the sign continuous gives them.
2. Learn a T2FMP in a `TransformedTargetRegressor` with `QuaternionTangentSpace`:
   the orientations become rotation vectors at their mean rotation; compare with
   GMR in the same transformer on 4 held-out demonstrations (geodesic angle).
3. Modulate the primitive through a via-pose (a position with one coordinate free
   and an orientation) and check that it is met and that the quaternions stay unit.

Set T2FMP_EXAMPLES_PLOT=1 to draw the path with the tool's frames (needs matplotlib).
"""

import os

import numpy as np
from scipy.spatial.transform import Rotation
from sklearn.compose import TransformedTargetRegressor

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.datasets import make_pose_demos
from t2fmp_sklearn.metrics import geodesic_angle, mean_orientation_error
from t2fmp_sklearn.orientation import QuaternionTangentSpace
from t2fmp_sklearn.primitives import TrajectoryModulator


def pose_primitive(regressor):
    return TransformedTargetRegressor(
        regressor=regressor,
        transformer=QuaternionTangentSpace([3, 4, 5, 6]),
        check_inverse=False,
    )


X, Y, groups = make_pose_demos(n_demos=8, random_signs=True, random_state=0)
X_test, Y_test, _ = make_pose_demos(n_demos=4, random_signs=True, random_state=1)

fuzzy = pose_primitive(Type2FuzzyRegressor(8, random_state=0)).fit(X, Y, groups=groups)
gmr = pose_primitive(GMRRegressor(8, random_state=0)).fit(X, Y)
for name, model in (("T2FMP", fuzzy), ("GMR", gmr)):
    error = mean_orientation_error(Y_test[:, 3:], model.predict(X_test)[:, 3:])
    print(f"{name}: mean orientation error {error:.2f}°")

# %%
# A via-pose: x and y given, z free, and the tool turned by 30° at t = 1 s.
t = np.linspace(0.0, 2.0, 400)[:, None]
learnt = fuzzy.predict(t)
turned = Rotation.from_quat(fuzzy.predict([[1.0]])[:, 3:]) * Rotation.from_euler(
    "z", 30.0, degrees=True
)
via_pose = [[2.0, 1.0, np.nan, *turned.as_quat()[0]]]
modulator = TrajectoryModulator(fuzzy, via_inputs=[[1.0]], via_outputs=via_pose)
modulator.fit(X, Y, groups=groups)
reached = modulator.predict([[1.0]])
print("position at the via-pose:", reached[0, :2].round(9))
print("angle to the via-orientation (rad):", geodesic_angle(reached[:, 3:],
      np.asarray(via_pose)[:, 3:])[0])
poses = modulator.predict(t)
print("largest |‖q‖ - 1|:", np.abs(np.linalg.norm(poses[:, 3:], axis=1) - 1).max())

if os.environ.get("T2FMP_EXAMPLES_PLOT"):
    import matplotlib.pyplot as plt

    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    ax.plot(*learnt[:, :3].T, label="learnt")
    ax.plot(*poses[:, :3].T, label="via-pose")
    frames = poses[::25]
    x_axes = Rotation.from_quat(frames[:, 3:]).as_matrix()[:, :, 0]
    ax.quiver(*frames[:, :3].T, *(2.0 * x_axes).T, color="tab:red")
    ax.legend()
    plt.show()
