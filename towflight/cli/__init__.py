"""The ``towflight`` command line: one module a command, each a layer over the API.

Exit codes: 0 the run completed; 1 it failed part-way (the results so far are written and the
reason printed); 2 bad input (a scenario that does not parse, an unknown key, a value out of
range): the message names the key and what is allowed, without a traceback.

The parser (``parser``) is built from each command's module (its ``HELP``, ``DESCRIPTION`` and
``add_arguments``) and the options they share (``options``); a command imports what it needs
only in its ``main``, when it runs, so that ``towflight --help`` loads no numerics.
"""

from __future__ import annotations

import sys

from towflight.cli.parser import COMMANDS, build_parser
from towflight.errors import TowflightError

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return COMMANDS[args.command].main(args)
    except TowflightError as exc:
        print(f"towflight: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("towflight: interrupted", file=sys.stderr)
        return 130
