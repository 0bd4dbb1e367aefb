"""``towflight compare``: a scenario run prescribed, coupled (JSBSim) and replayed, or with
several winch models (``--winch``), and the tables and figures that compare them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from towflight.cli.options import add_scenario_options
from towflight.errors import ScenarioError

HELP = "run a scenario prescribed, coupled (JSBSim) and replayed, and compare"
DESCRIPTION = (
    "Run a scenario three ways (prescribed path, JSBSim flying it with the "
    "cable force, and the prescribed mode replaying the flown path) into DIR/prescribed, "
    "DIR/jsbsim and DIR/replay, and write comparison.md, comparison.csv and figures into "
    "DIR: tension ripple and peaks after each change of the turn or climb rate, path "
    "differences, the throttle the tow costs."
)


def add_arguments(compare: argparse.ArgumentParser) -> None:
    add_scenario_options(compare)
    compare.add_argument("--quiet", action="store_true", help="no progress bars")
    compare.add_argument(
        "--winch",
        metavar="MODELS",
        help="compare winch models instead of tow-point modes: a comma-separated list of "
        "[winch] models (schedule, motor, constant_tension), each optionally with its own "
        "number keys, e.g. schedule,motor,motor:max_jerk_m_s3=1; writes DIR/<model>/, "
        "winch_comparison.md, winch_comparison.csv and figures",
    )
    compare.add_argument(
        "--staggering",
        action="store_true",
        help="also measure the co-simulation's staggering error (coupled runs at dt/2 and dt/4; "
        "about five times the cost)",
    )


def main(args: argparse.Namespace) -> int:
    from towflight import scenario as scenario_io

    sc = scenario_io.load(args.scenario, args.overrides)
    if args.winch is not None:
        return _compare_winches(args, sc)
    from towflight.analysis.comparison import compare
    from towflight.analysis.staggering import StaggeringRunError
    from towflight.outputs import check_results_folder

    check_results_folder(args.out)
    try:
        result = compare(sc, args.out, quiet=args.quiet, staggering=args.staggering)
    except StaggeringRunError as exc:
        print(f"towflight: {exc}", file=sys.stderr)
        return 1
    except ScenarioError as exc:
        raise ScenarioError(f"{args.scenario}: {exc}") from None
    _say_runs(result, f"{sc['name']}: compared", args.out)
    print(f"towflight: tables in {args.out / 'comparison.md'} and {args.out / 'comparison.csv'}")
    return 0 if result.completed else 1


def _compare_winches(args: argparse.Namespace, sc: dict[str, Any]) -> int:
    from towflight.analysis.winch_comparison import compare_winches, parse_winch_models
    from towflight.outputs import check_results_folder

    if args.staggering:
        raise ScenarioError("--staggering compares tow-point modes; it does not go with --winch")
    variants = parse_winch_models(args.winch)
    check_results_folder(args.out)
    try:
        result = compare_winches(sc, args.out, variants, quiet=args.quiet)
    except ScenarioError as exc:
        raise ScenarioError(f"{args.scenario}: {exc}") from None
    _say_runs(result, f"{sc['name']}: winch models compared", args.out)
    print(
        f"towflight: tables in {args.out / 'winch_comparison.md'} and "
        f"{args.out / 'winch_comparison.csv'}"
    )
    return 0 if result.completed else 1


def _say_runs(result: Any, what: str, out: Path) -> None:
    """A failed run's reason (stderr), then every run's wall time and where the results are."""
    for label, run in result.runs.items():
        if run.status != "completed":
            print(f"towflight: the {label} run {run.status}: {run.message}", file=sys.stderr)
    walls = ", ".join(f"{m} {r.wall_time:.2f} s" for m, r in result.runs.items())
    print(f"towflight: {what} ({walls}); results in {out}")
