"""The coupled run against the prescribed run of the same scenario, and the JSBSim step's parts.

    python benchmarks/coupled_ratio.py              # 30 s, median of 3
    python benchmarks/coupled_ratio.py --duration 150 --repeats 5

Scenario: ``benchmarks/run.py``'s straight-then-turn (the paper's cable, a drogue, 31 nodes,
20 s straight then a 0.0748 rad/s level turn entered over 2 s, dt = 0.1 s) in the standard
atmosphere at 3000 m, flown prescribed and by JSBSim's learjet35 (12 JSBSim steps of 1/120 s a
cable step). The prescribed and coupled runs alternate within each repeat; figures are medians.
The flight without a cable (the tow point advanced with zero force), a cable step's cost, is
split into ``fdm.run()`` alone (12 a cable step), the tow point's state (``_state``, once a
cable step) and the rest: the autopilot with its property reads and writes, and the force.
Every figure in wall and CPU time (``time.process_time``: the machine is shared).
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
JSBSIM_STEPS_PER_CABLE_STEP = 12


def timed(function, *args, **kwargs) -> tuple[float, float]:
    """(wall, CPU) seconds of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    function(*args, **kwargs)
    return time.perf_counter() - wall, time.process_time() - cpu


def flight_alone(duration: float) -> tuple[float, float, int, int]:
    """Wall and CPU time of the JSBSim flight without a cable (zero force), its number of
    cable steps and of JSBSim steps."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    steps = int(round(duration / CABLE_DT_S))
    zero = np.zeros(3)

    def fly() -> None:
        for n in range(1, steps + 1):
            tow.advance(n * CABLE_DT_S, zero)

    wall, cpu = timed(fly)
    return wall, cpu, steps, tow._steps


def fdm_run_alone(steps: int) -> tuple[float, float]:
    """Wall and CPU time of ``steps`` bare ``fdm.run()`` calls from the trimmed start."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    run = tow.fdm.run

    def fly() -> None:
        for _ in range(steps):
            run()

    return timed(fly)


def state_alone(calls: int) -> tuple[float, float]:
    """Wall and CPU time of ``calls`` of the tow point's state (``_state``, once a cable step)."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    tow.advance(1.0, np.zeros(3))
    state = tow._state

    def read() -> None:
        for _ in range(calls):
            state(1.0)

    return timed(read)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s (default 30)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    env = Environment.standard(3000.0)
    straight_then_turn(31, 2.0, env=env)  # warm-up: numba's cache, imports
    straight_then_turn(31, 2.0, tow=jsbsim_tow_point(), env=env)
    runs: dict[str, list[tuple[float, float]]] = {
        k: [] for k in ("prescribed", "coupled", "flight", "fdm.run", "_state")
    }
    for _ in range(args.repeats):
        runs["prescribed"].append(timed(straight_then_turn, 31, args.duration, env=env))
        tow = jsbsim_tow_point()
        runs["coupled"].append(timed(straight_then_turn, 31, args.duration, tow=tow, env=env))
        wall, cpu, cable_steps, jsbsim_steps = flight_alone(args.duration)
        runs["flight"].append((wall, cpu))
        runs["fdm.run"].append(fdm_run_alone(jsbsim_steps))
        runs["_state"].append(state_alone(cable_steps))
    median = {k: tuple(statistics.median(x[i] for x in v) for i in (0, 1)) for k, v in runs.items()}
    print(
        f"{args.duration:g} s, median of {args.repeats}, load "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}"
    )
    for i, clock in enumerate(("wall", "CPU")):
        p, c = median["prescribed"][i], median["coupled"][i]
        per_cable_step = {k: 1e3 * median[k][i] / cable_steps for k in median}
        rest = per_cable_step["flight"] - per_cable_step["fdm.run"] - per_cable_step["_state"]
        print(
            f"{clock}: prescribed {p:.3f} s, coupled {c:.3f} s: coupled / prescribed "
            f"{c / p:.2f}; flight without a cable {per_cable_step['flight']:.3f} ms a cable step "
            f"({JSBSIM_STEPS_PER_CABLE_STEP} JSBSim steps): fdm.run() "
            f"{per_cable_step['fdm.run']:.3f}, _state {per_cable_step['_state']:.3f}, the "
            f"autopilot with its property traffic and the force {rest:.3f} ms "
            f"({1e3 * rest / JSBSIM_STEPS_PER_CABLE_STEP:.1f} us a JSBSim step)"
        )


if __name__ == "__main__":
    main()
