"""The ``towflight`` command line.

Exit codes: 0 the run completed; 1 it failed part-way (the results so far are written and the
reason printed); 2 bad input (a scenario that does not parse, an unknown key, a value out of
range): the message names the key and what is allowed, without a traceback.
"""

from __future__ import annotations

import argparse
import math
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
  towflight run scenarios/paper-1-circle-payout.toml --out runs/p1 --rrd runs/p1.rrd
  towflight run scenarios/level-turn.toml --out runs/turn --live      watch it in the browser
  towflight view runs/turn       replay a finished run in the browser
  towflight plot runs/turn       figures (PNG) in runs/turn/figures
  towflight steady scenarios/level-turn.toml --out runs/st --turn-rate-rad-s 0.0748
  towflight keys                 every scenario key, its default and meaning
  towflight sweep sweeps/level-turn-grid.toml --out runs/grid    a parameter sweep on Dask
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
        description="Run a scenario file (TOML) and write timeseries.csv, cable/ (per-node "
        "chunks), scenario.toml and summary.json into the output folder, streamed while the "
        "run goes (readable at any moment; --resume continues an interrupted run).",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument(
        "scenario",
        type=Path,
        nargs="?",
        help="scenario file (see scenarios/); without it, the embedded default: the paper's "
        "manoeuvre 1 (scenarios/paper-1-circle-payout.toml)",
    )
    _add_scenario_options(run)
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
        type=_non_negative_number,
        default=10.0,
        help="with --live: simulated seconds per wall-clock second (default 10; 0 = as fast "
        "as the solver goes)",
    )
    _add_server_options(run)

    view = commands.add_parser(
        "view",
        help="replay a finished run in the browser",
        description="Serve the viser web viewer for a results folder and print its URL.",
    )
    view.add_argument("results", type=Path, metavar="DIR", help="results folder of a run")
    _add_server_options(view)

    plot = commands.add_parser(
        "plot",
        help="write figures (PNG) of a finished run",
        description="Paths in the xy plane, tensions at both ends, the end of the path in "
        "detail, cable length and node count, altitude and the body's attitude.",
    )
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

    compare = commands.add_parser(
        "compare",
        help="run a scenario prescribed, coupled (JSBSim) and replayed, and compare",
        description="Run a scenario three ways (prescribed path, JSBSim flying it with the "
        "cable force, and the prescribed mode replaying the flown path) into DIR/prescribed, "
        "DIR/jsbsim and DIR/replay, and write comparison.md, comparison.csv and figures into "
        "DIR: tension ripple and peaks after each change of the turn or climb rate, path "
        "differences, the throttle the tow costs.",
    )
    compare.add_argument("scenario", type=Path, help="scenario file (see scenarios/)")
    _add_scenario_options(compare)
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

    steady = commands.add_parser(
        "steady",
        help="solve the steady tow (straight, climbing, turning or helical flight) directly",
        description="Solve the relative equilibrium of cable and body for the scenario's speed "
        "at t = 0 and the given turn and climb rates, on the dynamic scheme's mesh and time "
        "step; write DIR/steady.json (tensions, orbit radii, depth, lag) and "
        "DIR/steady_cable.csv (node positions, tension, angles).",
    )
    steady.add_argument("scenario", type=Path, help="scenario file (see scenarios/)")
    _add_scenario_options(steady)
    steady.add_argument(
        "--turn-rate-rad-s",
        type=_finite_number,
        default=0.0,
        metavar="W",
        help="turn rate, rad/s, positive to the right (default 0: straight)",
    )
    steady.add_argument(
        "--climb-rate-m-s",
        type=_finite_number,
        default=0.0,
        metavar="C",
        help="climb rate, m/s, positive up (default 0: level)",
    )

    _add_sweep_parser(commands)

    keys = commands.add_parser("keys", help="list every scenario key with its default")
    keys.set_defaults(command="keys")
    return parser


def _add_sweep_parser(commands: argparse._SubParsersAction) -> None:
    sweep = commands.add_parser(
        "sweep",
        help="run a parameter sweep (grid or sampled) on Dask",
        description="Run every case of a sweep file (a base scenario, shared overrides, and a "
        "grid of [parameters] or a [sample] design) on a Dask cluster: DIR/case-NNNN/ per case "
        "and the table DIR/results.csv and results.parquet, one row per case. Exit 0 when "
        "every case completed, 1 when some failed (their rows say why). docs/sweeps.md.",
    )
    sweep.add_argument("sweep", type=Path, metavar="SWEEP.toml", help="sweep file")
    sweep.add_argument("--out", type=Path, required=True, metavar="DIR", help="sweep folder")
    sweep.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing distributed scheduler (tcp://host:port); default: a local cluster",
    )
    sweep.add_argument(
        "--workers",
        type=_positive_integer,
        metavar="N",
        help="local cluster size (default: one worker process per core)",
    )
    sweep.add_argument(
        "--resume", action="store_true", help="keep the cases already done in DIR, run the rest"
    )
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")


def _positive_integer(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value}: must be at least 1")
    return value


def _add_scenario_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a scenario key; VALUE is read as TOML (a bare word as a string); repeatable",
    )


def _add_server_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the viewer binds to (default 127.0.0.1, this machine only)",
    )
    parser.add_argument(
        "--port", type=_port, default=8080, help="viewer port (default 8080; 0: any free port)"
    )


def _non_negative_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or value < 0.0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number, zero or positive")
    return value


def _finite_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number")
    return value


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{value}: a port is between 0 and 65535")
    return value


def _print_keys() -> None:
    def show(section: str, fields: dict) -> None:
        print(f"[{section}]" if section else "(top level)")
        for key, spec in fields.items():
            default = spec.default if spec.default != "" else '""'
            default = "(not set)" if spec.default is None else default
            listed = ", ".join(c or '""' for c in spec.choices)
            choices = f" (one of: {listed})" if spec.choices else ""
            print(f"  {key} = {default}")
            print(textwrap.indent(textwrap.fill(spec.doc + choices, 88), "      "))

    show("", scenario_io.TOP_LEVEL)
    for section, fields in scenario_io.SECTIONS.items():
        show(section, fields)
    for model, fields in scenario_io.BODY_MODELS.items():
        show(f'body]  (model = "{model}"', fields)


def _run(args: argparse.Namespace) -> int:
    # imported here so that `towflight --help` stays instant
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


def _view(args: argparse.Namespace) -> int:
    from towflight.viz.viewer import serve_replay

    _check_results(args.results)
    serve_replay(args.results, host=args.host, port=args.port, block=True)
    return 0


def _plot(args: argparse.Namespace) -> int:
    from towflight.viz.plots import write_figures

    if (args.results / "sweep.toml").is_file():
        from towflight.viz.sweep_plots import write_sweep_figures

        out = args.out or args.results / "figures"
        for path in write_sweep_figures(args.results, out, args.breaking_strength_N):
            print(path)
        return 0
    if args.breaking_strength_N is not None:
        raise TowflightError(
            f"--breaking-strength-N: {args.results} is a run, not a sweep folder; the option "
            "draws the breaking strength on a sweep's tension figures"
        )
    _check_results(args.results)
    out = args.out or args.results / "figures"
    for path in write_figures(args.results, out):
        print(path)
    return 0


def _check_results(results: Path) -> None:
    from towflight.api import require_results_folder

    require_results_folder(results)


def _compare(args: argparse.Namespace) -> int:
    from towflight.analysis.comparison import compare
    from towflight.analysis.staggering import StaggeringRunError
    from towflight.outputs import check_results_folder

    sc = scenario_io.load(args.scenario, args.overrides)
    if args.winch is not None:
        return _compare_winches(args, sc)
    check_results_folder(args.out)
    try:
        result = compare(sc, args.out, quiet=args.quiet, staggering=args.staggering)
    except StaggeringRunError as exc:
        print(f"towflight: {exc}", file=sys.stderr)
        return 1
    except ScenarioError as exc:
        raise ScenarioError(f"{args.scenario}: {exc}") from None
    for mode, run in result.runs.items():
        if run.status != "completed":
            print(f"towflight: the {mode} run {run.status}: {run.message}", file=sys.stderr)
    walls = ", ".join(f"{m} {r.wall_time:.2f} s" for m, r in result.runs.items())
    print(f"towflight: {sc['name']}: compared ({walls}); results in {args.out}")
    print(f"towflight: tables in {args.out / 'comparison.md'} and {args.out / 'comparison.csv'}")
    return 0 if result.completed else 1


def _compare_winches(args: argparse.Namespace, sc: dict) -> int:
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
    for label, run in result.runs.items():
        if run.status != "completed":
            print(f"towflight: the {label} run {run.status}: {run.message}", file=sys.stderr)
    walls = ", ".join(f"{m} {r.wall_time:.2f} s" for m, r in result.runs.items())
    print(f"towflight: {sc['name']}: winch models compared ({walls}); results in {args.out}")
    print(
        f"towflight: tables in {args.out / 'winch_comparison.md'} and "
        f"{args.out / 'winch_comparison.csv'}"
    )
    return 0 if result.completed else 1


def _steady(args: argparse.Namespace) -> int:
    from towflight import api

    sc = api.load_scenario(args.scenario, args.overrides)
    try:
        result = api.solve_steady(sc, args.turn_rate_rad_s, args.climb_rate_m_s, out=args.out)
    except ScenarioError:
        raise
    except TowflightError as exc:  # no steady state found: the solver says where it stopped
        print(f"towflight: steady: {exc}", file=sys.stderr)
        return 1
    s = result.summary
    print(
        f"towflight: {sc['name']}: steady tow in {s['solve_time_s']:.3f} s: tension "
        f"{s['tension_aircraft_end_N']:.1f} N at the aircraft, {s['tension_body_end_N']:.1f} N "
        f"at the body, {s['body_below_aircraft_m']:.1f} m below; results in {args.out}"
    )
    return 0


def _sweep(args: argparse.Namespace) -> int:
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
        if args.command == "compare":
            return _compare(args)
        if args.command == "steady":
            return _steady(args)
        if args.command == "view":
            return _view(args)
        if args.command == "plot":
            return _plot(args)
        if args.command == "sweep":
            return _sweep(args)
    except TowflightError as exc:
        print(f"towflight: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("towflight: interrupted", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
