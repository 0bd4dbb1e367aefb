"""The per-step time outside the nonlinear solve, on the 150 s case of vs_moordyn.py.

    python benchmarks/step_overhead.py                       # 31 and 81 nodes, 5 repeats
    python benchmarks/step_overhead.py --nodes 31 --repeats 3 --profile 25
    python benchmarks/step_overhead.py --json out.json       # the figures as JSON too

Runs ``vs_moordyn.run_towflight``'s simulation (benchmarks/vs_moordyn.toml: 500 m of the
paper's cable, a drogue, a turn entered over 5 s, 1500 steps of 0.1 s) in this process, with
``QuasiNewtonSolver.solve`` timed apart, and prints the medians over the repeats of the CPU time
(``time.process_time``, which the other jobs on a shared machine disturb far less than the
wall time) and the wall time of the whole ``simulate`` call (equilibrium start included), of
the solves, and of the rest: the tow point, the winch, the mesh check, the old level of the
box cells, the history, the domain check, the records (issue 13's "per-step overhead").

``--profile N`` adds a cProfile of the first node count's run with every solve replayed (its
answer recorded by a first run and handed back, so the same steps are taken without solving):
only the time outside the solve, the N functions of most own time (cProfile inflates small
functions, so read its shares, not its seconds).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import platform
import pstats
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from vs_moordyn import towflight_simulation  # noqa: E402

import towflight  # noqa: E402
from towflight.numerics.broyden import QuasiNewtonSolver  # noqa: E402
from towflight.simulation import simulate  # noqa: E402

_SOLVE = QuasiNewtonSolver.solve


class SolveClock:
    """Wraps ``QuasiNewtonSolver.solve`` to add up its CPU and wall time; or to record what
    each solve returned, or to replay those answers without solving (``mode``)."""

    def __init__(self) -> None:
        self.cpu = self.wall = 0.0
        self.mode = "time"  # or "record", "replay"
        self.answers: list = []

    def install(self) -> None:
        clock = self

        def timed(solver, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
            if clock.mode == "replay":
                x_new, stats = clock.answers.pop(0)
                return x_new.copy(), stats
            cpu, wall = time.process_time(), time.perf_counter()
            try:
                answer = _SOLVE(solver, *args, **kwargs)
            finally:
                clock.cpu += time.process_time() - cpu
                clock.wall += time.perf_counter() - wall
            if clock.mode == "record":
                clock.answers.append((answer[0].copy(), answer[1]))
            return answer

        QuasiNewtonSolver.solve = timed


def measure(nodes: int, clock: SolveClock) -> dict:
    """One run: CPU and wall of the whole simulate() call and of its solves, and the steps."""
    sim = towflight_simulation(nodes)
    clock.cpu = clock.wall = 0.0
    cpu, wall = time.process_time(), time.perf_counter()
    outcome = simulate(sim)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    if outcome.status != "completed":
        raise SystemExit(f"the run failed at {nodes} nodes: {outcome.message}")
    return {
        "cpu": cpu,
        "wall": wall,
        "solve_cpu": clock.cpu,
        "solve_wall": clock.wall,
        "steps": outcome.steps,
    }


def profile_outside(nodes: int, clock: SolveClock, top: int) -> None:
    """cProfile of a run whose solves are replayed: every solve's answer recorded by a first
    run and handed back in turn, so the same steps are taken and only the time outside the
    solve is profiled."""
    clock.mode, clock.answers = "record", []
    simulate(towflight_simulation(nodes))
    clock.mode = "replay"
    sim = towflight_simulation(nodes)
    profiler = cProfile.Profile()
    profiler.enable()
    outcome = simulate(sim)
    profiler.disable()
    clock.mode = "time"
    if outcome.status != "completed" or clock.answers:
        raise SystemExit(f"the replayed run went astray: {outcome.message}")
    print(
        f"\ncProfile of the time outside QuasiNewtonSolver.solve (solves replayed), {nodes} nodes:"
    )
    pstats.Stats(profiler).sort_stats("tottime").print_stats(top)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--nodes", type=int, nargs="+", default=[31, 81])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--profile", type=int, default=0, metavar="N")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; load average at start {os.getloadavg()[0]:.2f}"
    )
    print(f"towflight from {Path(towflight.__file__).parent}")
    clock = SolveClock()
    clock.install()
    rows = []
    for nodes in args.nodes:
        measure(nodes, clock)  # the kernels loaded, the caches warm
        runs = [measure(nodes, clock) for _ in range(args.repeats)]
        steps = runs[0]["steps"]

        def median(key: str, runs: list[dict] = runs) -> float:
            return float(np.median([r[key] for r in runs]))

        def outside(kind: str, runs: list[dict] = runs) -> float:
            return float(np.median([r[kind] - r[f"solve_{kind}"] for r in runs]))

        row = {
            "nodes": nodes,
            "steps": steps,
            "cpu": median("cpu"),
            "wall": median("wall"),
            "solve_cpu": median("solve_cpu"),
            "solve_wall": median("solve_wall"),
            "outside_cpu": outside("cpu"),
            "outside_wall": outside("wall"),
        }
        rows.append(row)
        print(
            f"{nodes} nodes, {steps} steps (median of {args.repeats}): "
            f"CPU {row['cpu']:.3f} s, wall {row['wall']:.3f} s; "
            f"outside the solve CPU {1e3 * row['outside_cpu'] / steps:.3f} ms/step, "
            f"wall {1e3 * row['outside_wall'] / steps:.3f} ms/step; "
            f"the solve CPU {1e3 * row['solve_cpu'] / steps:.3f} ms/step"
        )
    print(f"load average at end {os.getloadavg()[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    if args.profile:
        profile_outside(args.nodes[0], clock, args.profile)


if __name__ == "__main__":
    main()
