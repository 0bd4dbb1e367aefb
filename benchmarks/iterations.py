"""Nonlinear iterations, Jacobians and residual evaluations a step, and the step's cost.

    python benchmarks/iterations.py                   # every case, once
    python benchmarks/iterations.py --cases turn-31 scaling-1000 --repeats 3
    python benchmarks/iterations.py --refresh-after 6 --tolerance 1e-9   # a policy's effect

Cases:
    turn-31, turn-81      the 150 s case of benchmarks/vs_moordyn.py (benchmarks/vs_moordyn.toml,
                          the turn entered over 5 s at t = 10 s) at 31 and 81 nodes;
    scaling-81, -1000     the case of benchmarks/scaling.py (the turn entered over 1-3 s,
                          10 s simulated, 100 steps) at 81 and 1000 nodes;
    payout                scenarios/paper-1-circle-payout.toml (150 s, 6-DOF module, the
                          winch paying out 1000 m: the mesh grows from 31 to 39 nodes);
    retrieval             scenarios/paper-3-climbing-semicircle-retrieval.toml (120 s, the
                          module, 300 m reeled in: nodes removed).

Counted around every ``QuasiNewtonSolver.solve`` of the time steps (the equilibrium start's
solves are not steps and are left out): solves (more than one a step only on the fallback
ladder), iterations (``SolveStats.iterations``: residual evaluations after the start's, line
search trials included), Jacobians rebuilt, and residual evaluations = iterations + one at
the start of each solve (a Jacobian's own finite differences are not counted). The time is
that of ``Run._step`` (solve, tow point, winch, record) in wall and CPU seconds
(``time.process_time``: the machine is shared, so wall time is noisy), median over repeats.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from towflight import assemble, scenario
from towflight.numerics import broyden
from towflight.simulation import Simulation, loop, simulate

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def turn_case(nodes: int) -> Simulation:
    """benchmarks/vs_moordyn.py's towflight run at ``nodes`` (the paper's mesh map)."""
    ratio = 1.15 ** (30.0 / (nodes - 1))
    sc = scenario.load(
        HERE / "vs_moordyn.toml", [f"cable.nodes={nodes}", f"cable.grading_ratio={ratio!r}"]
    )
    return assemble.simulation(sc)


def scaling_case(nodes: int, duration: float = 10.0) -> Simulation:
    """benchmarks/scaling.py's run (10 s, the turn over 1-3 s)."""
    from scaling import TURN  # benchmarks/scaling.py, beside this file

    from towflight.body.drogue import Drogue
    from towflight.cable.mesh import graded_arc_lengths
    from towflight.cable.properties import CableProperties
    from towflight.environment import Environment
    from towflight.schedule import Schedule
    from towflight.towpoint.prescribed import PrescribedPath

    env = Environment()
    arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
    tow = PrescribedPath(Schedule.constant(150.0), TURN, Schedule.constant(0.0))
    return Simulation(CableProperties(), arc, Drogue(31.0, 0.05, env), tow, env, 0.1, duration)


def scenario_case(name: str) -> Simulation:
    return assemble.simulation(scenario.load(ROOT / "scenarios" / f"{name}.toml", []))


CASES: dict[str, Callable[[], Simulation]] = {
    "turn-31": lambda: turn_case(31),
    "turn-81": lambda: turn_case(81),
    "scaling-81": lambda: scaling_case(81),
    "scaling-1000": lambda: scaling_case(1000),
    "payout": lambda: scenario_case("paper-1-circle-payout"),
    "retrieval": lambda: scenario_case("paper-3-climbing-semicircle-retrieval"),
}


@dataclasses.dataclass
class Counts:
    solves: int = 0
    iterations: int = 0
    jacobians: int = 0
    max_iterations: int = 0
    wall: float = 0.0
    cpu: float = 0.0
    steps: int = 0


def measure(sim: Simulation) -> tuple[Counts, str]:
    """Run ``sim``, counting the steps' solves; returns the counts and the run's status."""
    counts = Counts()
    in_step = [False]
    solve, step = broyden.QuasiNewtonSolver.solve, loop.Run._step

    def counted_solve(self, fun, x0, method=None):  # noqa: ANN001, ANN202
        if not in_step[0]:
            return solve(self, fun, x0, method)
        counts.solves += 1
        try:
            result = solve(self, fun, x0, method)
        except broyden.ConvergenceError as exc:
            if exc.stats is not None:
                counts.iterations += exc.stats.iterations
                counts.jacobians += exc.stats.jacobians
            raise
        counts.iterations += result[1].iterations
        counts.jacobians += result[1].jacobians
        counts.max_iterations = max(counts.max_iterations, result[1].iterations)
        return result

    def timed_step(self, n):  # noqa: ANN001, ANN202
        in_step[0] = True
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            step(self, n)
        finally:
            counts.wall += time.perf_counter() - wall
            counts.cpu += time.process_time() - cpu
            counts.steps += 1
            in_step[0] = False

    broyden.QuasiNewtonSolver.solve, loop.Run._step = counted_solve, timed_step
    try:
        outcome = simulate(sim, keep_records=False)
    finally:
        broyden.QuasiNewtonSolver.solve, loop.Run._step = solve, step
    return counts, outcome.status if outcome.status == "completed" else outcome.message


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--tolerance", type=float, help="the solver's tolerance (default its own)")
    parser.add_argument("--refresh-after", type=int, help="SolverOptions.refresh_after")
    parser.add_argument("--max-jacobians", type=int, help="SolverOptions.max_jacobians")
    args = parser.parse_args()
    changes = {
        key: value
        for key, value in (
            ("tolerance", args.tolerance),
            ("refresh_after", args.refresh_after),
            ("max_jacobians", args.max_jacobians),
        )
        if value is not None
    }
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f}; solver options changed: {changes or 'none'}"
    )
    print(
        f"{'case':>13}{'nodes':>7}{'steps':>7}{'it/step':>9}{'max it':>8}{'jac/step':>10}"
        f"{'res/step':>10}{'solves':>8}{'wall ms/step':>14}{'cpu ms/step':>13}"
    )
    simulate(scaling_case(31, 0.5))  # imports, compiled kernels' load
    for name in args.cases:
        runs = []
        for _ in range(args.repeats):
            sim = CASES[name]()
            sim.solver = dataclasses.replace(sim.solver, **changes)
            nodes = len(sim.arc_length)
            runs.append(measure(sim))
        counts, status = runs[0]
        steps = max(counts.steps, 1)
        wall = statistics.median(r[0].wall for r in runs) / steps
        cpu = statistics.median(r[0].cpu for r in runs) / steps
        print(
            f"{name:>13}{nodes:>7}{counts.steps:>7}{counts.iterations / steps:>9.3f}"
            f"{counts.max_iterations:>8}{counts.jacobians / steps:>10.3f}"
            f"{(counts.iterations + counts.solves) / steps:>10.3f}{counts.solves:>8}"
            f"{1e3 * wall:>14.3f}{1e3 * cpu:>13.3f}",
            flush=True,
        )
        if status != "completed":
            print(f"    {name}: {status}")
        if len({(r[0].iterations, r[0].jacobians) for r in runs}) > 1:
            print(f"    {name}: the counts differed between repeats")


if __name__ == "__main__":
    main()
