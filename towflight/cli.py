"""The ``towflight`` command line.

Exit codes: 0 the run completed; 1 it failed part-way (the results so far are written and the
reason printed); 2 bad input (a scenario that does not parse, an unknown key, a value out of
range): the message names the key and what is allowed, without a traceback.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

from towflight import __version__
from towflight import scenario as scenario_io
from towflight.errors import ScenarioError, TowflightError

EXAMPLES = """\
examples:
  towflight run scenarios/level-turn.toml --out runs/turn
  towflight run scenarios/level-turn.toml --out runs/turn41 --set cable.nodes=41 --set dt_s=0.05
  towflight run scenarios/straight-tow.toml --out runs/straight --set body.drag_area_m2=0.1
  towflight keys                 every scenario key, its default and meaning
"""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="towflight",
        description=(
            "Simulate a body towed by an aircraft on a long elastic cable (the Chin, May and "
            "Connell model): cable tension and the body's path through a manoeuvre."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"towflight {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = commands.add_parser(
        "run",
        help="run a scenario and write its results",
        description="Run a scenario file (TOML) and write timeseries.csv, cable.npz, "
        "scenario.toml and summary.json into the output folder.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("scenario", type=Path, help="scenario file (see scenarios/)")
    run.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    run.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a scenario key; VALUE is read as TOML (a bare word as a string); repeatable",
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")

    keys = commands.add_parser("keys", help="list every scenario key with its default")
    keys.set_defaults(command="keys")
    return parser


def _print_keys() -> None:
    def show(section: str, fields: dict) -> None:
        print(f"[{section}]" if section else "(top level)")
        for key, spec in fields.items():
            default = spec.default if spec.default != "" else '""'
            choices = f" (one of: {', '.join(spec.choices)})" if spec.choices else ""
            print(f"  {key} = {default}")
            print(textwrap.indent(textwrap.fill(spec.doc + choices, 88), "      "))

    show("", scenario_io.TOP_LEVEL)
    for section, fields in scenario_io.SECTIONS.items():
        show(section, fields)
    for model, fields in scenario_io.BODY_MODELS.items():
        show(f'body]  (model = "{model}"', fields)


def _run(args: argparse.Namespace) -> int:
    # imported here so that `towflight --help` stays instant
    from towflight import assemble
    from towflight.runner import run_scenario

    sc = scenario_io.load(args.scenario, args.overrides)
    try:
        sim = assemble.simulation(sc)
    except ScenarioError as exc:
        raise ScenarioError(f"{args.scenario}: {exc}") from None
    outcome = run_scenario(sim, sc, args.out, quiet=args.quiet)
    if outcome.status == "completed":
        print(
            f"towflight: {sc['name']}: {outcome.steps} steps to t = {outcome.records[-1].time:g} s "
            f"in {outcome.wall_time:.2f} s; results in {args.out}"
        )
        return 0
    print(f"towflight: run failed: {outcome.message}", file=sys.stderr)
    print(f"towflight: the {outcome.steps} steps computed are in {args.out}", file=sys.stderr)
    return 1


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "keys":
            _print_keys()
            return 0
        if args.command == "run":
            return _run(args)
    except TowflightError as exc:
        print(f"towflight: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("towflight: interrupted", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
