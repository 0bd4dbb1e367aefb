"""What the commands share: the scenario argument and its options (--out, --set), the viewer's
server options (--host, --port), the argument types that refuse a bad number with its reason,
and the check that a folder holds a run."""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def positive_integer(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value}: must be at least 1")
    return value


def non_negative_number(text: str) -> float:
    value = finite_number(text, "a finite number, zero or positive")
    if value < 0.0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number, zero or positive")
    return value


def finite_number(text: str, allowed: str = "a finite number") -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: must be {allowed}")
    return value


def port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{value}: a port is between 0 and 65535")
    return value


def add_scenario_options(
    parser: argparse.ArgumentParser,
    scenario_help: str = "scenario file (see scenarios/)",
    optional: bool = False,
) -> None:
    """The scenario file (``optional``: it may be left out), --out and --set."""
    parser.add_argument("scenario", type=Path, nargs="?" if optional else None, help=scenario_help)
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a scenario key; VALUE is read as TOML (a bare word as a string); repeatable",
    )


def add_server_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the viewer binds to (default 127.0.0.1, this machine only)",
    )
    parser.add_argument(
        "--port", type=port, default=8080, help="viewer port (default 8080; 0: any free port)"
    )


def check_results(results: Path) -> None:
    """Refuse a folder that holds no run (exit 2, the API's message)."""
    from towflight.api import require_results_folder

    require_results_folder(results)
