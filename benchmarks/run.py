"""Benchmarks: wall time per step and per simulated second, against the node count.

    python benchmarks/run.py            # all cases
    python benchmarks/run.py --quick    # shorter runs

Case: the paper's cable (500 m) and a drogue, 20 s straight then a level turn at
0.0748 rad/s entered over 2 s, dt = 0.1 s. Meshes of 31, 100, 300 and 1000 nodes share the
graded mesh map of the paper's (ratio 1.15 at 31 nodes, 1.15^(30/(n-1)) at n nodes), so
refining shrinks every element. Target: 150 s with 31-40 nodes in under 1.5 s on one core.

Coupled case: the same manoeuvre (drogue, 31 nodes) with JSBSim's learjet35 flying it and
feeling the cable force (1/120 s JSBSim steps, 12 per cable step), against the prescribed
path; the cost of the JSBSim flight alone (no cable) is shown for the split.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from functools import partial

import numpy as np

from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

TURN = Schedule((20.0, 22.0), (0.0, 0.0748), "cosine")


def jsbsim_tow_point():
    """The learjet35 flying the benchmark's straight-then-turn (a fresh model per run)."""
    from towflight.towpoint.jsbsim_aircraft import JSBSimTowPoint

    return JSBSimTowPoint(
        "learjet35",
        speed_m_s=Schedule.constant(150.0),
        turn_rate_rad_s=TURN,
        climb_rate_m_s=Schedule.constant(0.0),
    )


def straight_then_turn(
    nodes: int,
    duration: float,
    body_factory=None,
    tow=None,
    cable=None,
    levels=None,
    env: Environment | None = None,
) -> dict:
    env = env or Environment()
    arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
    tow = tow or PrescribedPath(
        Schedule.constant(150.0),
        TURN,
        Schedule.constant(0.0),
    )
    body = body_factory(env) if body_factory else Drogue(31.0, 0.05, env)
    sim = Simulation(
        cable or CableProperties(),
        arc,
        body,
        tow,
        env,
        0.1,
        duration,
        levels=levels or TimeLevels.centred(),
    )
    started = time.perf_counter()
    outcome = simulate(sim)
    wall = time.perf_counter() - started
    if outcome.status != "completed":
        raise SystemExit(f"benchmark run failed: {outcome.message}")
    return {
        "nodes": nodes,
        "steps": outcome.steps,
        "wall_s": wall,
        "ms_per_step": 1e3 * wall / outcome.steps,
        "wall_per_sim_s": wall / duration,
        "iterations": outcome.iterations_mean,
        "jacobians": outcome.jacobians,
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="shorter runs")
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )
    cases = [(31, 150.0), (100, 60.0), (300, 40.0), (1000, 30.0)]
    if args.quick:
        cases = [(n, min(d, 30.0)) for n, d in cases]
    print("drogue, straight then turn, dt = 0.1 s")
    header = ("nodes", "steps", "wall s", "ms/step", "wall/sim s", "iter/step", "jacobians")
    print("".join(f"{h:>11}" for h in header) + f"{'us/step/node':>14}")
    for nodes, duration in cases:
        show(straight_then_turn(nodes, duration))
    print("6-DOF module (backward Euler, then trapezoidal: the default), straight then turn")
    print("".join(f"{h:>11}" for h in header) + f"{'us/step/node':>14}")
    duration = 30.0 if args.quick else 150.0
    for scheme in ("backward_euler", "trapezoidal"):

        def module(env, scheme=scheme):
            return ModuleBody(ModuleParameters(time_scheme=scheme), env)

        show(straight_then_turn(31, duration, module))
    time_schemes(duration, header)
    coupled_case(30.0 if args.quick else 150.0, header)
    kernel_costs()


def time_schemes(duration: float, header: tuple[str, ...]) -> None:
    """Cost per step of each time scheme and of material damping, 31 nodes, alternated."""
    alpha = TimeLevels.generalized_alpha(0.5)
    damped = CableProperties(axial_damping=4500.0)

    def module(env):
        return ModuleBody(ModuleParameters(), env)

    cases = {
        "drogue, box": {},
        "drogue, generalized_alpha 0.5": {"levels": alpha},
        "drogue, box, c = 4500 N s": {"cable": damped},
        "module (trapezoidal), box": {"body_factory": module},
        "module, generalized_alpha 0.5": {"body_factory": module, "levels": alpha},
    }
    print(f"time schemes, straight then turn, {duration:g} s, dt = 0.1 s (median of 3, alternated)")
    walls: dict[str, list[dict]] = {name: [] for name in cases}
    for _ in range(3):
        for name, kwargs in cases.items():
            walls[name].append(straight_then_turn(31, duration, **kwargs))
    print(f"{'case':>32}{'ms/step':>11}{'iter/step':>11}")
    for name, runs in walls.items():
        runs.sort(key=lambda r: r["ms_per_step"])
        median = runs[1]
        print(f"{name:>32}{median['ms_per_step']:11.3f}{median['iterations']:11.2f}")


def best_of(call, repeats: int = 20) -> float:
    """Fastest of ``repeats`` calls, microseconds (other load on the machine only adds)."""
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return 1e6 * min(times)


def kernel_costs() -> None:
    """The per-iteration kernels against the node count: what makes a step O(nodes)."""
    from towflight.numerics.banded import BandedLU
    from towflight.simulation.step_system import StepSystem
    from towflight.steady.straight import discrete_equilibrium

    print("kernels per call (best of 20): residual, compiled Jacobian + banded LU, LU solve")
    print(
        f"{'nodes':>11}{'residual us':>14}{'jacobian us':>14}{'solve us':>11}{'res. us/node':>14}"
    )
    env = Environment()
    for nodes in (31, 100, 300, 1000):
        arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
        system = StepSystem(CableProperties(), arc, Drogue(31.0, 0.05, env), env)
        x = discrete_equilibrium(system, np.array([150.0, 0.0, 0.0]))
        fun = system.step_equations(x, np.array([150.0, 1.0, 0.0]), 0.0, 0.1)
        f0 = fun(x)
        scales, _ = system.scales(1000.0, 150.0)

        def refresh(fun=fun, x=x, f0=f0, system=system, scales=scales):
            ab = fun.banded_jacobian(x, f0, scales)  # the step's compiled Jacobian
            return BandedLU(ab, system.pattern.kl, system.pattern.ku)

        lu = refresh()
        residual = best_of(partial(fun, x))
        jacobian = best_of(refresh)
        solve = best_of(partial(lu.solve, f0))
        print(f"{nodes:11d}{residual:14.1f}{jacobian:14.1f}{solve:11.1f}{residual / nodes:14.2f}")


def coupled_case(duration: float, header: tuple[str, ...]) -> None:
    """The coupled (JSBSim) tow point against the prescribed one, drogue, 31 nodes."""
    print(
        f"coupled (JSBSim learjet35) against prescribed, drogue, {duration:g} s, dt = 0.1 s: "
        "prescribed in the uniform atmosphere, prescribed and coupled in the standard one at "
        "3000 m (each node at its own density, as coupled runs are)"
    )
    print("".join(f"{h:>11}" for h in header) + f"{'us/step/node':>14}")
    uniform = straight_then_turn(31, duration)
    show(uniform)
    standard = Environment.standard(3000.0)
    prescribed = straight_then_turn(31, duration, env=standard)
    show(prescribed)
    coupled = straight_then_turn(31, duration, tow=jsbsim_tow_point(), env=standard)
    show(coupled)
    print(
        f"standard / uniform atmosphere wall time (prescribed): "
        f"{prescribed['wall_s'] / uniform['wall_s']:.2f}"
    )
    # the JSBSim flight alone (no cable force, no cable solve): the co-simulation's own share
    tow = jsbsim_tow_point()
    started = time.perf_counter()
    tow.start(np.zeros(3))
    steps = int(round(duration / 0.1))
    for n in range(1, steps + 1):
        tow.advance(n * 0.1, np.zeros(3))
    flight = time.perf_counter() - started
    print(
        f"coupled / prescribed wall time: {coupled['wall_s'] / prescribed['wall_s']:.2f}; "
        f"JSBSim flight alone {flight:.3f} s ({1e3 * flight / steps:.3f} ms/step), "
        f"cable steps {coupled['iterations'] / prescribed['iterations']:.2f}x the iterations"
    )


def show(r: dict) -> None:
    print(
        f"{r['nodes']:11d}{r['steps']:11d}{r['wall_s']:11.3f}{r['ms_per_step']:11.3f}"
        f"{r['wall_per_sim_s']:11.4f}{r['iterations']:11.2f}{r['jacobians']:11d}"
        f"{1e3 * r['ms_per_step'] / r['nodes']:14.2f}"
    )


if __name__ == "__main__":
    main()
