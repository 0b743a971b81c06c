"""Via-point modulation and superposition
======================================

A T2FMP learned from letter demonstrations, step by step:

1. Learn a T2FMP (10 clusters per output) from 12 embedded demonstrations of the
   letter S, wrapped in a `TrajectoryModulator` without via-points.
2. Modulate it, without refitting, through three via-points pushed off the learned
   trajectory, for each solution of Eq. (22), and print how exactly they are met,
   how much the trajectory moved (Em) and how much acceleration and jerk the
   change itself adds (the default "smooth" spreads it over the rules' ranges of
   influence; the crisp via rules of the other solutions concentrate it).
3. Read the velocity and acceleration of the modulated trajectory analytically
   (`predict_derivatives`), at a via-point too.
4. Superpose three candidates, each modulated through one of the via-points: the
   superposed trajectory passes through all three keypoints, and is C² as well. By
   default it is their primitive modulated through all keypoints at once; the blend
   of Eq. (24) (``method="priority"``) meets them too, with many times the jerk.

Set T2FMP_EXAMPLES_PLOT=1 to draw the trajectories and speeds (needs matplotlib).
"""

import os

import numpy as np
import pandas as pd
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.metrics import (
    modulation_error,
    refinement_test,
    rms_acceleration,
    rms_jerk,
)
from t2fmp_sklearn.primitives import (
    VIA_COEF,
    TrajectoryModulator,
    TrajectorySuperposition,
)

X, y, groups = make_letter_demos("S", n_demos=12, random_state=0)
learned = TrajectoryModulator(Type2FuzzyRegressor(10, random_state=0))
learned.fit(X, y, groups=groups)
t = np.unique(X)[:, None]
original = learned.predict(t)
fine = np.linspace(t.min(), t.max(), 4000)

# Three via-points at 20 %, 50 % and 80 % of the duration, 2 units off.
via_t = t[[40, 100, 160]]
via_xy = learned.predict(via_t) + [[2.0, 0.0], [0.0, -2.0], [-2.0, 0.0]]

rows = []
for via_coef in VIA_COEF:
    modulated = learned.set_params(via_coef=via_coef).modulate(via_t, via_xy)
    change = modulated.predict(fine[:, None]) - learned.predict(fine[:, None])
    ratios = refinement_test(modulated.predict, t.min(), t.max(), n_points=1000)
    rows.append(
        {
            "via_coef": via_coef,
            "max via-point error": np.abs(modulated.predict(via_t) - via_xy).max(),
            "Em": modulation_error(original, modulated.predict(t)),
            "change: RMS acceleration": rms_acceleration(change, fine),
            "change: RMS jerk": rms_jerk(change, fine),
            "refinement ratio": min(ratios.velocity_ratio, ratios.acceleration_ratio),
        }
    )
print(pd.DataFrame(rows).set_index("via_coef").to_string(float_format="{:.3g}".format))
learned.set_params(via_coef="smooth")
modulated = learned.modulate(via_t, via_xy)

# Velocity and acceleration references for a controller, exact at the via-points.
Y, velocity, acceleration = modulated.predict_derivatives(via_t)
print("velocity at the via-points:\n", velocity[:, :, 0].round(2))

# Superposition: one candidate per via-point, prefit (frozen).
candidates = [
    (f"via {k}", FrozenEstimator(learned.modulate(via_t[k : k + 1], via_xy[k : k + 1])))
    for k in range(3)
]
# By default the candidates, modulations of one learned primitive, are superposed by
# modulating that primitive through all their keypoints at once (method_ "joint");
# method="priority" blends them by Eq. (24) instead.
superposition = TrajectorySuperposition(candidates).fit(X, y)
blended = TrajectorySuperposition(candidates, method="priority").fit(X, y)
superposed = superposition.predict(t)
for name, estimator in (("joint", superposition), ("Eq. (24) blend", blended)):
    error = np.abs(estimator.predict(via_t) - via_xy).max()
    ratios = refinement_test(estimator.predict, t.min(), t.max(), n_points=1000)
    print(
        f"superposition ({name}): largest keypoint error {error:.2e}, refinement "
        f"ratios {ratios.velocity_ratio:.2f} and {ratios.acceleration_ratio:.2f}, "
        f"RMS jerk {ratios.jerk:.3g}"
    )


def plot():
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        print('Plotting needs matplotlib: pip install "t2fmp-sklearn[plot]"')
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    axes[0].plot(*original.T, "k:", label="learned")
    axes[0].plot(*modulated.predict(t).T, "r-", label="modulated")
    axes[1].plot(*superposed.T, "b-", label="superposed")
    for ax in axes[:2]:
        ax.plot(*via_xy.T, "ko", mfc="none", label="via-points")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend()
    for name, estimator in [
        ("learned", learned),
        ("modulated", modulated),
        ("superposed", superposition),
        ("Eq. (24) blend", blended),
    ]:
        speed = estimator.predict_derivatives(fine[:, None], order=1)[1][..., 0]
        axes[2].plot(fine, np.linalg.norm(speed, axis=1), label=name)
    axes[2].set(xlabel="t [s]", ylabel="speed")
    axes[2].legend()
    plt.show()


if os.environ.get("T2FMP_EXAMPLES_PLOT") == "1":
    plot()
