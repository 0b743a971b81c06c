"""Obstacles: FMPEC against the DMP obstacle coupling term, side by side.

On the crossing scenes of ``bench_environment.py``'s FMPEC section (a bent line
demonstrated five times across a 2-D disk, a 2-D C, a 3-D sphere and a 3-D cup),
from the same demonstrations and the same fitted environment:

- ``FMPEC`` with its defaults (the learnt T2FMP regulated until certified free);
- ``DMPRegressor().avoid(term)``: the DMP of ``movement_primitives`` integrated
  with its obstacle coupling term (``CouplingTermObstacleAvoidance2D`` / ``3D``,
  the steering term of Park et al. 2008 as in Ijspeert et al. 2013), first at the
  library's default gains, then with the gain ``γ`` hand-tuned by a small search.

The coupling term takes one point obstacle; a point cloud is represented in two
ways: its centroid (one library term), and the fitted environment's 20 G-K cluster
centres (the library's term summed over them, :class:`ObstaclePoints`), the
information FMPEC gets. Every path is measured as FMPEC's are
(:func:`~t2fmp_sklearn.environment.regulation_report`): certified collision-free
by Γ, the smallest Γ at 2001 inputs, the clearance to the clean cloud, the
deviation from its own learnt path (the learnt T2FMP for FMPEC, the DMP without
coupling for the DMP), the length ratio, the refinement test, RMS acceleration and
jerk, and the time. Written to ``bench_obstacles.md`` and ``.csv``.
"""

import time
import warnings

import numpy as np
import pandas as pd
from _fmpec_section import (
    CROSSING,
    FMPEC_POINTS,
    FMPEC_RULES,
    _bent_demos,
    _environment,
    _fmpec_fit,
    _scaled_cloud,
    smoothness_columns,
)
from _harness import ResultsWriter, progress, run_main, time_callable
from threadpoolctl import threadpool_limits

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import DMPRegressor
from t2fmp_sklearn.environment import FREE_MARGIN, regulation_report
from t2fmp_sklearn.environment._certification import check_path, classifier_form

SCENES = (
    "disk (2-D, convex)",
    "c (2-D, non-convex)",
    "sphere (3-D, convex)",
    "cup (3-D, non-convex)",
)
QUICK_SCENES = ("disk (2-D, convex)", "sphere (3-D, convex)")

#: The library's default gains of its obstacle coupling terms.
DEFAULT_GAMMA, DEFAULT_BETA = 1000.0, 20.0 / np.pi
#: The hand-tuning search: γ on a doubling grid (β at its default), smallest first.
# 15.6 ... 64 000, 13 settings: 20 summed centres act as one term 20 times stronger.
GAMMA_GRID = DEFAULT_GAMMA * 2.0 ** np.arange(-6, 7)
QUICK_GRID = DEFAULT_GAMMA * 2.0 ** np.array([0, 2, 4])

#: Obstacle representations: (label, points of the coupling term).
REPRESENTATIONS = ("centroid", "cluster centres")

_N_DENSE = 2001  # inputs of the dense Γ check, as regulation_report's


# ---------------------------------------------------------------------------
# The DMP with a point cloud obstacle
# ---------------------------------------------------------------------------


class ObstaclePoints:
    """The library's obstacle coupling term summed over several point obstacles.

    ``movement_primitives`` offers the term of one point obstacle; this adapter
    adds the term of every point (the library's own acceleration functions, in
    2-D batched over the points).

    Parameters
    ----------
    points : ndarray of shape (n_points, n_dims)
        Obstacle positions, ``n_dims`` 2 or 3.
    gamma, beta : float
        The library's gains, the same for every point.
    """

    def __init__(self, points, gamma=DEFAULT_GAMMA, beta=DEFAULT_BETA):
        self.points = np.atleast_2d(np.asarray(points, dtype=float))
        self.gamma, self.beta = gamma, beta

    def coupling(self, y, yd):
        """Velocity (zero) and acceleration of the coupling at position ``y``.

        Parameters
        ----------
        y, yd : ndarray of shape (n_dims,)

        Returns
        -------
        cd, cdd : ndarray of shape (n_dims,)
        """
        from movement_primitives.dmp import (
            obstacle_avoidance_acceleration_2d,
            obstacle_avoidance_acceleration_3d,
        )

        n_points, n_dims = self.points.shape
        if n_dims == 2:
            # The 2-D function takes batches: every point against the same state.
            cdd = obstacle_avoidance_acceleration_2d(
                np.tile(y, (n_points, 1)), np.tile(yd, (n_points, 1)),
                self.points, self.gamma, self.beta,
            ).reshape(n_points, 2).sum(axis=0)
        else:  # the 3-D function takes one point
            cdd = sum(
                obstacle_avoidance_acceleration_3d(y, yd, p, self.gamma, self.beta)
                for p in self.points
            )
        return np.zeros_like(cdd), cdd


def obstacle_points(representation, cloud, env):
    """The point obstacles standing for a cloud, ndarray of shape (n, n_dims)."""
    if representation == "centroid":
        return cloud.mean(axis=0, keepdims=True)
    return env.cluster_centers_


def coupling_term(points, gamma):
    """The library's own term for one point, the summing adapter for several."""
    from movement_primitives.dmp import (
        CouplingTermObstacleAvoidance2D,
        CouplingTermObstacleAvoidance3D,
    )

    if len(points) > 1:
        return ObstaclePoints(points, gamma, DEFAULT_BETA)
    if points.shape[1] == 2:
        return CouplingTermObstacleAvoidance2D(
            points[0], gamma, DEFAULT_BETA, fast=True
        )
    return CouplingTermObstacleAvoidance3D(points[0], gamma, DEFAULT_BETA)


def _certify(regressor, env, inputs):
    """Certified check of a path; a non-finite rollout is not free."""
    if not np.all(np.isfinite(regressor.rollout_[1])):
        return False, -np.inf
    check = check_path(regressor, env, classifier_form(env), inputs)
    return bool(check.certified), float(check.min_score)


def tune_gamma(dmp, points, env, inputs, grid):
    """The smallest γ of the grid whose path is certified free.

    Returns
    -------
    gamma : float
        The chosen gain; without any certified setting, the one of largest
        certified min Γ.
    found : bool
        Whether a setting of the grid was certified free.
    tried : int
        Settings integrated and checked (the search stops at the first free one).
    seconds : float
        Wall time of the whole search.
    """
    start = time.perf_counter()
    best, best_score = grid[0], -np.inf
    for tried, gamma in enumerate(grid, start=1):
        coupled = dmp.avoid(coupling_term(points, gamma))
        certified, score = _certify(coupled, env, inputs)
        if certified:
            return gamma, True, tried, time.perf_counter() - start
        if score > best_score:
            best, best_score = gamma, score
    return best, False, len(grid), time.perf_counter() - start


# ---------------------------------------------------------------------------
# Measures
# ---------------------------------------------------------------------------


def measure(fmpec, clean, regressor, learnt, reference):
    """The columns of one path against its own learnt path (FMPEC's measures).

    ``reference`` is the :func:`regulation_report` of the learnt path itself.
    """
    report = regulation_report(fmpec, clean, regressor=regressor, learnt=learnt)
    inputs = fmpec.evaluation_inputs_
    dense = np.linspace(inputs.min(), inputs.max(), _N_DENSE)[:, None]
    dense_gamma = fmpec.environment_.score_samples(regressor.predict(dense))
    return {
        "learnt: certified min Γ": reference["certified min Γ"],
        "free (certified)": report["certified"],
        "certified min Γ": report["certified min Γ"],
        "free by Γ (2001 inputs)": bool(dense_gamma.min() >= 1.0),
        "min Γ (2001 inputs)": float(dense_gamma.min()),
        "clearance": report["clearance"],
        "max deviation / W [%]": 100.0 * report["max change / W"],
        "free part moved / W [%]": 100.0 * report["free part moved / W"],
        "length ratio": report["length ratio"],
        **smoothness_columns(report, reference),
    }


def _timed(func, repeat, warmup=1):
    """Median seconds of ``func`` over ``repeat`` runs after ``warmup`` calls."""
    return time_callable(func, repeat=repeat, min_time=0.0, warmup=warmup).median


# ---------------------------------------------------------------------------
# Rows of one scene
# ---------------------------------------------------------------------------


def _fmpec_row(scene, env, repeat):
    """FMPEC at its defaults; the fitted FMPEC (the measuring frame) and its time."""
    _, X, y, groups, cloud, clean, origin = scene
    fmpec = _fmpec_fit(X, y, groups, env, origin)
    learnt = fmpec.original_estimator_
    seconds = _timed(lambda: _fmpec_fit(X, y, groups, env, origin), repeat)
    fit_t2fmp = _timed(
        lambda: Type2FuzzyRegressor(FMPEC_RULES, random_state=0).fit(
            X, y, groups=groups
        ),
        repeat,
    )
    row = {
        "method": "FMPEC (defaults)",
        "γ": np.nan,
        "settings tried": 0,
        **measure(
            fmpec, clean, fmpec.estimator_, learnt,
            regulation_report(fmpec, clean, learnt, learnt),
        ),
        "T [s]": seconds,
        "T / Tc (own learnt fit)": seconds / fit_t2fmp,
        "tuning search [s]": 0.0,
        "hand tuning needed": "no" if fmpec.converged_ else "yes (not converged)",
    }
    return fmpec, row


def _dmp_row(data, fmpec, dmp, points, gamma, repeat):
    """DMP + coupling term at one γ: measures and end-to-end time (fit + rollout)."""
    X, y, groups, clean, reference = data
    coupled = dmp.avoid(coupling_term(points, gamma))
    row = measure(fmpec, clean, coupled, dmp, reference)
    row["T [s]"] = _timed(
        lambda: DMPRegressor().fit(X, y, groups).avoid(coupling_term(points, gamma)),
        repeat,
        warmup=0,
    )
    return row


def _dmp_rows(scene, env, fmpec, args, repeat):
    """DMP + coupling term, every representation, default and tuned γ."""
    _, X, y, groups, cloud, clean, _ = scene
    dmp = DMPRegressor().fit(X, y, groups)
    fit_dmp = _timed(lambda: DMPRegressor().fit(X, y, groups), repeat)
    grid = QUICK_GRID if args.quick else GAMMA_GRID
    data = (X, y, groups, clean, regulation_report(fmpec, clean, dmp, dmp))
    rows = []
    # Quick runs: the centroid only (the summed terms take 1-4 s per rollout).
    for representation in REPRESENTATIONS[:1] if args.quick else REPRESENTATIONS:
        points = obstacle_points(representation, cloud, env)
        method = f"DMP + coupling, {representation}"
        default = _dmp_row(data, fmpec, dmp, points, DEFAULT_GAMMA, repeat)
        gamma, found, tried, search = tune_gamma(
            dmp, points, env, fmpec.evaluation_inputs_, grid
        )
        tuned = _dmp_row(data, fmpec, dmp, points, gamma, repeat)
        if default["free (certified)"]:
            needed = "no (default free)"
        else:
            needed = "yes" if found else f"yes, none free on {len(grid)} settings"
        for label, row, value, settings, seconds, flag in (
            ("default", default, DEFAULT_GAMMA, 0, 0.0, "-"),
            ("tuned", tuned, gamma, tried, search, needed),
        ):
            rows.append(
                {
                    "method": f"{method}, {label} γ",
                    "γ": value,
                    "settings tried": settings,
                    **row,
                    "T / Tc (own learnt fit)": row["T [s]"] / fit_dmp,
                    "tuning search [s]": seconds,
                    "hand tuning needed": flag,
                }
            )
    return rows


def scene_rows(scene, args):
    """Every method's row on one scene, with times relative to FMPEC's."""
    name, X, y, groups, cloud, clean, origin = scene
    repeat = 1 if args.quick else 3
    env = _environment(cloud, args.seed)
    fmpec, fmpec_row = _fmpec_row(scene, env, repeat)
    rows = [fmpec_row, *_dmp_rows(scene, env, fmpec, args, repeat)]
    for row in rows:
        row["T / T FMPEC"] = row["T [s]"] / fmpec_row["T [s]"]
        row["(T + tuning) / T FMPEC"] = (
            row["T [s]"] + row["tuning search [s]"]
        ) / fmpec_row["T [s]"]
    return [{"scene": name, "N_P": len(cloud), **row} for row in rows]


def scenes(args):
    """The crossing scenes ``(name, X, y, groups, cloud, clean, origin)``."""
    built = []
    for name in QUICK_SCENES if args.quick else SCENES:
        dim, start, end, bend, lift, shape, scale, outliers, origin = CROSSING[name]
        X, y, groups = _bent_demos(dim, start, end, bend, lift, args.seed)
        cloud, clean = _scaled_cloud(shape, scale, 0.0, outliers, args.seed)
        built.append((name, X, y, groups, cloud, clean, np.array(origin, float)))
    return built


# ---------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------


def summary(table):
    """Per method: the measures over all scenes."""
    grouped = table.groupby("method", sort=False)
    return pd.DataFrame(
        {
            "scenes": grouped.size(),
            "free (certified)": grouped["free (certified)"].sum(),
            "free by Γ (2001 inputs)": grouped["free by Γ (2001 inputs)"].sum(),
            "worst certified min Γ": grouped["certified min Γ"].min(),
            "min clearance": grouped["clearance"].min(),
            "median max deviation / W [%]": grouped["max deviation / W [%]"].median(),
            "max free part moved / W [%]": grouped["free part moved / W [%]"].max(),
            "max length ratio": grouped["length ratio"].max(),
            "min acceleration ratio": grouped["acceleration ratio"].min(),
            "median RMS acceleration": grouped["RMS acceleration"].median(),
            "median RMS jerk": grouped["RMS jerk"].median(),
            "median RMS jerk / learnt": grouped["RMS jerk / learnt"].median(),
            "median T / T FMPEC": grouped["T / T FMPEC"].median(),
            "median (T + tuning) / T FMPEC": grouped["(T + tuning) / T FMPEC"].median(),
            "scenes needing hand tuning": grouped["hand tuning needed"].agg(
                lambda flags: int(sum(str(f).startswith("yes") for f in flags))
            ),
        }
    )


def _best(free, column):
    """The method of the smallest value of ``column`` among the free rows."""
    if free.empty:
        return "-"
    best = free.loc[free[column].idxmin()]
    return f"{best['method']} ({best[column]:.3g})"


def verdict(table):
    """Per scene: which methods are certified free, and which of those wins.

    Only certified-free paths compete; the winner's value is in brackets.
    """
    rows = []
    for scene, rows_of_scene in table.groupby("scene", sort=False):
        free = rows_of_scene[rows_of_scene["free (certified)"]]
        rows.append(
            {
                "scene": scene,
                "certified free": ", ".join(free["method"]) or "none",
                "least max deviation / W [%]": _best(free, "max deviation / W [%]"),
                "least free part moved / W [%]": _best(free, "free part moved / W [%]"),
                "least length ratio": _best(free, "length ratio"),
                "least RMS acceleration": _best(free, "RMS acceleration"),
                "least RMS jerk": _best(free, "RMS jerk"),
                "least (T + tuning) / T FMPEC": _best(free, "(T + tuning) / T FMPEC"),
            }
        )
    return pd.DataFrame(rows).set_index("scene")


#: Measures of the head-to-head table: column, True when larger is better.
HEAD_TO_HEAD = (
    ("clearance", True),
    ("max deviation / W [%]", False),
    ("free part moved / W [%]", False),
    ("length ratio", False),
    ("RMS acceleration", False),
    ("RMS jerk", False),
    ("(T + tuning) / T FMPEC", False),
)


def head_to_head(table):
    """Per measure: scenes where FMPEC beats the best certified-free DMP row.

    A scene without a certified-free DMP row counts for FMPEC.
    """
    rows = []
    for column, larger in HEAD_TO_HEAD:
        fmpec_wins, fmpec_values, dmp_values = 0, [], []
        for _, scene in table.groupby("scene", sort=False):
            ours = scene[scene["method"] == "FMPEC (defaults)"][column].iloc[0]
            free = scene["method"].str.startswith("DMP") & scene["free (certified)"]
            best = scene[free][column].agg("max" if larger else "min")  # NaN: none
            fmpec_wins += bool(
                np.isnan(best) or (ours > best if larger else ours < best)
            )
            fmpec_values.append(ours)
            dmp_values.append(best)
        rows.append(
            {
                "measure": column + (" (larger is better)" if larger else ""),
                "scenes": len(fmpec_values),
                "FMPEC better": fmpec_wins,
                "best free DMP better": len(fmpec_values) - fmpec_wins,
                "FMPEC: min": min(fmpec_values),
                "FMPEC: max": max(fmpec_values),
                "best free DMP: min": np.nanmin(dmp_values),
                "best free DMP: max": np.nanmax(dmp_values),
            }
        )
    return pd.DataFrame(rows).set_index("measure")


NOTES = f"""\
Same demonstrations for both methods ({FMPEC_POINTS}-point bent lines, 5 per scene,
as `bench_environment_fmpec`), the same `EnvironmentClassifier(20, gain=2)` fitted on
the scene's cloud. FMPEC: `FMPEC(Type2FuzzyRegressor({FMPEC_RULES}), env,
origin=<the scene's>, evaluation_inputs={FMPEC_POINTS})`, defaults otherwise (minimal
regulation). DMP: `DMPRegressor()` (50 weights per output, α_y = 25, β_y = 6.25) on
the pointwise mean of the demonstrations, then `.avoid(term)` with the obstacle
coupling term of `movement_primitives` (`CouplingTermObstacleAvoidance2D/3D`:
acceleration γ R ẏ θ exp(−β θ), θ the angle between the velocity and the direction
to the obstacle point; it does not depend on the distance to the obstacle). The
library's defaults: γ = {DEFAULT_GAMMA:g}, β = 20/π. Obstacle representation:
`centroid` = one library term at the mean of the cloud; `cluster centres` = the
library's term summed over the environment's 20 G-K cluster centres (the adapter
`ObstaclePoints` of this script, same γ and β per centre). Hand tuning: γ on the
doubling grid {", ".join(f"{g:.4g}" for g in GAMMA_GRID)} ({len(GAMMA_GRID)} settings,
β at its default), smallest first; the criterion is the smallest γ whose path is
certified free (`check_path` against the environment between the {FMPEC_POINTS}
evaluation inputs, as FMPEC's own convergence test); the search stops there
(`settings tried`).
Without a free setting, the γ of largest certified min Γ is kept and the row says
so. `hand tuning needed`: whether the library's default γ left the path colliding.

Measures (`regulation_report`, as `bench_environment_fmpec`), each path against its
OWN learnt path (FMPEC: the learnt T2FMP; DMP: the DMP without coupling), both
sampled on 2001 inputs: `learnt: certified min Γ` of that learnt path (< 1: it
collides); `free (certified)` and `certified min Γ`; `min Γ (2001 inputs)`: the
environment's `score_samples` on the dense path (≥ 1 free); `clearance`: the
smallest distance to the clean cloud of a path free by Γ, minus the penetration
depth into Γ < 1 of a colliding one (`signed_clearance`; scene units; the scenes'
extent W is about 4); `max deviation`, `free part moved` (where the learnt path is
at least {FREE_MARGIN:g} W from the cloud) in % of W; `length ratio`; the refinement
test (velocity ratio and acceleration ratio, about 4 for a C² path: the DMP's
rollout is splined, FMPEC's T2FMP is analytic); RMS acceleration and jerk, and their
ratio to
the learnt path's. Times: `T` is end to end (FMPEC.fit with the T2FMP
identification; DMP fit + integration with the term), median of the repeats; `T /
Tc` relative to the method's own learnt fit (T2FMP identification; DMP fit) in the
same run; `tuning search` the wall time of the γ search (rollouts and certified
checks); ratios to FMPEC's T in the same scene. The summed 3-D term loops over the
centres in Python (the library's 3-D function takes one point); the 2-D one is
batched. One BLAS/OpenMP thread."""


def main(args):
    writer = ResultsWriter.from_args(
        args,
        "bench_obstacles",
        "Obstacles: FMPEC against the DMP obstacle coupling term",
        notes=NOTES,
        libraries=("t2fmp-sklearn", "numpy", "scipy", "scikit-learn", "cvxpy",
                   "movement_primitives"),
    )
    rows = []
    with threadpool_limits(1), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # convergence warnings: in the table
        for scene in progress(scenes(args), "scenes"):
            rows += scene_rows(scene, args)
    table = pd.DataFrame(rows)
    writer.add_table(
        head_to_head(table),
        heading="FMPEC against the best certified-free DMP, per measure",
        notes=(
            "Per scene, FMPEC (defaults) against the best value of any DMP row "
            "(either obstacle representation, default or tuned γ) whose path is "
            "certified free; the ranges are over the scenes."
        ),
        float_format="{:.3g}",
    )
    writer.add_table(verdict(table), heading="Who wins where")
    writer.add_table(
        summary(table), heading="Summary over the scenes", float_format="{:.3g}"
    )
    writer.add_table(
        table.set_index(["scene", "method"]), heading="Per scene", float_format="{:.3g}"
    )
    writer.write()


if __name__ == "__main__":
    run_main(main)
