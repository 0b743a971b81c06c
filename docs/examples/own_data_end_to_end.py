"""Your own demonstrations, end to end
=====================================

From a CSV file of recorded demonstrations to a trajectory table for a robot's
controller: fit a T2FMP, re-plan it through a via-point, keep it clear of an
obstacle seen as a point cloud, export it and sample it. Once with the ``t2fmp``
command line, once in Python, with every figure.

The recording is played by the package's letter G, scaled to metres and written
as a user's file would be: one row per sample, a ``demo`` column naming the
demonstration, then ``t [s]``, ``x [m]`` and ``y [m]`` (a unit in brackets labels
the tables and figures). The obstacle is a disk of points on the learnt path,
written as a text file of ``x y`` lines (PCD and PLY files are read too, with the
extra ``io``).

Prints what each command prints. Runs in about ten seconds with no arguments,
writes its files to a temporary folder and needs the extra ``export`` (skops) for
the command line's model files. Set ``T2FMP_EXAMPLES_PLOT=1`` (with matplotlib
installed) to also draw the figures, as in this gallery.
"""

import os
import shlex
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.frozen import FrozenEstimator

from t2fmp_sklearn import FMPEC, EnvironmentClassifier, Type2FuzzyRegressor
from t2fmp_sklearn._cli import main
from t2fmp_sklearn.datasets import (
    load_demonstrations,
    load_point_cloud,
    make_letter_demos,
    make_point_cloud,
)
from t2fmp_sklearn.environment import regulation_report
from t2fmp_sklearn.export import export_model, load_evaluator
from t2fmp_sklearn.primitives import TrajectoryModulator

PLOT = os.environ.get("T2FMP_EXAMPLES_PLOT") == "1"
# The example's files, removed when the script ends.
_TEMPORARY = tempfile.TemporaryDirectory(prefix="t2fmp-own-data-")
FOLDER = Path(_TEMPORARY.name)

# %%
# A recording and an obstacle
# ---------------------------
# Six demonstrations of 100 samples at 50 Hz; the obstacle, a disk of 8 cm
# radius, sits where the learnt path is at t = 0.9 s.

X, y, groups = make_letter_demos("G", n_demos=6, n_points=100, random_state=0)
y = y / 20.0  # a letter 0.9 m tall
recording = pd.DataFrame(
    {"demo": groups, "t [s]": X[:, 0], "x [m]": y[:, 0], "y [m]": y[:, 1]}
)
recording.to_csv(FOLDER / "demos.csv", index=False)
print(recording.head(3).to_string(index=False))

on_path = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)
obstacle = on_path.predict([[0.9]])[0] + 0.08 * make_point_cloud(
    "disk", 400, random_state=0
)
np.savetxt(FOLDER / "obstacle.txt", obstacle, header="x [m] y [m]")

# %%
# On the command line
# -------------------
# Each line is a shell command, run here in the folder of the files (``main``
# of ``t2fmp_sklearn._cli`` is the ``t2fmp`` console script). ``fit`` prints the
# held-out error (each demonstration reproduced by the model of the others), the
# band coverage and the RMS acceleration; ``avoid`` the certified smallest Γ
# along the whole path (>= 1: free between the samples too; exit status 3
# otherwise).


def t2fmp(command):
    """Run ``t2fmp command`` in the example's folder, as a shell would."""
    print(f"$ t2fmp {command}")
    here = Path.cwd()
    os.chdir(FOLDER)
    try:
        status = main(shlex.split(command))
    finally:
        os.chdir(here)
    print(f"(exit status {status})\n")


t2fmp("fit demos.csv -o letter.skops")
t2fmp("replan letter.skops --via 1.7,0.25,-0.2 -o replanned.skops")
t2fmp("avoid replanned.skops --cloud obstacle.txt -o avoided.skops")
t2fmp("export avoided.skops -o avoided.npz")
t2fmp("sample avoided.npz --rate 50 -o trajectory.csv")
t2fmp("plot avoided.skops -o avoided.png")
print(pd.read_csv(FOLDER / "trajectory.csv").head(3).to_string(index=False))

# %%
# The figure of ``t2fmp plot``: the path with the demonstrations, the band and
# the via-point, the obstacle with Γ = 1 and the path by its certificate, the
# outputs against time and the velocity profile.

if PLOT:
    import matplotlib.pyplot as plt

    image = plt.imread(FOLDER / "avoided.png")
    fig, ax = plt.subplots(figsize=(12, 8.6), layout="constrained")
    ax.imshow(image)
    ax.set_axis_off()
    plt.show()

# %%
# In Python
# ---------
# The same steps with the estimators. The columns name the inputs and outputs;
# the displays of :mod:`t2fmp_sklearn.plotting` draw each result.

X, y, groups = load_demonstrations(
    FOLDER / "demos.csv", input_columns=["t [s]"], output_columns=["x [m]", "y [m]"]
)
units = {"output_unit": "m", "input_unit": "s"}
t2fmp_model = Type2FuzzyRegressor(8, random_state=0).fit(X, y, groups=groups)

via_inputs, via_outputs = np.array([[1.7]]), np.array([[0.25, -0.2]])
replanned = TrajectoryModulator(
    FrozenEstimator(t2fmp_model), via_inputs=via_inputs, via_outputs=via_outputs
).fit(X, y, groups=groups)
print("via-point reached:", replanned.predict(via_inputs).round(6).tolist())

cloud = load_point_cloud(FOLDER / "obstacle.txt")
fmpec = FMPEC(t2fmp_model, EnvironmentClassifier(20, random_state=0), cloud=cloud).fit(
    X, y, groups=groups
)
# The via-point applied to the regulated T2FMP, and the whole path certified.
avoided = TrajectoryModulator(
    FrozenEstimator(fmpec.estimator_), via_inputs=via_inputs, via_outputs=via_outputs
).fit(X, y, groups=groups)
report = regulation_report(fmpec, cloud, regressor=avoided)
print(f"certified smallest Γ: {report['certified min Γ']:.3f}")

export_model(avoided, FOLDER / "python.npz", metadata={"output_columns": ["x", "y"]})
evaluator = load_evaluator(FOLDER / "python.npz")  # NumPy alone, on the robot
t = np.arange(0.0, 1.99, 0.02)[:, np.newaxis]
position, velocity, acceleration = evaluator.predict_derivatives(t, order=2)
command_line = pd.read_csv(FOLDER / "trajectory.csv")
print(
    "largest difference to the command line's table:",
    float(np.abs(position - command_line[["x [m]", "y [m]"]].to_numpy()).max()),
)

# %%
# The demonstrations, the learnt reproduction and its band, and the re-planned
# path through its via-point: in the plane and against time.

if PLOT:
    from t2fmp_sklearn.plotting import (
        EnvironmentDisplay,
        TrajectoryDisplay,
        VelocityProfileDisplay,
    )

    fig, axes = plt.subplots(1, 2, figsize=(12, 5), layout="constrained")
    TrajectoryDisplay.from_estimator(
        t2fmp_model, X, y, groups=groups, name="learnt", ax=axes[0], **units
    )
    TrajectoryDisplay.from_estimator(
        replanned, X, name="re-planned", band=False, ax=axes[1], **units
    )
    TrajectoryDisplay.from_estimator(
        t2fmp_model,
        X,
        name="learnt",
        band=False,
        ax=axes[1],
        line_kwargs={"ls": "--", "color": "0.4"},
        **units,
    )
    plt.show()

    fig = plt.figure(figsize=(7, 5), layout="constrained")
    TrajectoryDisplay.from_estimator(
        replanned,
        X,
        y,
        groups=groups,
        name="re-planned",
        kind="time",
        ax=fig.subplots(2, 1, sharex=True),
        **units,
    )
    plt.show()

# %%
# The obstacle: the cloud, the boundary Γ = 1 of the environment classifier and
# the final path, drawn by its certificate; then its velocity profile, from the
# exported file.

if PLOT:
    EnvironmentDisplay.from_estimator(
        fmpec.environment_,
        cloud,
        path=avoided.predict(fmpec.evaluation_inputs_),
        segment_scores=report["segment scores"],
        certified=True,
        reference_path=fmpec.original_trajectory_,
        name="re-planned, obstacle-free",
        output_unit="m",
    )
    plt.show()

    VelocityProfileDisplay.from_estimator(evaluator, t, name="exported", **units)
    plt.show()
