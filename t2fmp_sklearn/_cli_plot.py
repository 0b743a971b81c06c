"""``t2fmp plot``: the figure of a model file, drawn through the displays.

The top row shows the path in the output space (with the demonstrations, the band
and the via-points, and the learnt path for a re-planned or regulated model) and
the obstacle scene (the cloud, ``Γ = 1`` and the path by its certificate); the
bottom row the outputs against time and the velocity profile.
"""

import numpy as np

from ._commands import read_demonstrations, trajectory_model
from ._model_file import load_model
from .datasets import load_point_cloud
from .plotting._base import axis_label

#: Inputs at which the figure evaluates the trajectory.
_N_POINTS = 500

_STEP_NAMES = {
    ("fit",): "learnt T2FMP",
    ("fit", "replan"): "re-planned",
    ("fit", "avoid"): "obstacle-free (FMPEC)",
    ("fit", "replan", "avoid"): "re-planned, obstacle-free",
}


def _labels(content):
    """Output names and the common output unit, as the displays take them."""
    names, units = content["output_columns"], content["output_units"]
    if len(set(units)) == 1:
        return names, units[0]
    # Units differ between outputs: each name carries its own.
    return [axis_label(n, u) for n, u in zip(names, units, strict=True)], None


def _scene(args, content, trajectory, inputs):
    """The keyword arguments of the environment display, or None."""
    from .environment import EnvironmentClassifier

    if args.cloud is not None:
        cloud = load_point_cloud(args.cloud)
        if cloud.shape[1] != content["y"].shape[1]:
            raise ValueError(
                f"{args.cloud}: {cloud.shape[1]} coordinates for a model of "
                f"{content['y'].shape[1]} outputs."
            )
        environment = EnvironmentClassifier(
            args.environment_clusters, random_state=args.seed
        ).fit(cloud)
        # Γ at the samples only: the certificate is that of 't2fmp avoid'.
        return {
            "estimator": environment,
            "cloud": cloud,
            "path": trajectory.predict(inputs),
            "certified": False,
        }
    certificate = content.get("certificate")
    if certificate is None:
        return None
    return {
        "estimator": content["environment"],
        "cloud": content["cloud"],
        "path": trajectory.predict(certificate["evaluation_inputs"]),
        "segment_scores": certificate["segment_scores"],
        "certified": True,
        "reference_path": certificate["learnt_path"],
    }


def _demonstrations(args, content):
    """X, y, groups of ``--demos``, else those the model was learnt from."""
    if args.demos is None:
        return content["X"], content["y"], content["groups"]
    demos = read_demonstrations(
        args.demos, args.demo_column, args.input_columns, args.output_columns
    )
    if demos["y"].shape[1] != content["y"].shape[1] or demos["X"].shape[1] != 1:
        raise ValueError(
            f"{args.demos}: {demos['X'].shape[1]} input(s) and {demos['y'].shape[1]} "
            f"output(s), the model has 1 and {content['y'].shape[1]}."
        )
    return demos["X"], demos["y"], demos["groups"]


def _path_panel(ax, content, trajectory, demonstrations, inputs, name, common):
    """The path in the output space, and the learnt one after replan or avoid."""
    from .plotting import TrajectoryDisplay

    X, y, groups = demonstrations
    TrajectoryDisplay.from_estimator(
        trajectory,
        X,
        y,
        groups=groups,
        inputs=inputs,
        name=name,
        ax=ax,
        kind="path",
        **common,
    )
    if content["steps"] != ["fit"]:
        TrajectoryDisplay.from_estimator(
            content["primitive"],
            inputs,
            band=False,
            via_points=None,
            name="learnt T2FMP",
            ax=ax,
            kind="path",
            line_kwargs={"ls": "--", "lw": 1.0, "color": "0.3"},
            **common,
        )
    ax.set_title("path")


def _time_panels(figure, trajectory, demonstrations, inputs, name, common):
    """The outputs against time (left) and the velocity profile (right)."""
    from .plotting import TrajectoryDisplay, VelocityProfileDisplay

    X, y, groups = demonstrations
    left, right = figure.subfigures(1, 2)
    TrajectoryDisplay.from_estimator(
        trajectory,
        X,
        y,
        groups=groups,
        inputs=inputs,
        name=name,
        ax=left.subplots(y.shape[1], 1, sharex=True, squeeze=False)[:, 0],
        kind="time",
        **common,
    )
    VelocityProfileDisplay.from_estimator(
        trajectory,
        inputs,
        name=name,
        ax=right.subplots(2, 1, sharex=True),
        output_unit=common["output_unit"],
        input_name=common["input_name"],
        input_unit=common["input_unit"],
    )


def draw_model(args, content):
    """The figure of a model file.

    Returns
    -------
    figure : matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from .plotting import EnvironmentDisplay

    trajectory = trajectory_model(content["estimator"])
    demonstrations = _demonstrations(args, content)
    inputs = np.linspace(*content["input_range"], _N_POINTS)[:, np.newaxis]
    names, unit = _labels(content)
    common = {
        "output_names": names,
        "output_unit": unit,
        "input_name": content["input_columns"][0],
        "input_unit": content["input_units"][0],
    }
    steps = tuple(content["steps"])
    name = _STEP_NAMES.get(steps, " → ".join(steps))
    scene = _scene(args, content, trajectory, inputs)
    n_outputs = demonstrations[1].shape[1]
    figure = Figure(figsize=(14.0, 10.0), layout="constrained")
    top, bottom = figure.subfigures(2, 1, height_ratios=[1.2, 1.0])
    panels = (["path"] if n_outputs in (2, 3) else []) + (["scene"] if scene else [])
    for k, panel in enumerate(panels):
        ax = top.add_subplot(
            1, len(panels), k + 1, projection="3d" if n_outputs == 3 else None
        )
        if panel == "path":
            _path_panel(ax, content, trajectory, demonstrations, inputs, name, common)
        else:
            environment = scene.pop("estimator")
            EnvironmentDisplay.from_estimator(
                environment,
                ax=ax,
                name=name,
                output_names=names,
                output_unit=unit,
                **scene,
            )
            ax.set_title("obstacle")
    _time_panels(bottom, trajectory, demonstrations, inputs, name, common)
    return figure


def plot_command(args, stream):
    """``t2fmp plot``: draw a model file (and optionally demonstrations, a cloud)."""
    content = load_model(args.model)
    if len(content["input_columns"]) != 1:
        raise ValueError("t2fmp plot draws models of one input (time).")
    figure = draw_model(args, content)
    steps = " → ".join(content["steps"])
    title = f"{args.model}: {steps}"
    certificate = content.get("certificate")
    if certificate is not None:
        title += f"; certified smallest Γ {certificate['min_gamma']:.3g}"
    figure.suptitle(title)
    figure.savefig(args.output, dpi=args.dpi)
    print(f"wrote {args.output}", file=stream)
    return 0
