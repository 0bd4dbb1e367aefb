"""``towflight view``: replay a finished run in the browser (the viser viewer)."""

from __future__ import annotations

import argparse
from pathlib import Path

from towflight.cli.options import add_server_options, check_results

HELP = "replay a finished run in the browser"
DESCRIPTION = "Serve the viser web viewer for a results folder and print its URL."


def add_arguments(view: argparse.ArgumentParser) -> None:
    view.add_argument("results", type=Path, metavar="DIR", help="results folder of a run")
    add_server_options(view)


def main(args: argparse.Namespace) -> int:
    from towflight.viz.viewer import serve_replay

    check_results(args.results)
    serve_replay(args.results, host=args.host, port=args.port, block=True)
    return 0
