"""The coupled run against the prescribed run of the same scenario, and the JSBSim step's parts.

    python benchmarks/coupled_ratio.py              # 30 s, median of 3
    python benchmarks/coupled_ratio.py --duration 150 --repeats 5

Scenario: ``benchmarks/run.py``'s straight-then-turn (the paper's cable, a drogue, 31 nodes,
20 s straight then a 0.0748 rad/s level turn entered over 2 s, dt = 0.1 s) in the standard
atmosphere at 3000 m, flown prescribed and by JSBSim's learjet35 (12 JSBSim steps of 1/120 s a
cable step). The prescribed and coupled runs alternate within each repeat; figures are medians.
The JSBSim step is split into ``fdm.run()`` alone and the rest (autopilot, property reads and
writes), both from the flight without a cable (the tow point advanced with zero force).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from run import jsbsim_tow_point, straight_then_turn  # benchmarks/run.py, beside this file

from towflight.environment import Environment

CABLE_DT_S = 0.1


def flight_alone(duration: float) -> tuple[float, int]:
    """Wall time of the JSBSim flight without a cable, and its number of JSBSim steps."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    steps = int(round(duration / CABLE_DT_S))
    started = time.perf_counter()
    for n in range(1, steps + 1):
        tow.advance(n * CABLE_DT_S, np.zeros(3))
    return time.perf_counter() - started, tow._steps


def fdm_run_alone(steps: int) -> float:
    """Wall time of ``steps`` bare ``fdm.run()`` calls from the trimmed start, s."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    run = tow.fdm.run
    started = time.perf_counter()
    for _ in range(steps):
        run()
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s (default 30)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    env = Environment.standard(3000.0)
    straight_then_turn(31, 2.0, env=env)  # warm-up: numba's cache, imports
    straight_then_turn(31, 2.0, tow=jsbsim_tow_point(), env=env)
    prescribed, coupled, flight, bare = [], [], [], []
    for _ in range(args.repeats):
        prescribed.append(straight_then_turn(31, args.duration, env=env)["wall_s"])
        coupled.append(
            straight_then_turn(31, args.duration, tow=jsbsim_tow_point(), env=env)["wall_s"]
        )
        wall, jsbsim_steps = flight_alone(args.duration)
        flight.append(wall)
        bare.append(fdm_run_alone(jsbsim_steps))
    p, c, fl, b = (statistics.median(x) for x in (prescribed, coupled, flight, bare))
    per_step_us = 1e6 * fl / jsbsim_steps
    run_us = 1e6 * b / jsbsim_steps
    print(
        f"{args.duration:g} s, median of {args.repeats}, load "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    print(f"prescribed {p:.3f} s, coupled {c:.3f} s: coupled / prescribed {c / p:.2f}")
    print(
        f"per JSBSim step ({jsbsim_steps} steps, flight without a cable): {per_step_us:.1f} us, "
        f"of which fdm.run() {run_us:.1f} us and the autopilot with its property traffic "
        f"{per_step_us - run_us:.1f} us; {1e3 * fl / (jsbsim_steps / 12):.2f} ms of flight a "
        "cable step"
    )


if __name__ == "__main__":
    main()
