"""Command line: ``t2fmp demo`` (also ``python -m t2fmp_sklearn demo``)."""

import argparse
import sys
from pathlib import Path

from .datasets import LETTERS
from .demo import DemoContext, run_demo


def build_parser():
    """The argument parser of the ``t2fmp`` command."""
    parser = argparse.ArgumentParser(
        prog="t2fmp", description="Type-2 fuzzy movement primitives (T2FMP)."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser(
        "demo", help="fit the estimators on embedded letter data and print tables"
    )
    demo.add_argument("--letter", default="G", choices=LETTERS, help="letter to learn")
    demo.add_argument("--seed", type=int, default=0, help="random seed")
    demo.add_argument(
        "--output-dir",
        type=Path,
        default=Path("demo_output"),
        help="folder of the PNG figures (written when matplotlib is installed)",
    )
    demo.add_argument("--no-plots", action="store_true", help="write no figures")
    return parser


def main(argv=None):
    """Entry point of the ``t2fmp`` console script."""
    args = build_parser().parse_args(argv)
    context = DemoContext(
        letter=args.letter,
        seed=args.seed,
        output_dir=None if args.no_plots else args.output_dir,
    )
    run_demo(context)
    return 0


if __name__ == "__main__":
    sys.exit(main())
