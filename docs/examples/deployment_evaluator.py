"""A learned primitive in a control loop, with NumPy alone
========================================================

Exports a T2FMP modulated through a via-point to a pickle-free model file, then runs
a 1 kHz control loop in a fresh interpreter that imports only ``t2fmp_sklearn.export``
(and so NumPy): it reads the reference position, velocity and acceleration of every
time step from the evaluator, and prints which libraries the loop process loaded.
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from t2fmp_sklearn import TrajectoryModulator, Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.export import export_model

X, y, groups = make_letter_demos("G", n_demos=6, random_state=0)
primitive = TrajectoryModulator(Type2FuzzyRegressor(8, random_state=0))
primitive.fit(X, y, groups=groups)
via = np.array([[1.0]])
modulated = primitive.modulate(via, primitive.predict(via) + [1.0, -1.0])

folder = Path(tempfile.mkdtemp())
export_model(modulated, folder / "letter_g.npz")
print(f"model file: {(folder / 'letter_g.npz').stat().st_size} bytes")

# The controller: one time step per millisecond of the 2 s trajectory.
CONTROLLER = """
import json, sys, time
import numpy as np
from t2fmp_sklearn.export import load_evaluator

evaluator = load_evaluator(sys.argv[1])
steps = np.arange(0.0, 2.0, 1e-3)
start = time.perf_counter()
worst = 0.0
for t in steps:
    position, velocity, acceleration = evaluator.predict_derivatives([[t]], order=2)
    worst = max(worst, float(np.abs(acceleration).max()))
elapsed = time.perf_counter() - start
at_via = evaluator.predict([[1.0]])[0].tolist()
heavy = {"sklearn", "scipy", "cvxpy", "pandas"}
loaded = sorted({m.split(".")[0] for m in sys.modules} & heavy)
print(json.dumps([len(steps), elapsed / len(steps), worst, at_via, loaded]))
"""
result = subprocess.run(
    [sys.executable, "-c", CONTROLLER, str(folder / "letter_g.npz")],
    capture_output=True,
    text=True,
    check=True,
)
n_steps, per_step, worst, at_via, loaded = json.loads(result.stdout)
print(
    f"{n_steps} steps, {1e6 * per_step:.0f} µs per step (position, velocity, "
    f"acceleration); largest |acceleration| {worst:.3g}"
)
print(f"at the via-point: {np.round(at_via, 6)} (asked {modulated.via_outputs_[0]})")
print(f"heavy libraries loaded by the controller: {loaded or 'none'}")
