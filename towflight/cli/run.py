"""``towflight run``: run a scenario and write its results (optionally watched live or
recorded for rerun)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from towflight.cli.options import add_scenario_options, add_server_options, non_negative_number

HELP = "run a scenario and write its results"
DESCRIPTION = (
    "Run a scenario file (TOML) and write timeseries.csv, cable/ (per-node "
    "chunks), scenario.toml and summary.json into the output folder, streamed while the "
    "run goes (readable at any moment; --resume continues an interrupted run)."
)
#: the subparser's epilog is the program's examples
EXAMPLES = True


def add_arguments(run: argparse.ArgumentParser) -> None:
    add_scenario_options(
        run,
        "scenario file (see scenarios/); without it, the embedded default: the paper's "
        "manoeuvre 1 (scenarios/paper-1-circle-payout.toml)",
        optional=True,
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted or killed run in --out from its last checkpoint (the "
        "same scenario and --set options); it ends with the files of an uninterrupted run",
    )
    run.add_argument(
        "--rrd",
        type=Path,
        metavar="FILE",
        help="also write a rerun recording (.rrd) of the run; open it with `rerun FILE`",
    )
    run.add_argument(
        "--live",
        action="store_true",
        help="watch the run in the browser while it computes (viser web viewer)",
    )
    run.add_argument(
        "--speedup",
        type=non_negative_number,
        default=10.0,
        help="with --live: simulated seconds per wall-clock second (default 10; 0 = as fast "
        "as the solver goes)",
    )
    add_server_options(run)


def main(args: argparse.Namespace) -> int:
    from towflight import api
    from towflight.outputs import check_recording_file

    sc = api.load_scenario(args.scenario, args.overrides)
    if args.rrd:
        check_recording_file(args.rrd)  # the results folder is checked by api.run
    observers = []
    live = None
    if args.live:
        from towflight.viz.viewer import LiveViewer

        live = LiveViewer(
            host=args.host,
            port=args.port,
            speedup=args.speedup or None,
            title=sc["name"],
            keep_open=True,
        )
        observers.append(live)
    if args.rrd and not args.resume:
        from towflight.viz.rerun_log import LiveRecording

        # streamed: the recording holds the run up to its last flush at any moment
        observers.append(LiveRecording(args.rrd, scenario_name=sc["name"]))
    results = api.run(
        sc, args.out, progress=not args.quiet, observers=observers, resume=args.resume
    )
    outcome = results.outcome
    assert outcome is not None  # a run just computed
    for saturation in results.saturations or []:
        print(f"towflight: autopilot: {saturation.describe()}", file=sys.stderr)
    if outcome.status == "completed":
        print(
            f"towflight: {sc['name']}: {outcome.steps} steps to t = {outcome.simulated_time:g} s "
            f"in {outcome.wall_time:.2f} s; results in {args.out}"
        )
    else:
        print(f"towflight: run failed: {outcome.message}", file=sys.stderr)
        print(f"towflight: the {outcome.steps} steps computed are in {args.out}", file=sys.stderr)
    if outcome.fallbacks.steps:
        print(f"towflight: {outcome.fallbacks.describe(outcome.steps)}")
    if args.rrd and args.resume and outcome.last is not None:
        from towflight.viz.rerun_log import write_recording

        write_recording(args.out, args.rrd)  # the whole run, from the results folder
    if args.rrd and outcome.last is not None:
        print(f"towflight: rerun recording in {args.rrd}")
    if live is not None:
        print("towflight: the viewer keeps serving the run; Ctrl-C to stop")
        live.serve_forever()
    return 0 if outcome.status == "completed" else 1
