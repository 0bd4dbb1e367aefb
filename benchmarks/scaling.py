"""Per-step cost against the node count (31-2000), the turn entered at once.

    python benchmarks/scaling.py                      # 31 100 300 1000 2000 nodes
    python benchmarks/scaling.py --nodes 31 1000 --repeats 5
    python benchmarks/scaling.py --methods broyden chord   # the solvers alternated

The case of benchmarks/run.py (500 m of the paper's cable, a drogue, 150 m/s, dt = 0.1 s) with
the turn to 0.0748 rad/s entered over 1 s-3 s, so that every step after the first second
solves a changing cable (in run.py's 20 s of straight flight the steps need no iteration).
Prints the median over the repeats of the wall time per step of 100 steps (10 s simulated),
the start (equilibrium) excluded, the cost per node, and the same in CPU time of the process
(``time.process_time``: on a machine shared with other work the wall time also counts the
time the process waits for a core; the CPU time does not). ``--methods`` runs each repeat
once with each per-step solver (``[solver] method``), alternated, and prints a row for each
with its iterations and Jacobians a step.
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
from towflight.numerics.broyden import SolverOptions
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

TURN = Schedule((1.0, 3.0), (0.0, 0.0748), "cosine")


#: the last run's outcome (its iterations and Jacobians)
LAST: dict = {}


def run(nodes: int, duration: float, method: str | None = None) -> tuple[float, int, float]:
    """(wall s, steps, CPU s) of one whole simulate() call: equilibrium start plus the loop;
    ``method``: the per-step solver (None: the default options)."""
    env = Environment()
    arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
    tow = PrescribedPath(Schedule.constant(150.0), TURN, Schedule.constant(0.0))
    options = {} if method is None else {"solver": SolverOptions(method=method)}
    sim = Simulation(
        CableProperties(), arc, Drogue(31.0, 0.05, env), tow, env, 0.1, duration, **options
    )
    started, cpu_started = time.perf_counter(), time.process_time()
    outcome = simulate(sim)
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    if outcome.status != "completed":
        raise SystemExit(f"scaling run failed at {nodes} nodes: {outcome.message}")
    LAST["outcome"] = outcome
    return wall, outcome.steps, cpu


def per_step(
    nodes: int, duration: float = 10.0, method: str | None = None
) -> tuple[float, float, float]:
    """(ms of wall per step of the loop, s of start, ms of CPU per step): a one-step run
    gives the start, which is taken off a 100-step run."""
    start, _, cpu_start = run(nodes, 0.1, method)
    wall, steps, cpu = run(nodes, duration, method)
    return 1e3 * (wall - start) / (steps - 1), start, 1e3 * (cpu - cpu_start) / (steps - 1)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--nodes", type=int, nargs="+", default=[31, 100, 300, 1000, 2000])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--methods", nargs="+", default=None, help="per-step solvers, alternated (default: none)"
    )
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    methods = args.methods or [None]
    print(
        f"{'nodes':>7}{'ms/step':>10}{'us/step/node':>14}{'start s':>9}{'CPU ms/step':>13}"
        f"{'CPU us/step/node':>18}"
        + ("  method       iterations Jacobians" if args.methods else "")
    )
    run(31, 3.0)  # imports, compiled kernels' load (the turn's refreshes load the Jacobian's)
    for nodes in args.nodes:
        runs: dict = {method: [] for method in methods}
        counts: dict = {}
        for _ in range(args.repeats):
            for method in methods:
                runs[method].append(per_step(nodes, method=method))
                outcome = LAST["outcome"]
                counts[method] = (outcome.iterations_mean, outcome.jacobians / outcome.steps)
        for method, rows in runs.items():
            ms = float(np.median([r[0] for r in rows]))
            start = float(np.median([r[1] for r in rows]))
            cpu = float(np.median([r[2] for r in rows]))
            label = ""
            if args.methods:
                iterations, jacobians = counts[method]
                label = f"  {method:<12}{iterations:>11.2f}{jacobians:>10.3f}"
            print(
                f"{nodes:>7}{ms:>10.3f}{1e3 * ms / nodes:>14.2f}{start:>9.3f}{cpu:>13.3f}"
                f"{1e3 * cpu / nodes:>18.2f}{label}",
                flush=True,
            )


if __name__ == "__main__":
    main()
