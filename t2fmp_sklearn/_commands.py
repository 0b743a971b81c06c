"""The commands of ``t2fmp``: a user's demonstrations to a deployed primitive.

Each command is a function ``command(args, stream) -> exit status`` of the parsed
arguments of :mod:`t2fmp_sklearn._cli`, printing to ``stream``. They pass model
files (:mod:`t2fmp_sklearn._model_file`) from one to the next:

``fit`` (a T2FMP) → ``replan`` (through via-points) → ``avoid`` (FMPEC against a
point cloud) → ``export`` (the NumPy-only model file) → ``sample`` (a trajectory
table); ``plot`` draws any of the model files. Errors in the user's files and
arguments are raised as ValueError or OSError, which the command line reports.
"""

import re
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.frozen import FrozenEstimator

from ._model_file import load_model, save_model
from .datasets import load_demonstrations, load_point_cloud
from .plotting._base import derived_unit

#: Half-width of the band whose coverage ``fit`` reports, in standard deviations.
Z_95 = 1.96

#: Evenly spaced inputs of the reproduction on which ``fit`` measures smoothness.
N_DENSE = 1000

#: Names of the time column found without ``--input-columns``.
_TIME_NAMES = ("t", "time")

_UNIT = re.compile(r"^(?P<name>.*?\S)\s*\[(?P<unit>[^\[\]]+)\]\s*$")


def split_unit(column):
    """``("x", "m")`` from ``"x [m]"``; ``(column, None)`` without a unit."""
    match = _UNIT.match(str(column))
    if match is None:
        return str(column), None
    return match["name"], match["unit"].strip()


# -- demonstrations -------------------------------------------------------------


def _read_csv(path):
    """The table of a CSV file, a ValueError naming the file if unreadable."""
    try:
        return pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise ValueError(f"{path}: not a readable CSV file ({error}).") from error


def _table_columns(frame, path, demo_column, input_columns, output_columns):
    """The input and output columns of a table, the defaults of ``t2fmp fit``."""
    names = [str(c) for c in frame.columns]
    if demo_column not in names:
        raise ValueError(
            f"{path}: no demonstration column {demo_column!r} (name it with "
            f"--demo-column); columns are {names}."
        )
    if input_columns is None:
        inputs = [c for c in names if split_unit(c)[0].lower() in _TIME_NAMES][:1]
    else:
        inputs = list(input_columns)
    if output_columns is None:
        # Every other column, so that a typo in a number is an error (the loader
        # names the column that is not numeric) rather than a column left out.
        outputs = [c for c in names if c != demo_column and c not in inputs]
    else:
        outputs = list(output_columns)
    return inputs, outputs


def read_demonstrations(
    path, demo_column="demo", input_columns=None, output_columns=None
):
    """The demonstrations of a CSV or MAT file and the names of their columns.

    Parameters
    ----------
    path : str or path-like
        A CSV table (one row per sample), a PbDlib/LASA MAT-file, or what
        :func:`~t2fmp_sklearn.datasets.load_demonstrations` finds in
        ``$T2FMP_DATA_DIR`` (``"G"``: ``2Dletters/G.mat``).
    demo_column : str, default="demo"
        CSV: the column naming the demonstration of each row.
    input_columns, output_columns : list of str or None, default=None
        CSV: the inputs (None: a column named ``t`` or ``time``, with or without
        a unit, else a time ``0.01 s`` apart) and the outputs (None: every other
        column, each of which must be numeric).

    Returns
    -------
    demos : dict
        ``X``, ``y``, ``groups`` and the column names ``inputs`` and ``outputs``,
        a unit in brackets where known (``"t [s]"``).
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        frame = _read_csv(path)
        inputs, outputs = _table_columns(
            frame, path, demo_column, input_columns, output_columns
        )
        X, y, groups = load_demonstrations(
            path,
            demo_column=demo_column,
            input_columns=inputs or None,
            output_columns=outputs,
        )
        # Without a time column the loader numbers the samples 0.01 s apart.
        inputs = inputs or ["t [s]"]
    else:
        if input_columns or output_columns or demo_column != "demo":
            raise ValueError(
                f"{path}: --demo-column, --input-columns and --output-columns "
                "apply to CSV files."
            )
        X, y, groups = load_demonstrations(path)
        inputs = ["t [s]"]  # MAT-files: the stored time, or 0.01 s steps
        outputs = (
            ["x", "y", "z"][: y.shape[1]]
            if y.shape[1] <= 3
            else [f"pos{r + 1}" for r in range(y.shape[1])]
        )
    return {"X": X, "y": y, "groups": groups, "inputs": inputs, "outputs": outputs}


def _column_entries(inputs, outputs):
    """The model-file entries of the column names and units."""
    inputs, outputs = [split_unit(c) for c in inputs], [split_unit(c) for c in outputs]
    return {
        "input_columns": [name for name, _ in inputs],
        "input_units": [unit for _, unit in inputs],
        "output_columns": [name for name, _ in outputs],
        "output_units": [unit for _, unit in outputs],
    }


def _model_axis(model, X, groups):
    """The inputs of the demonstration whose time axis the model reproduces."""
    reference = getattr(model, "alignment_reference_", None)
    label = groups[0] if reference is None else reference
    return X[groups == label]


def held_out_scores(estimator, X, y, groups):
    """Leave-one-demonstration-out error and band coverage of a T2FMP.

    Each demonstration is reproduced by the estimator fitted to the others.
    With ``time_alignment="dtw"`` the demonstrations are aligned once, and the
    folds are fitted on the common time axis.

    Parameters
    ----------
    estimator : Type2FuzzyRegressor
        Unfitted; cloned for every fold.
    X, y, groups : ndarray
        The demonstrations.

    Returns
    -------
    error : float
        The mean over the demonstrations of the mean distance between a held-out
        demonstration and its reproduction (Et of
        :func:`~t2fmp_sklearn.metrics.trajectory_error`); NaN for a single
        demonstration.
    coverage : float
        The fraction of held-out coordinates within ``±1.96σ`` of the
        reproduction (``predict(X, return_std=True)``); 0.95 for a calibrated
        Gaussian band.
    """
    from .metrics import trajectory_error

    labels = np.unique(groups)
    if labels.size < 2:
        return float("nan"), float("nan")
    if estimator.time_alignment is not None:
        from .alignment import align_demonstrations

        X, y, groups, *_ = align_demonstrations(X, y, groups)
        estimator = clone(estimator).set_params(time_alignment=None)
    errors, inside = [], []
    for label in labels:
        held = groups == label
        fold = clone(estimator).fit(X[~held], y[~held], groups=groups[~held])
        mean, std = fold.predict(X[held], return_std=True)
        errors.append(trajectory_error(y[held], mean))
        inside.append(np.abs(y[held] - mean) <= Z_95 * std)
    return float(np.mean(errors)), float(np.concatenate(inside).mean())


def _unit_text(units):
    """The one unit of a set of columns, or an empty string."""
    known = {unit for unit in units if unit}
    return f" {known.pop()}" if len(known) == 1 and all(units) else ""


def _fit_summary(demos, model, estimator, columns, axis):
    """The lines ``t2fmp fit`` prints about a fitted T2FMP."""
    from .metrics import rms_acceleration

    X, y, groups = demos["X"], demos["y"], demos["groups"]
    error, coverage = held_out_scores(estimator, X, y, groups)
    unit = _unit_text(columns["output_units"])
    lines = [
        f"  demonstrations: {np.unique(groups).size}",
        f"  samples: {X.shape[0]} (inputs {', '.join(demos['inputs'])}; outputs "
        f"{', '.join(demos['outputs'])})",
        "  held-out error (leave one demonstration out): "
        + ("n/a (one demonstration)" if np.isnan(error) else f"{error:.4g}{unit}"),
        f"  band coverage (held-out coordinates within ±{Z_95}σ): "
        + ("n/a" if np.isnan(coverage) else f"{coverage:.1%}"),
    ]
    if X.shape[1] == 1:
        dense = np.linspace(axis.min(), axis.max(), N_DENSE)[:, np.newaxis]
        acceleration = rms_acceleration(model.predict(dense), dense)
        per = derived_unit(unit.strip(), columns["input_units"][0], 2)
        lines.append(
            f"  RMS acceleration (reproduction, {N_DENSE} inputs): "
            f"{acceleration:.4g}{f' {per}' if per else ''}"
        )
    return lines


def fit_command(args, stream):
    """``t2fmp fit``: a T2FMP of the demonstrations, its summary, its model file."""
    from .fuzzy import Type2FuzzyRegressor

    demos = read_demonstrations(
        args.demos, args.demo_column, args.input_columns, args.output_columns
    )
    X, y, groups = demos["X"], demos["y"], demos["groups"]
    estimator = Type2FuzzyRegressor(
        args.clusters, time_alignment=args.time_alignment, random_state=args.seed
    )
    model = clone(estimator).fit(X, y, groups=groups)
    columns = _column_entries(demos["inputs"], demos["outputs"])
    axis = _model_axis(model, X, groups)
    summary = _fit_summary(demos, model, estimator, columns, axis)
    period = None
    if X.shape[1] == 1 and len(axis) > 1:
        period = float(np.median(np.diff(axis[:, 0])))
    save_model(
        args.output,
        {
            "estimator": model,
            "primitive": model,
            "X": X,
            "y": y,
            "groups": groups,
            "input_range": [float(axis.min()), float(axis.max())],
            "sample_period": period,
            "steps": ["fit"],
            **columns,
        },
    )
    header = f"fitted a T2FMP ({args.clusters} rules per output) to {args.demos}"
    print("\n".join([header, *summary, f"wrote {args.output}"]), file=stream)
    return 0


# -- replan and avoid -------------------------------------------------------------


def _single_input(content, command):
    """A ValueError unless the model has one input (time)."""
    if len(content["input_columns"]) != 1:
        raise ValueError(
            f"t2fmp {command} works along one input (time); the model has "
            f"{len(content['input_columns'])}."
        )


def via_arrays(via, n_outputs):
    """The ``--via T,X1,X2,...`` values as via inputs and outputs."""
    rows = [list(values) for values in via]
    wrong = [row for row in rows if len(row) != 1 + n_outputs]
    if wrong:
        raise ValueError(
            f"--via takes the time and {n_outputs} outputs (T,X1,...,X{n_outputs}; "
            f"'nan' leaves an output free), got {len(wrong[0])} values."
        )
    values = np.asarray(rows, dtype=float)
    return values[:, :1], values[:, 1:]


def replan_command(args, stream):
    """``t2fmp replan``: the learnt T2FMP modulated through via-points."""
    from .primitives import TrajectoryModulator

    content = load_model(args.model)
    _single_input(content, "replan")
    if "avoid" in content["steps"]:
        raise ValueError(
            f"{args.model} has been through 't2fmp avoid': replan the model before "
            "avoiding the obstacle (t2fmp replan, then t2fmp avoid)."
        )
    via_inputs, via_outputs = via_arrays(args.via, content["y"].shape[1])
    modulator = TrajectoryModulator(
        FrozenEstimator(content["primitive"]),
        via_inputs=via_inputs,
        via_outputs=via_outputs,
    ).fit(content["X"], content["y"], groups=content["groups"])
    fixed = ~np.isnan(via_outputs)  # NaN: an output left free
    missed = np.abs(modulator.predict(via_inputs) - via_outputs)[fixed]
    steps = content["steps"]  # a second replan replaces the via-points
    save_model(
        args.output,
        {
            **content,
            "estimator": modulator,
            "via_inputs": via_inputs,
            "via_outputs": via_outputs,
            "steps": steps if "replan" in steps else [*steps, "replan"],
        },
    )
    print(
        f"re-planned {args.model} through {len(via_inputs)} via-point(s) "
        f"(largest miss {missed.max(initial=0.0):.3g}); wrote {args.output}",
        file=stream,
    )
    return 0


def _regulated(fmpec, content, cloud):
    """The final estimator of ``avoid`` and the certificate of its path.

    Without via-points, the fitted FMPEC and its own certificate; with the
    via-points of ``replan``, the regulated T2FMP modulated through them and the
    certified check of that path against FMPEC's environment.
    """
    from .environment import regulation_report
    from .primitives import TrajectoryModulator

    result, certificate = (
        fmpec,
        {
            "min_gamma": float(fmpec.min_score_),
            "certified": bool(fmpec.converged_),
            "segment_scores": fmpec.segment_scores_,
        },
    )
    if content.get("via_inputs") is not None:
        result = TrajectoryModulator(
            FrozenEstimator(fmpec.estimator_),
            via_inputs=content["via_inputs"],
            via_outputs=content["via_outputs"],
        ).fit(content["X"], content["y"], groups=content["groups"])
        report = regulation_report(fmpec, cloud, regressor=result)
        certificate = {
            "min_gamma": float(report["certified min Γ"]),
            "certified": bool(report["certified"]),
            "segment_scores": report["segment scores"],
        }
    certificate.update(
        evaluation_inputs=fmpec.evaluation_inputs_,
        learnt_path=fmpec.original_trajectory_,
    )
    return result, certificate


def avoid_command(args, stream):
    """``t2fmp avoid``: FMPEC against a point cloud; 3 when not certified free."""
    from .environment import FMPEC, EnvironmentClassifier

    content = load_model(args.model)
    _single_input(content, "avoid")
    if "avoid" in content["steps"]:
        raise ValueError(f"{args.model} has been through 't2fmp avoid' already.")
    cloud = load_point_cloud(args.cloud)
    n_outputs = content["y"].shape[1]
    if cloud.shape[1] != n_outputs:
        raise ValueError(
            f"{args.cloud}: the cloud has {cloud.shape[1]} coordinates, the model "
            f"{n_outputs} outputs; FMPEC needs 2 or 3 position outputs."
        )
    environment = EnvironmentClassifier(
        args.environment_clusters, gain=args.gain, random_state=args.seed
    )
    fmpec = FMPEC(content["primitive"], environment, cloud=cloud)
    fmpec.fit(content["X"], content["y"], groups=content["groups"])
    result, certificate = _regulated(fmpec, content, cloud)
    save_model(
        args.output,
        {
            **content,
            "estimator": result,
            "environment": fmpec.environment_,
            "cloud": cloud,
            "certificate": certificate,
            "steps": [*content["steps"], "avoid"],
        },
    )
    verdict = "collision-free" if certificate["certified"] else "NOT certified free"
    print(
        f"FMPEC: {fmpec.n_iter_} iteration(s) against {args.cloud} "
        f"({len(cloud)} points); certified smallest Γ along the path "
        f"{certificate['min_gamma']:.4g} (>= 1: free, between the samples too): "
        f"{verdict}; wrote {args.output}",
        file=stream,
    )
    return 0 if certificate["certified"] else 3


# -- export and sample ------------------------------------------------------------


def model_metadata(content):
    """What ``export`` records of a model file: columns, units, time axis."""
    certificate = content.get("certificate")
    return {
        key: content.get(key)
        for key in (
            "input_columns",
            "input_units",
            "output_columns",
            "output_units",
            "input_range",
            "sample_period",
            "steps",
        )
    } | {
        "certified_min_gamma": None if certificate is None else certificate["min_gamma"]
    }


def export_command(args, stream):
    """``t2fmp export``: the pickle-free model file of NumPy-only evaluation."""
    from .export import export_model

    content = load_model(args.model)
    path = Path(args.output)
    if path.suffix != ".npz":  # numpy.savez adds the suffix: say where it went
        path = path.with_name(path.name + ".npz")
    export_model(content["estimator"], path, metadata=model_metadata(content))
    print(
        f"wrote {path} (read it with t2fmp_sklearn.export.load_evaluator)", file=stream
    )
    return 0


def trajectory_model(estimator):
    """The estimator whose ``predict_derivatives`` gives the trajectory."""
    from .environment import FMPEC

    return estimator.estimator_ if isinstance(estimator, FMPEC) else estimator


def _read_evaluator(path):
    """The evaluator of an exported file and its metadata."""
    import zipfile

    from .export import load_evaluator

    try:
        evaluator = load_evaluator(path)
    except (zipfile.BadZipFile, KeyError) as error:
        raise ValueError(f"{path}: not a readable model file ({error}).") from error
    except ValueError as error:
        if "pickle" in str(error):  # numpy's advice to unpickle is not taken here
            raise ValueError(
                f"{path}: not a model file of 't2fmp export' (not an archive of "
                "arrays)."
            ) from None
        raise
    return evaluator, evaluator.header.get("metadata") or {}


def sample_inputs(args, metadata):
    """The inputs of ``t2fmp sample``: a range by count, by rate, or as recorded."""
    input_range = metadata.get("input_range") or [None, None]
    start = input_range[0] if args.start is None else args.start
    stop = input_range[1] if args.stop is None else args.stop
    if start is None or stop is None:
        raise ValueError(
            "the file records no input range: give --start and --stop (or export "
            "it with 't2fmp export')."
        )
    if not stop > start:
        raise ValueError(f"--stop ({stop}) must be greater than --start ({start}).")
    if args.num is not None:
        return np.linspace(start, stop, args.num)[:, np.newaxis]
    period = 1.0 / args.rate if args.rate is not None else metadata.get("sample_period")
    if not period:
        raise ValueError("the file records no sampling period: give --num or --rate.")
    n_steps = int(np.floor((stop - start) / period * (1 + 1e-12)))
    return (start + period * np.arange(n_steps + 1))[:, np.newaxis]


def _derivative_columns(metadata, n_outputs, order):
    """The column names of the table of ``t2fmp sample``."""
    names = metadata.get("output_columns") or [f"y{r + 1}" for r in range(n_outputs)]
    units = metadata.get("output_units") or [None] * n_outputs
    time_name = (metadata.get("input_columns") or ["t"])[0]
    time_unit = (metadata.get("input_units") or [None])[0]
    columns = [f"{time_name} [{time_unit}]" if time_unit else time_name]
    suffixes = ["", "_vel", "_acc"]
    for k in range(order + 1):
        for name, unit in zip(names, units, strict=True):
            derived = unit
            if k and unit and time_unit:
                derived = f"{unit}/{time_unit}" + ("^2" if k == 2 else "")
            elif k:
                derived = None
            label = f"{name}{suffixes[k]}"
            columns.append(f"{label} [{derived}]" if derived else label)
    return columns


def sample_command(args, stream):
    """``t2fmp sample``: positions, velocities and accelerations as a CSV table."""
    source = Path(args.model)
    if source.suffix.lower() == ".npz":
        trajectory, metadata = _read_evaluator(source)
    else:
        content = load_model(source)
        trajectory, metadata = (
            trajectory_model(content["estimator"]),
            model_metadata(content),
        )
    if trajectory.n_features_in_ != 1:
        raise ValueError(
            f"{source}: t2fmp sample writes a trajectory over one input (time); the "
            f"model has {trajectory.n_features_in_}."
        )
    inputs = sample_inputs(args, metadata)
    derivatives = trajectory.predict_derivatives(inputs, order=args.derivatives)
    n_outputs = derivatives[0].shape[1]
    blocks = [inputs, derivatives[0]]
    blocks += [d.reshape(len(inputs), n_outputs) for d in derivatives[1:]]
    table = pd.DataFrame(
        np.hstack(blocks),
        columns=_derivative_columns(metadata, n_outputs, args.derivatives),
    )
    table.to_csv(args.output, index=False)  # shortest exact repr of each float
    print(
        f"wrote {args.output}: {len(table)} samples, columns {list(table.columns)}",
        file=stream,
    )
    return 0
