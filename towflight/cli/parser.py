"""The ``towflight`` parser: the program's description and examples, and each command's
subparser from its module (``COMMANDS``, in the order ``--help`` lists them)."""

from __future__ import annotations

import argparse

from towflight import __version__
from towflight.cli import compare, keys, plot, run, steady, sweep, view

EXAMPLES = """\
examples:
  towflight run scenarios/level-turn.toml --out runs/turn
  towflight run scenarios/level-turn.toml --out runs/turn41 --set cable.nodes=41 --set dt_s=0.05
  towflight run scenarios/straight-tow.toml --out runs/straight --set body.drag_area_m2=0.1
  towflight run scenarios/paper-1-circle-payout.toml --out runs/p1 --rrd runs/p1.rrd
  towflight run scenarios/level-turn.toml --out runs/turn --live      watch it in the browser
  towflight view runs/turn       replay a finished run in the browser
  towflight plot runs/turn       figures (PNG) in runs/turn/figures
  towflight steady scenarios/level-turn.toml --out runs/st --turn-rate-rad-s 0.0748
  towflight keys                 every scenario key, its default and meaning
  towflight sweep sweeps/level-turn-grid.toml --out runs/grid    a parameter sweep on Dask
"""

#: each command's module: its ``HELP`` line (and ``DESCRIPTION``; ``EXAMPLES = True`` to end
#: its help with the program's examples), ``add_arguments(parser)`` and ``main(args)``, which
#: returns the exit code
COMMANDS = {
    "run": run,
    "view": view,
    "plot": plot,
    "compare": compare,
    "steady": steady,
    "sweep": sweep,
    "keys": keys,
}


def build_parser() -> argparse.ArgumentParser:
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
    for name, command in COMMANDS.items():
        examples = (
            {"epilog": EXAMPLES, "formatter_class": argparse.RawDescriptionHelpFormatter}
            if getattr(command, "EXAMPLES", False)
            else {}
        )
        command.add_arguments(
            commands.add_parser(
                name,
                help=command.HELP,
                description=getattr(command, "DESCRIPTION", None),
                **examples,
            )
        )
    return parser
