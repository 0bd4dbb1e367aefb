"""``towflight plot``: the figures (PNG) of a finished run, or of a sweep's table."""

from __future__ import annotations

import argparse
from pathlib import Path

from towflight.cli.options import check_results
from towflight.errors import TowflightError

HELP = "write figures (PNG) of a finished run"
DESCRIPTION = (
    "Paths in the xy plane, tensions at both ends, the end of the path in "
    "detail, cable length and node count, altitude and the body's attitude."
)


def add_arguments(plot: argparse.ArgumentParser) -> None:
    plot.add_argument("results", type=Path, metavar="DIR", help="results folder of a run")
    plot.add_argument(
        "--out", type=Path, metavar="DIR", help="where the PNGs go (default: DIR/figures)"
    )
    plot.add_argument(
        "--breaking-strength-N",
        type=float,
        metavar="N",
        help="a sweep's figures: draw the cable's breaking strength (N) on the tension ones",
    )


def main(args: argparse.Namespace) -> int:
    out = args.out or args.results / "figures"
    if (args.results / "sweep.toml").is_file():
        from towflight.viz.sweep_plots import write_sweep_figures

        paths = write_sweep_figures(args.results, out, args.breaking_strength_N)
    else:
        if args.breaking_strength_N is not None:
            raise TowflightError(
                f"--breaking-strength-N: {args.results} is a run, not a sweep folder; the "
                "option draws the breaking strength on a sweep's tension figures"
            )
        from towflight.viz.plots import write_figures

        check_results(args.results)
        paths = write_figures(args.results, out)
    for path in paths:
        print(path)
    return 0
