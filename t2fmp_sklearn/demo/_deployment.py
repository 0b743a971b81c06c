"""Demonstration section: a fitted primitive as a pickle-free file, read by NumPy."""

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from ..baselines import GMRRegressor
from ..export import export_model, load_evaluator
from ._context import median_time
from ._modulation import _learned, _via_points

#: Samples of the trajectory compared between the estimator and its evaluator.
_N_COMPARED = 2000
#: Calls of each one-point time (their median is reported).
_N_REPEATS = 200


def _compare(name, estimator, path, times):
    """One row of the table: the file, the agreement and the one-point times."""
    export_model(estimator, path)
    evaluator = load_evaluator(path)
    dense = np.linspace(times.min(), times.max(), _N_COMPARED)[:, None]
    expected = estimator.predict_derivatives(dense, order=2)
    evaluated = evaluator.predict_derivatives(dense, order=2)
    extent = float(np.max(np.ptp(expected[0], axis=0)))
    scales = [extent] + [float(np.abs(d).max()) for d in expected[1:]]
    one = times[len(times) // 2 : len(times) // 2 + 1]
    step = {  # one control-loop step: positions, and the controller's call
        name: 1e6 * median_time(call, repeat=_N_REPEATS)
        for name, call in {
            "evaluator predict [µs]": lambda: evaluator.predict(one),
            "evaluator derivatives [µs]": lambda: evaluator.predict_derivatives(
                one, order=2
            ),
            "predict [µs]": lambda: estimator.predict(one),
            "derivatives [µs]": lambda: estimator.predict_derivatives(one, order=2),
        }.items()
    }
    return name, {
        "file [kB]": path.stat().st_size / 1e3,
        "max |Δξ| / W": float(np.abs(evaluated[0] - expected[0]).max()) / scales[0],
        "max |Δ velocity| / max": _relative(evaluated[1], expected[1], scales[1]),
        "max |Δ acceleration| / max": _relative(evaluated[2], expected[2], scales[2]),
        **step,
        "derivatives / predict (evaluator)": (
            step["evaluator derivatives [µs]"] / step["evaluator predict [µs]"]
        ),
    }


def _relative(evaluated, expected, scale):
    """Largest difference in units of the largest magnitude."""
    return float(np.abs(evaluated - expected).max()) / max(scale, 1e-300)


def deployment_section(context):
    """Export to a model file and evaluation with NumPy alone (the control loop)."""
    learned, times, (X, y) = _learned(context)
    via_inputs, via_outputs, _ = _via_points(times, learned.predict(times))
    modulated = learned.modulate(via_inputs, via_outputs)
    gmr = GMRRegressor(10, random_state=context.seed).fit(X, y)
    folder = context.output_dir
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch) if folder is None else folder
        folder.mkdir(parents=True, exist_ok=True)
        rows = dict(
            _compare(name, estimator, folder / f"{stem}.npz", times)
            for name, stem, estimator in [
                ("T2FMP", "t2fmp", learned),
                ("T2FMP through 3 via-points", "t2fmp_modulated", modulated),
                ("GMR", "gmr", gmr),
            ]
        )
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "model"
    notes = (
        f"Letter {context.letter}, 10 rules (GMR: 10 components): each fitted model "
        "written by export_model as a versioned NPZ file (arrays and a JSON header, "
        "read with allow_pickle=False) and read back by load_evaluator, which needs "
        "NumPy alone. Differences to the estimator's predict_derivatives over "
        f"{_N_COMPARED} inputs, relative to the trajectory's extent W and to the "
        f"largest velocity and acceleration. Times: medians of {_N_REPEATS} "
        "one-point calls (a control-loop step) with one BLAS thread; predict gives "
        "the position, derivatives is predict_derivatives(X, order=2), the "
        "controller's call (position, velocity and acceleration); the estimator's "
        "times include its input validation."
    )
    return "Deployment: model file and NumPy-only evaluator", table, notes
