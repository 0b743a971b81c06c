"""KMP in any units: Et of ``KMPRegressor()`` over GMR's, as the data are rescaled.

Letters A (H = 10) and G (H = 12), the PbDlib demonstrations when present (else the
embedded letters), in their units (cm, s) and with positions x100 and time x5; and a
generated S-shape with positions in [-50, 0] over t in [0, 1] (8 demonstrations,
seeded). Beside the default KMP (settings relative to the data), the KMP authors'
letter settings (gamma=6, lambda=1). Target: the default within 1.1x GMR's Et.
"""

import numpy as np
import pandas as pd
from _harness import ResultsWriter, run_main
from _letters import LETTERS_IV, N_DEMOS_IV, load_letter, resample

from t2fmp_sklearn.baselines import GMRRegressor, KMPRegressor
from t2fmp_sklearn.metrics import trajectory_error


def s_shape(seed, n_demos=8, n_points=200):
    """An S-like stroke, positions in about [-50, 0], time in [0, 1]."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n_points)
    outputs = []
    for _ in range(n_demos):
        rate, phase = 1 + 0.05 * rng.standard_normal(), 0.1 * rng.standard_normal()
        x = -25 + 25 * np.sin(2 * np.pi * rate * t + phase) * (1 - 0.1 * t)
        outputs.append(np.c_[x, -50 * t + 2 * np.sin(6 * t + phase)])
    X = np.tile(t, n_demos)[:, None]
    return X, np.vstack(outputs), np.repeat(np.arange(n_demos), n_points)


def ratios(X, y, groups, seed):
    """Et of the default and the authors' KMP over GMR's, on the common grid."""
    query = X[groups == groups[0]]

    def error(model):
        return trajectory_error(y, model.fit(X, y).predict(query), groups=groups)

    gmr = error(GMRRegressor(8, random_state=seed))
    authors = KMPRegressor(8, gamma=6.0, mean_regularization=1.0, random_state=seed)
    return {
        "KMP() / GMR": error(KMPRegressor(8, random_state=seed)) / gmr,
        "KMP authors' / GMR": error(authors) / gmr,
    }


def main(args):
    n_points = 50 if args.quick else 200
    rows = []
    for letter in LETTERS_IV[:1] if args.quick else LETTERS_IV:
        demos = resample(
            load_letter(letter, N_DEMOS_IV[letter], seed=args.seed), n_points
        )
        for units, (time_scale, position_scale) in (
            ("as given", (1.0, 1.0)),
            ("positions x100, time x5", (5.0, 100.0)),
        ):
            row = {"data": f"{letter}: {demos.source}", "units": units}
            row |= ratios(
                demos.X * time_scale, demos.y * position_scale, demos.groups, args.seed
            )
            rows.append(row)
    X, y, groups = s_shape(args.seed, n_points=n_points)
    rows.append(
        {"data": "S-shape", "units": "[-50, 0] over [0, 1]"}
        | ratios(X, y, groups, args.seed)
    )
    table = pd.DataFrame(rows).set_index(["data", "units"])
    table["target met (<= 1.1)"] = table["KMP() / GMR"] <= 1.1
    writer = ResultsWriter.from_args(
        args,
        "bench_kmp_units",
        "KMP in any units: Et over GMR's as the data are rescaled",
        notes="8 components for GMR and KMP; Et of the reproduction on the common "
        "time grid against all demonstrations, over GMR's Et on the same data.",
    )
    writer.add_table(table, float_format="{:.3f}")
    writer.write()
    return 0


if __name__ == "__main__":
    run_main(main)
