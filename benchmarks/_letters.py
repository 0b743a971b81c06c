"""Shared helpers of the trajectory-reproduction benchmarks (Tables I-VI of the paper).

Data: the PbDlib 2Dletters demonstrations when the shared data folder holds them
(``<data>/2Dletters/<L>.mat``, 200 points, dt = 0.01), else the project's embedded
letter generator with the same layout. Methods: the T2FMP and its type-1 version in
the measured-better default configuration and in the paper's printed one, beside the
GMR, KMP, HSMM and ``gmr``-package baselines, all built by :data:`METHODS`.

:func:`evaluate` fits one method over several seeds and returns the median fit time
Tc and the mean (and standard deviation over seeds) of Et and St of the reproduced
trajectory, the quantities of the paper's tables.
"""

import os
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from _harness import ResultsWriter, progress, shared_data_dir
from scipy.interpolate import CubicSpline
from sklearn.exceptions import ConvergenceWarning

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import (
    DMPRegressor,
    GMRRegressor,
    HSMMRegressor,
    KMPRegressor,
    ProMPRegressor,
)
from t2fmp_sklearn.datasets import load_demonstrations, make_letter_demos
from t2fmp_sklearn.fuzzy import PAPER_PARAMETERS
from t2fmp_sklearn.metrics import (
    demonstration_mean,
    demonstration_median,
    rms_acceleration,
    rms_jerk,
    smoothness,
    trajectory_error,
)

#: Standard deviation of the i.i.d. Gaussian noise of the noisy demonstrations
#: (Table V, Fig. 7), in position units (the letters are about 18 units tall).
NOISE_STD = 0.5

#: Letters of Tables IV-VI and their numbers of demonstrations H in the paper.
LETTERS_IV = ["A", "G"]
N_DEMOS_IV = {"A": 10, "G": 12}


# ---------------------------------------------------------------------------
# Data
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Demos:
    """Aligned demonstrations stacked row by row.

    Attributes
    ----------
    X : ndarray of shape (n_demos * n_points, n_inputs)
        Inputs (the time column, or other letters' positions in Table III).
    y : ndarray of shape (n_demos * n_points, n_outputs)
        Outputs (pen positions).
    groups : ndarray of shape (n_demos * n_points,)
        Demonstration id 0..n_demos-1, rows of a demonstration contiguous.
    source : str
        What the data are, for the notes of a results file.
    """

    X: np.ndarray
    y: np.ndarray
    groups: np.ndarray
    source: str

    @property
    def n_demos(self):
        return int(self.groups.max()) + 1

    @property
    def n_points(self):
        return self.X.shape[0] // self.n_demos

    def first(self, n_demos):
        """The first ``n_demos`` demonstrations."""
        keep = self.groups < n_demos
        return replace(self, X=self.X[keep], y=self.y[keep], groups=self.groups[keep])

    def query(self):
        """Inputs of the reproduction: the pointwise mean input trajectory.

        For a time input, every demonstration has the same time grid and this is
        the grid itself.
        """
        return demonstration_mean(self.X, self.groups).reshape(self.n_points, -1)


def real_letter_path(letter):
    """Path of the PbDlib demonstrations of ``letter``, or None when absent."""
    data_dir = shared_data_dir()
    if data_dir is None:
        return None
    path = data_dir / "2Dletters" / f"{letter}.mat"
    return path if path.is_file() else None


def available_sources(letters):
    """``["real", "embedded"]`` if every letter has real data, else ``["embedded"]``."""
    if all(real_letter_path(letter) is not None for letter in letters):
        return ["real", "embedded"]
    return ["embedded"]


def load_letter(letter, n_demos, *, source="auto", seed=0):
    """Demonstrations of a letter: real (PbDlib) or embedded (generated).

    Parameters
    ----------
    letter : str
        Capital letter.
    n_demos : int
        Number of demonstrations H wanted; real files with fewer give all theirs.
    source : {"auto", "real", "embedded"}, default="auto"
        ``"auto"``: real when present, else embedded.
    seed : int, default=0
        Seed of the embedded generator.

    Returns
    -------
    demos : Demos
    """
    path = real_letter_path(letter)
    if source == "real" and path is None:
        raise FileNotFoundError(f"No real demonstrations of letter {letter}.")
    if source != "embedded" and path is not None:
        X, y, groups = load_demonstrations(path)
        demos = Demos(X, y, groups, f"PbDlib 2Dletters {letter}.mat")
        return demos.first(n_demos)
    X, y, groups = make_letter_demos(letter, n_demos=n_demos, random_state=seed)
    return Demos(
        X, y, groups, f"embedded letter {letter} (make_letter_demos, seed {seed})"
    )


def resample(demos, n_points):
    """Resample every demonstration to ``n_points`` along time with a cubic spline.

    The new time grid spans the same interval as the old one, evenly spaced; inputs
    and outputs are interpolated by one not-a-knot cubic spline per demonstration
    (:class:`scipy.interpolate.CubicSpline` along the time axis of all of them).
    """
    if n_points == demos.n_points:
        return demos
    shape = (demos.n_demos, demos.n_points)
    time_grid = demos.X[: demos.n_points, 0]
    new_time = np.linspace(time_grid[0], time_grid[-1], n_points)
    values = np.concatenate([demos.X, demos.y], axis=1).reshape(*shape, -1)
    new = CubicSpline(time_grid, values, axis=1)(new_time)
    new = new.reshape(demos.n_demos * n_points, -1)
    n_inputs = demos.X.shape[1]
    return replace(
        demos,
        X=new[:, :n_inputs],
        y=new[:, n_inputs:],
        groups=np.repeat(np.arange(demos.n_demos), n_points),
        source=f"{demos.source}, resampled to {n_points} points",
    )


def with_noise(demos, std, seed):
    """The demonstrations with i.i.d. Gaussian noise of ``std`` on every output."""
    rng = np.random.default_rng(seed)
    noisy = demos.y + rng.normal(scale=std, size=demos.y.shape)
    return replace(demos, y=noisy, source=f"{demos.source} + N(0, {std}^2) noise")


def threads_note():
    """The BLAS/OpenMP thread settings of this run, for the notes."""
    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")
    settings = ", ".join(f"{n}={os.environ.get(n, 'unset')}" for n in names)
    return (
        f"Threads: {settings} (timing runs use 1: the machine is shared and "
        "two-threaded BLAS on small matrices is slower under contention)."
    )


# ---------------------------------------------------------------------------
# Methods
# ---------------------------------------------------------------------------


def _gmr_package(n_components, seed):
    """``gmr.sklearn.GaussianMixtureRegressor`` (extra ``bench``), k-means++ start."""
    try:
        from gmr.sklearn import GaussianMixtureRegressor
    except ImportError as exc:
        raise ImportError(
            'The gmr package is needed: pip install "t2fmp-sklearn[bench]".'
        ) from exc
    return GaussianMixtureRegressor(
        n_components, init_params="kmeans++", random_state=seed
    )


def _fuzzy(paper=False, type1=False):
    """Factory of a Type2FuzzyRegressor configuration."""
    options = {}
    if paper:
        options.update(PAPER_PARAMETERS)
    if type1:
        options.update(membership_spread=0.0, output_spread=False)

    def make(n_clusters, seed):
        return Type2FuzzyRegressor(n_clusters, random_state=seed, **options)

    return make


#: Method name -> factory ``(n_components, seed) -> estimator``.
METHODS = {
    "HSMM": lambda n, seed: HSMMRegressor(n),
    "GMR": lambda n, seed: GMRRegressor(n, random_state=seed),
    "gmr package": _gmr_package,
    "KMP": lambda n, seed: KMPRegressor(n, random_state=seed),
    "ProMP": lambda n, seed: ProMPRegressor(),
    "DMP": lambda n, seed: DMPRegressor(),
    "Type-1": _fuzzy(type1=True),
    "T2FMP": _fuzzy(),
    "T2FMP (paper-exact)": _fuzzy(paper=True),
    "Type-1 (paper-exact)": _fuzzy(paper=True, type1=True),
}

#: How each method is configured, for the notes of the results files.
METHODS_NOTE = (
    "Methods: `GMR` = `GMRRegressor` (scikit-learn GaussianMixture, full covariances, "
    "k-means init); `gmr package` = `gmr.sklearn.GaussianMixtureRegressor` "
    "(init_params='kmeans++'); `KMP` = `KMPRegressor` (GMR reference, defaults "
    "relative to the data: gamma = 20/Var(t), lambda = 0.2/Var(y), about 60 and "
    "0.01 on the letters); `HSMM` = `HSMMRegressor` (hmmlearn's EM of a "
    "left-to-right Gaussian HMM over [t, y], full covariances, a Gaussian duration "
    "per state from its occupancy, reproduced by the duration-only forward "
    "variable; deterministic, so its seeds differ only in time); `ProMP` = "
    "`ProMPRegressor()` (movement_primitives, 20 "
    "basis functions per output; its number of weights is not the number of "
    "components); `DMP` = `DMPRegressor()` (movement_primitives, 50 weights per "
    "output, fitted to the mean demonstration); `T2FMP` = "
    "`Type2FuzzyRegressor` defaults (antecedent='marginal', interval='proportional', "
    "softening=3, consequent='global'); `T2FMP (paper-exact)` = "
    "`fuzzy.PAPER_PARAMETERS` (antecedent='paper', interval='clip', softening=0, "
    "consequent='local': Eqs. (9), (12) and (15) as printed); `Type-1` variants add "
    "membership_spread=0.0, output_spread=False. Each method is fitted on the "
    "stacked demonstrations (inputs, outputs, groups) and reproduces one trajectory "
    "at the common inputs. `RMS acc` and `RMS jerk`: root mean square of the second "
    "and third derivatives of the reproduction by finite differences, on 2 000 "
    "evenly spaced inputs over the demonstrated range for a time input (per sample "
    "index of the common query inputs otherwise), in position units per s² and s³."
)


#: The package's estimators, fitted with the demonstration labels.
_TAKE_GROUPS = (
    Type2FuzzyRegressor,
    GMRRegressor,
    HSMMRegressor,
    KMPRegressor,
    ProMPRegressor,
    DMPRegressor,
)


def _fit(model, demos):
    """Fit, passing the demonstration labels to the estimators that take them."""
    if isinstance(model, _TAKE_GROUPS):
        return model.fit(demos.X, demos.y, groups=demos.groups)
    return model.fit(demos.X, demos.y)


def _predict(model, X):
    """Reproduction and its standard deviation (None when the method has none)."""
    if isinstance(
        model,
        Type2FuzzyRegressor
        | GMRRegressor
        | KMPRegressor
        | ProMPRegressor
        | HSMMRegressor,
    ):
        return model.predict(X, return_std=True)
    return model.predict(X), None


@dataclass
class Evaluation:
    """Tc, Et and St of one method over several seeds.

    Attributes
    ----------
    times : list of float
        Fit time of every seed, in seconds.
    errors, smoothnesses, clean_errors : list of float
        Et, St and Et against the reference demonstrations, per seed.
    own_errors : list of float
        Et of the reproductions from every demonstration's own inputs, per seed
        (empty unless asked for).
    n_iter : list
        G-K (or EM) iteration counts of every seed's fit.
    n_warnings : int
        Convergence warnings raised by the fits.
    trajectory, std : ndarray of shape (n_points, n_outputs) or None
        The first seed's reproduction and band (for the figures).
    accelerations, jerks : list of float
        RMS acceleration and jerk of the reproduction, per seed
        (:func:`executed_smoothness`).
    """

    times: list
    errors: list
    smoothnesses: list
    clean_errors: list
    own_errors: list
    n_iter: list
    n_warnings: int
    trajectory: np.ndarray
    std: np.ndarray
    accelerations: list
    jerks: list

    def summary(self):
        """Row of a table: Tc median, Et, St, RMS acceleration and jerk over seeds."""
        row = {
            "Tc [s]": float(np.median(self.times)),
            "Et": float(np.mean(self.errors)),
            "Et sd": float(np.std(self.errors)),
            "St": float(np.mean(self.smoothnesses)),
            "St sd": float(np.std(self.smoothnesses)),
            "RMS acc": float(np.mean(self.accelerations)),
            "RMS jerk": float(np.mean(self.jerks)),
        }
        if self.own_errors:
            row["Et (own inputs)"] = float(np.mean(self.own_errors))
        return row


def evaluate(factory, n_components, demos, seeds, *, reference=None, own_inputs=False):
    """Fit a method once per seed, timing the fit, and score its reproduction.

    Parameters
    ----------
    factory : callable
        ``(n_components, seed) -> estimator``, as the values of :data:`METHODS`.
    n_components : int
        Components, clusters or rules.
    demos : Demos
        Training demonstrations.
    seeds : sequence of int
        One fit per seed.
    reference : Demos, default=None
        Demonstrations the ``clean_errors`` are measured against (the clean data
        of a noisy set); None means ``demos``.
    own_inputs : bool, default=False
        Also reproduce every demonstration from its own inputs (one prediction
        per training row) and record that Et in ``own_errors``; for inputs other
        than a common time grid.

    Returns
    -------
    evaluation : Evaluation
    """
    reference = demos if reference is None else reference
    query = demos.query()
    times, errors, smooth, clean, own, n_iter = [], [], [], [], [], []
    accelerations, jerks = [], []
    trajectory = std = None
    n_warnings = 0
    for seed in seeds:
        model = factory(n_components, seed)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            start = time.perf_counter()
            _fit(model, demos)
            times.append(time.perf_counter() - start)
        for caught_warning in caught:  # count convergence, pass the others on
            if issubclass(caught_warning.category, ConvergenceWarning):
                n_warnings += 1
            else:
                warnings.warn_explicit(
                    caught_warning.message,
                    caught_warning.category,
                    caught_warning.filename,
                    caught_warning.lineno,
                )
        mean, band = _predict(model, query)
        errors.append(trajectory_error(demos.y, mean, groups=demos.groups))
        clean.append(trajectory_error(reference.y, mean, groups=reference.groups))
        smooth.append(smoothness(mean))
        acceleration, jerk = executed_smoothness(model.predict, query)
        accelerations.append(acceleration)
        jerks.append(jerk)
        n_iter.append(_iterations(model))
        if own_inputs:
            own.append(
                trajectory_error(demos.y, model.predict(demos.X), groups=demos.groups)
            )
        if trajectory is None:
            trajectory, std = mean, band
    return Evaluation(
        times,
        errors,
        smooth,
        clean,
        own,
        n_iter,
        n_warnings,
        trajectory,
        std,
        accelerations,
        jerks,
    )


#: Inputs on which the smoothness of a time-indexed reproduction is measured.
SMOOTHNESS_POINTS = 2000


def executed_smoothness(predict, query):
    """RMS acceleration and jerk of a reproduction, by finite differences.

    A single (time) input: ``predict`` on :data:`SMOOTHNESS_POINTS` evenly spaced
    inputs over the range of ``query``. Several inputs: the reproduction at the
    query inputs, per sample index (a path through the input space has no time).

    Returns
    -------
    acceleration, jerk : float
    """
    if query.shape[1] == 1:
        t = np.linspace(query.min(), query.max(), SMOOTHNESS_POINTS)
        trajectory = predict(t[:, None])
    else:
        t = np.arange(query.shape[0], dtype=float)
        trajectory = predict(query)
    return rms_acceleration(trajectory, t), rms_jerk(trajectory, t)


def _iterations(model):
    """Iteration count of a fitted model: G-K per output, or EM."""
    if isinstance(
        model, KMPRegressor | GMRRegressor | Type2FuzzyRegressor | HSMMRegressor
    ):
        return np.asarray(model.n_iter_).tolist()
    return None


def pointwise_rows(demos, reference=None):
    """Rows for the pointwise mean and geometric median of the demonstrations.

    The geometric median is the trajectory of smallest Et: the floor of every
    method's Et on these demonstrations.
    """
    reference = demos if reference is None else reference
    rows = {}
    for name, summary in (
        ("pointwise mean", demonstration_mean),
        ("pointwise geometric median (Et floor)", demonstration_median),
    ):
        start = time.perf_counter()
        trajectory = summary(demos.y, demos.groups)
        elapsed = time.perf_counter() - start
        rows[name] = {
            "Tc [s]": elapsed,
            "Et": trajectory_error(demos.y, trajectory, groups=demos.groups),
            "Et sd": 0.0,
            "St": smoothness(trajectory),
            "St sd": 0.0,
            **_sampled_smoothness(trajectory, demos),
            "Et clean": trajectory_error(
                reference.y, trajectory, groups=reference.groups
            ),
            "trajectory": trajectory,
        }
    return rows


def _sampled_smoothness(trajectory, demos):
    """RMS acceleration and jerk of a trajectory at the demonstrations' samples."""
    query = demos.query()
    t = query[:, 0] if query.shape[1] == 1 else np.arange(len(query), dtype=float)
    return {
        "RMS acc": rms_acceleration(trajectory, t),
        "RMS jerk": rms_jerk(trajectory, t),
    }


def sweep(parameter, values, case, method_names, seeds, *, own_inputs=False):
    """Tables of Tc, Et, St of several methods over the values of one parameter.

    Parameters
    ----------
    parameter : str
        Name of the swept parameter (the index of the tables).
    values : sequence
        Its values.
    case : callable
        ``value -> (demos, n_components)``.
    method_names : sequence of str
        Keys of :data:`METHODS`.
    seeds : sequence of int
        One fit per seed and method.
    own_inputs : bool, default=False
        Also give ``Et (own inputs)`` (see :func:`evaluate`).

    Returns
    -------
    tables : dict
        Method name -> DataFrame indexed by ``parameter``, with the columns of
        :meth:`Evaluation.summary`, ``Et floor`` (the Et of the pointwise
        geometric median of the same demonstrations) and ``G-K iterations``
        (per output model, first seed) and ``not converged`` (fits with a
        convergence warning).
    """
    rows = {name: [] for name in method_names}
    for value in progress(values, parameter):
        demos, n_components = case(value)
        floor = pointwise_rows(demos)["pointwise geometric median (Et floor)"]["Et"]
        for name in method_names:
            evaluation = evaluate(
                METHODS[name], n_components, demos, seeds, own_inputs=own_inputs
            )
            rows[name].append(
                {
                    parameter: value,
                    **evaluation.summary(),
                    "Et floor": floor,
                    "G-K iterations": str(evaluation.n_iter[0]),
                    "not converged": evaluation.n_warnings,
                }
            )
    return {name: pd.DataFrame(r).set_index(parameter) for name, r in rows.items()}


#: Methods of the comparisons of Tables IV and V, in table order.
COMPARED = [
    "HSMM",
    "GMR",
    "gmr package",
    "KMP",
    "ProMP",
    "DMP",
    "Type-1",
    "T2FMP",
    "T2FMP (paper-exact)",
    "Type-1 (paper-exact)",
]

#: Row of the paper whose figures stand beside each of our rows.
PAPER_ROW = {
    "HSMM": "HSMM",
    "GMR": "GMR",
    "KMP": "KMP",
    "Type-1": "Type-1",
    "T2FMP": "T2FMP",
    "T2FMP (paper-exact)": "T2FMP",
    "Type-1 (paper-exact)": "Type-1",
}

RATIOS = {
    "Tc/Tc(T2FMP)": ("Tc [s]", "T2FMP"),
    "Et/Et(GMR)": ("Et", "GMR"),
    "St/St(GMR)": ("St", "GMR"),
    "acc/acc(GMR)": ("RMS acc", "GMR"),
    "jerk/jerk(GMR)": ("RMS jerk", "GMR"),
}


def _with_ratios(table):
    """Add the ratio columns of :data:`RATIOS` to a table indexed by method."""
    for column, (quantity, peer) in RATIOS.items():
        table[column] = table[quantity] / table.loc[peer, quantity]
    return table


def paper_table(paper, index):
    """The paper's Tc, Et, St and their ratios, aligned on our rows.

    Parameters
    ----------
    paper : dict
        Paper method name -> (Tc, Et, St).
    index : pandas.Index
        Our rows (method names).

    Returns
    -------
    table : pandas.DataFrame
        Columns ``Tc [s]``, ``Et``, ``St`` and the ratios; rows without a paper
        counterpart are empty.
    """
    ours = pd.DataFrame(paper, index=["Tc [s]", "Et", "St"]).T
    ours["RMS acc"] = ours["RMS jerk"] = np.nan  # not reported by the paper
    ours = _with_ratios(ours).drop(
        columns=["RMS acc", "RMS jerk", "acc/acc(GMR)", "jerk/jerk(GMR)"]
    )
    rows = [PAPER_ROW.get(name) for name in index]
    table = ours.reindex(rows)
    table.index = index
    return table


def compare_methods(demos, n_components, seeds, *, reference=None):
    """Table IV/V rows: every compared method, the pointwise rows, and the ratios.

    Parameters
    ----------
    demos : Demos
        Training demonstrations (noisy ones for Table V).
    n_components : int
        Components, clusters or rules of every method.
    seeds : sequence of int
        One fit per seed and method.
    reference : Demos, default=None
        Clean demonstrations, for the ``Et clean`` column; None: no such column.

    Returns
    -------
    table : pandas.DataFrame
        Indexed by method; columns Tc, Et, St (with sd over the seeds), ``Et
        clean`` when ``reference`` is given, the ratios ``Tc/Tc(T2FMP)``,
        ``Et/Et(GMR)``, ``St/St(GMR)`` and ``not converged``.
    reproductions : dict
        Method name -> (trajectory, std or None) of the first seed.
    """
    rows, reproductions = {}, {}
    for name in COMPARED:
        evaluation = evaluate(
            METHODS[name], n_components, demos, seeds, reference=reference
        )
        rows[name] = evaluation.summary()
        rows[name]["Et clean"] = float(np.mean(evaluation.clean_errors))
        rows[name]["not converged"] = evaluation.n_warnings
        reproductions[name] = (evaluation.trajectory, evaluation.std)
    for name, row in pointwise_rows(demos, reference).items():
        reproductions[name] = (row.pop("trajectory"), None)
        rows[name] = row
    table = _with_ratios(pd.DataFrame.from_dict(rows, orient="index"))
    table.index.name = "method"
    columns = ["Tc [s]", "Et", "Et sd", "St", "St sd", "RMS acc", "RMS jerk"]
    if reference is not None:
        columns.append("Et clean")
    table = table[[*columns, *RATIOS, "not converged"]]
    return table, reproductions


def run_comparison(args, *, name, title, paper, noise_std=None, figure):
    """Tables IV and V: every method on letters A and G, one section per case.

    Cases: each data source (real when present, and embedded), each letter (A with
    H = 10, G with H = 12 demonstrations, as the paper), 8 and 16 components. The
    paper's figures stand beside the 8-component sections.

    Parameters
    ----------
    args : argparse.Namespace
        The common flags.
    name, title : str
        Results file stem and title.
    paper : dict
        Letter -> paper method -> (Tc, Et, St).
    noise_std : float, default=None
        Standard deviation of the noise added to the demonstrations (Table V);
        None: clean demonstrations.
    figure : str
        Stem of the PNG of the reproductions (8 components, first source).
    """
    n_seeds, n_points = (1, 50) if args.quick else (5, 200)
    seeds = [args.seed + i for i in range(n_seeds)]
    sources, components = available_sources(LETTERS_IV), (8, 16)
    if args.quick:
        sources, components = sources[:1], (8,)
    warm_up(COMPARED)
    cases = [
        (s, letter, k) for s in sources for letter in LETTERS_IV for k in components
    ]
    sections, figure_rows, data_notes = [], [], {}
    for source, letter, n_components in progress(cases, "cases"):
        clean = load_letter(letter, N_DEMOS_IV[letter], source=source, seed=args.seed)
        clean = resample(clean, n_points)
        demos, reference = clean, None
        if noise_std is not None:
            demos = with_noise(clean, noise_std, (args.seed, ord(letter)))
            reference = clean
        table, reproductions = compare_methods(
            demos, n_components, seeds, reference=reference
        )
        data_notes[(source, letter)] = demos.source
        sections.append((source, letter, n_components, demos.n_demos, table))
        if source == sources[0] and n_components == 8:
            shown = ["HSMM", "GMR", "KMP", "Type-1", "T2FMP", "T2FMP (paper-exact)"]
            figure_rows.append(
                (f"{letter} ({source})", demos, {m: reproductions[m] for m in shown})
            )
    noise_note = (
        ""
        if noise_std is None
        else (
            f"Noise: i.i.d. Gaussian, std {noise_std} position units on every "
            "coordinate of every sample (the paper shows its noisy demonstrations "
            "in Fig. 7(a) but gives no magnitude), drawn once per letter with "
            "numpy default_rng((seed, ord(letter))). Et is measured against the "
            "noisy training demonstrations, as the paper defines it; `Et clean` "
            "against the clean ones. "
        )
    )
    writer = ResultsWriter.from_args(
        args,
        name,
        title,
        notes=(
            "Data: " + "; ".join(data_notes.values()) + ". Letter A with its first "
            "10 demonstrations and G with its first 12, as the paper. "
            f"{noise_note}{n_seeds} seed(s) ({seeds[0]}..{seeds[-1]}) per method: "
            "Tc is the median fit time (one fit per seed), Et and St the mean over "
            "the seeds (`sd`: their standard deviation over the seeds). Ratios: "
            "`Tc/Tc(T2FMP)` divides by our default T2FMP's Tc, `Et/Et(GMR)` and "
            "`St/St(GMR)` by GMRRegressor's, all of the same section (same data, "
            "same number of components); the paper's ratios are computed from its "
            "own figures. The paper's T2FMP and Type-1 figures stand beside both of "
            "our configurations of each. HSMM (the paper's first row) is measured: "
            "its states are the components. `pointwise mean` and "
            "`pointwise geometric median (Et floor)` are the mean and the geometric "
            "median of the demonstrations at every time step (their Tc is the time "
            "to compute them); no trajectory has a lower Et than the geometric "
            "median. `not converged`: fits that raised a convergence warning "
            "(G-K or EM).\n\n"
            f"{METHODS_NOTE}\n\n{threads_note()}"
        ),
    )
    for source, letter, n_components, n_demos, table in sections:
        writer.add_table(
            table,
            heading=f"Letter {letter}, {source} data (H = {n_demos}), "
            f"{n_components} components",
            paper=paper_table(paper[letter], table.index)
            if n_components == 8
            else None,
        )
    writer.write()
    # A quick run draws one small row: it checks the drawing code, cheaply.
    png = plot_reproductions(
        Path(args.output_dir) / f"{figure}.png",
        figure_rows[:1] if args.quick else figure_rows,
        title=f"{title}. Demonstrations (grey), reproductions (red), ±2 std "
        "(green), 8 components, first seed",
        dpi=50 if args.quick else 110,
    )
    if png is not None:
        print(f"wrote {png}")


def warm_up(names=tuple(METHODS)):
    """Fit every named method once on tiny data: imports and caches before timing."""
    X, y, groups = make_letter_demos("A", n_demos=2, n_points=40, random_state=0)
    demos = Demos(X, y, groups, "warm-up")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in names:
            _fit(METHODS[name](4, 0), demos)


# ---------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------


def plot_reproductions(path, rows, *, title, dpi=110):
    """Demonstrations and each method's reproduction with its ±2 std band.

    Like Figs. 6-7 of the paper: one row of panels per data set, the first panel
    the demonstrations, then one panel per method with the demonstrations in grey,
    the reproduction in red and, in green, the union of the axis-aligned ellipses
    of half-axes 2 std around its points. Needs matplotlib (extra ``plot``);
    without it nothing is drawn.

    Parameters
    ----------
    path : pathlib.Path
        PNG file to write.
    rows : list of (str, Demos, dict)
        Label, demonstrations, and method name -> (trajectory, std or None).
    title : str
        Figure title.
    dpi : int, default=110
        Resolution of the PNG.

    Returns
    -------
    path : pathlib.Path or None
        The file written, or None without matplotlib.
    """
    try:
        from matplotlib.collections import EllipseCollection
        from matplotlib.figure import Figure
    except ImportError:
        return None
    n_cols = 1 + max(len(methods) for _, _, methods in rows)
    fig = Figure(figsize=(2.6 * n_cols, 2.8 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), n_cols, squeeze=False)
    for ax_row, (label, demos, methods) in zip(axes, rows, strict=True):
        panels = [
            ("demonstrations", None, None),
            *[(n, *v) for n, v in methods.items()],
        ]
        for ax, (name, trajectory, std) in zip(ax_row, panels, strict=False):
            # Band below the demonstrations, the reproduction on top.
            for h in range(demos.n_demos):
                demo = demos.y[demos.groups == h]
                ax.plot(demo[:, 0], demo[:, 1], color="0.45", lw=0.6, zorder=2)
            if std is not None:
                ax.add_collection(
                    EllipseCollection(
                        4 * std[:, 0],
                        4 * std[:, 1],
                        np.zeros(len(std)),
                        units="xy",
                        offsets=trajectory,
                        offset_transform=ax.transData,
                        # Opaque: the band is the union of the ellipses.
                        facecolors="#bfe3bf",
                        edgecolors="none",
                        zorder=1,
                    )
                )
            if trajectory is not None:
                ax.plot(
                    trajectory[:, 0],
                    trajectory[:, 1],
                    color="tab:red",
                    lw=1.4,
                    zorder=3,
                )
            ax.set_title(f"{label}: {name}", fontsize=8)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
        for ax in ax_row[len(panels) :]:
            ax.set_visible(False)
    fig.suptitle(title, fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
