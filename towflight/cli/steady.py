"""``towflight steady``: the steady tow (straight, climbing, turning or helical) solved
directly."""

from __future__ import annotations

import argparse
import sys

from towflight.cli.options import add_scenario_options, finite_number
from towflight.errors import ScenarioError, TowflightError

HELP = "solve the steady tow (straight, climbing, turning or helical flight) directly"
DESCRIPTION = (
    "Solve the relative equilibrium of cable and body for the scenario's speed "
    "at t = 0 and the given turn and climb rates, on the dynamic scheme's mesh and time "
    "step; write DIR/steady.json (tensions, orbit radii, depth, lag) and "
    "DIR/steady_cable.csv (node positions, tension, angles)."
)


def add_arguments(steady: argparse.ArgumentParser) -> None:
    add_scenario_options(steady)
    steady.add_argument(
        "--turn-rate-rad-s",
        type=finite_number,
        default=0.0,
        metavar="W",
        help="turn rate, rad/s, positive to the right (default 0: straight)",
    )
    steady.add_argument(
        "--climb-rate-m-s",
        type=finite_number,
        default=0.0,
        metavar="C",
        help="climb rate, m/s, positive up (default 0: level)",
    )


def main(args: argparse.Namespace) -> int:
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
