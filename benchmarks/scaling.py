"""Per-step cost against the node count (31-2000), the turn entered at once.

    python benchmarks/scaling.py                      # 31 100 300 1000 2000 nodes
    python benchmarks/scaling.py --nodes 31 1000 --repeats 5

The case of benchmarks/run.py (500 m of the paper's cable, a drogue, 150 m/s, dt = 0.1 s) with
the turn to 0.0748 rad/s entered over 1 s-3 s, so that every step after the first second
solves a changing cable (in run.py's 20 s of straight flight the steps need no iteration).
Prints the median over the repeats of the wall time per step of 100 steps (10 s simulated),
the start (equilibrium) excluded, the cost per node, and the same in CPU time of the process
(``time.process_time``: on a machine shared with other work the wall time also counts the
time the process waits for a core; the CPU time does not).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

TURN = Schedule((1.0, 3.0), (0.0, 0.0748), "cosine")


def run(nodes: int, duration: float) -> tuple[float, int, float]:
    """(wall s, steps, CPU s) of one whole simulate() call: equilibrium start plus the loop."""
    env = Environment()
    arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
    tow = PrescribedPath(Schedule.constant(150.0), TURN, Schedule.constant(0.0))
    sim = Simulation(CableProperties(), arc, Drogue(31.0, 0.05, env), tow, env, 0.1, duration)
    started, cpu_started = time.perf_counter(), time.process_time()
    outcome = simulate(sim)
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    if outcome.status != "completed":
        raise SystemExit(f"scaling run failed at {nodes} nodes: {outcome.message}")
    return wall, outcome.steps, cpu


def per_step(nodes: int, duration: float = 10.0) -> tuple[float, float, float]:
    """(ms of wall per step of the loop, s of start, ms of CPU per step): a one-step run
    gives the start, which is taken off a 100-step run."""
    start, _, cpu_start = run(nodes, 0.1)
    wall, steps, cpu = run(nodes, duration)
    return 1e3 * (wall - start) / (steps - 1), start, 1e3 * (cpu - cpu_start) / (steps - 1)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--nodes", type=int, nargs="+", default=[31, 100, 300, 1000, 2000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'nodes':>7}{'ms/step':>10}{'us/step/node':>14}{'start s':>9}{'CPU ms/step':>13}"
        f"{'CPU us/step/node':>18}"
    )
    run(31, 0.5)  # imports, compiled kernels' load
    for nodes in args.nodes:
        runs = [per_step(nodes) for _ in range(args.repeats)]
        ms = float(np.median([r[0] for r in runs]))
        start = float(np.median([r[1] for r in runs]))
        cpu = float(np.median([r[2] for r in runs]))
        print(
            f"{nodes:>7}{ms:>10.3f}{1e3 * ms / nodes:>14.2f}{start:>9.3f}{cpu:>13.3f}"
            f"{1e3 * cpu / nodes:>18.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
