"""``towflight sweep``: every case of a sweep file on a Dask cluster, and their table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from towflight.cli.options import positive_integer

HELP = "run a parameter sweep (grid or sampled) on Dask"
DESCRIPTION = (
    "Run every case of a sweep file (a base scenario, shared overrides, and a "
    "grid of [parameters] or a [sample] design) on a Dask cluster: DIR/case-NNNN/ per case "
    "and the table DIR/results.csv and results.parquet, one row per case. Exit 0 when "
    "every case completed, 1 when some failed (their rows say why). docs/sweeps.md."
)


def add_arguments(sweep: argparse.ArgumentParser) -> None:
    sweep.add_argument("sweep", type=Path, metavar="SWEEP.toml", help="sweep file")
    sweep.add_argument("--out", type=Path, required=True, metavar="DIR", help="sweep folder")
    sweep.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing distributed scheduler (tcp://host:port); default: a local cluster",
    )
    sweep.add_argument(
        "--workers",
        type=positive_integer,
        metavar="N",
        help="local cluster size (default: one worker process per core)",
    )
    sweep.add_argument(
        "--resume", action="store_true", help="keep the cases already done in DIR, run the rest"
    )
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from towflight.analysis.sweep.execute import run_sweep
    from towflight.analysis.sweep.spec import load_sweep

    spec = load_sweep(args.sweep)
    outcome = run_sweep(spec, args.out, args.scheduler, args.workers, args.resume, args.quiet)
    where = args.scheduler or "a local cluster"
    print(
        f"towflight: sweep {args.sweep}: {len(outcome.rows)} cases ({outcome.resumed} resumed), "
        f"{outcome.failed} failed, in {outcome.wall_time_s:.1f} s on {where} of "
        f"{len(outcome.workers)} workers; table in {args.out / 'results.csv'}"
    )
    for row in outcome.rows:
        if row["status"] != "completed":
            print(f"towflight: {row['case']}: {row['status']}: {row['message']}", file=sys.stderr)
    return 0 if outcome.failed == 0 else 1
