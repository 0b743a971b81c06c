"""Command line: ``t2fmp`` (also ``python -m t2fmp_sklearn``).

``t2fmp demo`` runs the demonstration on embedded data; ``fit``, ``replan``,
``avoid``, ``export``, ``sample`` and ``plot`` take a user's demonstrations to a
deployed primitive (:mod:`t2fmp_sklearn._commands`). A bad argument or a bad
file ends the command with a usage message and exit status 2, without a
traceback; ``avoid`` exits with 3 when the path is not certified collision-free.
"""

import argparse
import sys
import warnings
from pathlib import Path

from ._cli_plot import plot_command
from ._commands import (
    avoid_command,
    export_command,
    fit_command,
    replan_command,
    sample_command,
)
from .datasets import LETTERS


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows ``(default: ...)`` after an option that has a default value (the
    help of an option without one says what its absence means)."""

    def _get_help_string(self, action):
        if action.default is None or action.required:
            return action.help
        return super()._get_help_string(action)


def _positive(kind):
    """An argparse type: a number of ``kind`` greater than zero."""

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be positive, got {text}")
        return value

    parse.__name__ = kind.__name__
    return parse


#: The largest seed NumPy's random generators take.
_MAX_SEED = 2**32 - 1


def _seed(text):
    """An argparse type: a random seed, an integer from 0 to 2**32 - 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= value <= _MAX_SEED:
        raise argparse.ArgumentTypeError(
            f"must be an integer from 0 to {_MAX_SEED}, got {text}"
        )
    return value


def _via_point(text):
    """An argparse type: ``T,X1,X2,...`` as floats (``nan`` leaves one free)."""
    try:
        return tuple(float(value) for value in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers T,X1,X2,..., got {text!r}"
        ) from None


def _subcommand(commands, name, run, help_text, description):
    """A sub-command whose help shows the defaults."""
    parser = commands.add_parser(
        name,
        help=help_text,
        description=description,
        formatter_class=_HelpFormatter,
    )
    parser.set_defaults(run=run, command_parser=parser)
    return parser


def _column_options(parser):
    """The options naming the columns of a CSV file of demonstrations."""
    parser.add_argument(
        "--demo-column",
        default="demo",
        help="CSV: the column naming the demonstration of each row",
    )
    parser.add_argument(
        "--input-columns",
        nargs="+",
        metavar="C",
        default=None,
        help="CSV: the input columns (by default a column 't' or 'time', with or "
        "without a unit as 't [s]', else 0.01 s between samples)",
    )
    parser.add_argument(
        "--output-columns",
        nargs="+",
        metavar="C",
        default=None,
        help="CSV: the output columns (by default every other column); a unit in "
        "brackets ('x [m]') labels the figures and tables",
    )


def _add_demo(commands):
    demo = commands.add_parser(
        "demo",
        help="fit the estimators on embedded letter data and print tables",
        formatter_class=_HelpFormatter,
    )
    demo.set_defaults(run=None, command_parser=demo)
    demo.add_argument("--letter", default="G", choices=LETTERS, help="letter to learn")
    demo.add_argument("--seed", type=_seed, default=0, help="random seed")
    demo.add_argument(
        "--output-dir",
        type=Path,
        default=Path("demo_output"),
        help="folder of the PNG figures (written when matplotlib is installed) and "
        "of the model files of the deployment section",
    )
    demo.add_argument(
        "--no-plots",
        action="store_true",
        help="write no figures (the model files are still written)",
    )


def _add_fit(commands):
    fit = _subcommand(
        commands,
        "fit",
        fit_command,
        "fit a T2FMP to demonstrations (CSV or MAT)",
        "Fit a T2FMP to the demonstrations of a CSV file (one row per sample) or a "
        "MAT-file, print a summary (held out: each demonstration reproduced by the "
        "model of the others) and write the model file with skops.",
    )
    fit.add_argument("demos", metavar="DEMOS", help="CSV or MAT file")
    fit.add_argument(
        "-o", "--output", required=True, metavar="MODEL", help="model file to write"
    )
    _column_options(fit)
    fit.add_argument(
        "--clusters",
        type=_positive(int),
        default=8,
        help="rules per output (G-K clusters)",
    )
    fit.add_argument(
        "--time-alignment",
        choices=["dtw"],
        default=None,
        help="align demonstrations recorded at different speeds",
    )
    fit.add_argument("--seed", type=_seed, default=0, help="random seed")


def _add_replan(commands):
    replan = _subcommand(
        commands,
        "replan",
        replan_command,
        "re-plan through via-points",
        "Modulate the learnt T2FMP through via-points without refitting "
        "(Algorithm 2); the via-points replace those of an earlier replan.",
    )
    replan.add_argument("model", metavar="MODEL", help="model file of 't2fmp fit'")
    replan.add_argument(
        "--via",
        type=_via_point,
        action="append",
        required=True,
        metavar="T,X1,...",
        help="a via-point: its time and every output ('nan' leaves one free); "
        "repeat for more",
    )
    replan.add_argument(
        "-o", "--output", required=True, metavar="OUT", help="model file to write"
    )


def _add_avoid(commands):
    avoid = _subcommand(
        commands,
        "avoid",
        avoid_command,
        "keep the path clear of a point cloud",
        "Regulate the learnt T2FMP out of the collision area of a point cloud "
        "(FMPEC, Algorithm 3), apply the via-points of 'replan', certify the path "
        "and print its smallest Γ. Exit status 3 (OUT still written) when the path "
        "is not certified collision-free.",
    )
    avoid.add_argument("model", metavar="MODEL", help="model file of fit or replan")
    avoid.add_argument(
        "--cloud",
        required=True,
        metavar="CLOUD",
        help="point cloud: PCD, PLY or text (x y [z] per line)",
    )
    avoid.add_argument(
        "-o", "--output", required=True, metavar="OUT", help="model file to write"
    )
    avoid.add_argument(
        "--environment-clusters",
        type=_positive(int),
        default=20,
        help="fuzzy clusters of the cloud (N_E)",
    )
    avoid.add_argument(
        "--gain",
        type=_positive(float),
        default=2.0,
        help="gain λ of Γ = J / (λ η²); larger is more cautious",
    )
    avoid.add_argument("--seed", type=_seed, default=0, help="random seed")


def _add_export(commands):
    export = _subcommand(
        commands,
        "export",
        export_command,
        "write the pickle-free evaluator file",
        "Write the model as a versioned NPZ file that "
        "t2fmp_sklearn.export.load_evaluator evaluates with NumPy alone.",
    )
    export.add_argument("model", metavar="MODEL", help="model file")
    export.add_argument(
        "-o", "--output", required=True, metavar="FILE.npz", help="NPZ file to write"
    )


def _add_sample(commands):
    sample = _subcommand(
        commands,
        "sample",
        sample_command,
        "write the trajectory as a CSV table",
        "Write a CSV table: the time, then the positions, velocities and "
        "accelerations, named after the output columns. Without --num and --rate, "
        "the demonstrations' sampling period over their time range.",
    )
    sample.add_argument(
        "model",
        metavar="MODEL_OR_NPZ",
        help="model file, or NPZ file of 't2fmp export'",
    )
    sample.add_argument(
        "--start",
        type=float,
        default=None,
        help="first time (by default that of the demonstrations)",
    )
    sample.add_argument(
        "--stop",
        type=float,
        default=None,
        help="last time (by default that of the demonstrations)",
    )
    spacing = sample.add_mutually_exclusive_group()
    spacing.add_argument(
        "--num",
        type=_positive(int),
        default=None,
        help="number of samples from start to stop",
    )
    spacing.add_argument(
        "--rate",
        type=_positive(float),
        default=None,
        metavar="HZ",
        help="samples per unit of time",
    )
    sample.add_argument(
        "--derivatives",
        type=int,
        choices=[0, 1, 2],
        default=2,
        help="0: positions; 1: and velocities; 2: and accelerations",
    )
    sample.add_argument(
        "-o", "--output", required=True, metavar="TRAJ.csv", help="CSV file to write"
    )


def _add_plot(commands):
    plot = _subcommand(
        commands,
        "plot",
        plot_command,
        "draw the model's figures (PNG, PDF, SVG)",
        "Draw the path with the demonstrations, its band and via-points, the "
        "obstacle scene (of 'avoid', or of --cloud), the outputs against time and "
        "the velocity profile.",
    )
    plot.add_argument("model", metavar="MODEL", help="model file")
    plot.add_argument(
        "--demos",
        default=None,
        metavar="DEMOS",
        help="demonstrations to draw (by default those of the model)",
    )
    _column_options(plot)
    plot.add_argument(
        "--cloud",
        default=None,
        metavar="CLOUD",
        help="a point cloud to draw the path against",
    )
    plot.add_argument(
        "--environment-clusters",
        type=_positive(int),
        default=20,
        help="fuzzy clusters of --cloud",
    )
    plot.add_argument("--seed", type=_seed, default=0, help="random seed of --cloud")
    plot.add_argument(
        "--dpi", type=_positive(int), default=110, help="resolution of a raster image"
    )
    plot.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FIG.png",
        help="image file to write (its suffix chooses the format)",
    )


def build_parser():
    """The argument parser of the ``t2fmp`` command."""
    parser = argparse.ArgumentParser(
        prog="t2fmp",
        description="Type-2 fuzzy movement primitives (T2FMP): learn a trajectory "
        "from demonstrations, re-plan it, keep it clear of obstacles, deploy it.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    for add in (
        _add_demo,
        _add_fit,
        _add_replan,
        _add_avoid,
        _add_export,
        _add_sample,
        _add_plot,
    ):
        add(commands)
    return parser


def demo_context(args):
    """The :class:`~t2fmp_sklearn.demo.DemoContext` of parsed ``demo`` arguments."""
    from .demo import DemoContext

    return DemoContext(
        letter=args.letter,
        seed=args.seed,
        output_dir=args.output_dir,
        plots=not args.no_plots,
    )


def _run_demo(args):
    from .demo import run_demo

    run_demo(demo_context(args))
    return 0


def main(argv=None):
    """Entry point of the ``t2fmp`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    if args.run is None:
        return _run_demo(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            status = args.run(args, sys.stdout)
        except (ValueError, OSError, ImportError) as error:
            _report_warnings(args.command, caught)
            args.command_parser.error(str(error))  # usage, message, exit 2
    _report_warnings(args.command, caught)
    return status


def _report_warnings(command, caught):
    """Warnings raised by a command, once each, on standard error."""
    for message in dict.fromkeys(str(w.message) for w in caught):
        print(f"t2fmp {command}: warning: {message}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
