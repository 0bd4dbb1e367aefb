"""Issue 10's measures: ringing after a speed step with and without damping, by scheme.

    python benchmarks/fidelity.py

The 500 m drogue tow (the paper's steel cable, 31 nodes, dt = 0.1 s) at 150 m/s, a 2 m/s
speed step at t = 10 s: the fast ripple of the aircraft-end tension (minus its 1 s centred
mean, rms) over 10.5-15 s and 15-20 s, for Kelvin-Voigt damping c = 0 and 4500 N s and the
box and generalised-alpha schemes, with the wall time per step. Convergence orders and the
payout conservation check are tests (tests/scenario/test_fidelity.py, printed by pytest).
"""

from __future__ import annotations

import time

import numpy as np

from towflight.analysis.metrics import tension_ripple
from towflight.body.drogue import Drogue
from towflight.cable.damping import damping_ratio
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath


def speed_step(damping: float, levels: TimeLevels) -> tuple[float, float, float, float]:
    env = Environment()
    still = Schedule.constant(0.0)
    tow = PrescribedPath(Schedule((10.0, 10.0), (150.0, 152.0)), still, still)
    sim = Simulation(
        CableProperties(axial_damping=damping),
        graded_arc_lengths(500.0, 31, 1.15),
        Drogue(31.0, 0.05, env),
        tow,
        env,
        0.1,
        21.0,
        levels=levels,
    )
    started = time.perf_counter()
    outcome = simulate(sim)
    wall = time.perf_counter() - started
    if outcome.status != "completed":
        raise SystemExit(outcome.message)
    t = np.array([r.time for r in outcome.records])
    tension = np.array([r.tension[-1] for r in outcome.records])
    early = tension_ripple(t, tension, 10.5, 4.5, 1.0)[0]
    late = tension_ripple(t, tension, 15.0, 5.0, 1.0)[0]
    return early, late, 1e3 * wall / outcome.steps, outcome.iterations_mean


def main() -> None:
    cable = CableProperties(axial_damping=4500.0)
    print(
        "c = 4500 N s: damping ratio on the first axial mode (1.0 Hz with the drogue) "
        f"{damping_ratio(cable, 2 * np.pi * 1.0):.3f}; on the cable's own quarter-wave mode "
        f"({cable.axial_wave_speed() / 2000:.2f} Hz) "
        f"{damping_ratio(cable, np.pi * cable.axial_wave_speed() / 1000):.3f}"
    )
    print(
        f"{'scheme':>24}{'c N s':>8}{'10.5-15 s N':>13}{'15-20 s N':>11}{'ms/step':>9}{'iter':>6}"
    )
    for name, levels in (
        ("box", TimeLevels.centred()),
        ("generalized_alpha 0.5", TimeLevels.generalized_alpha(0.5)),
    ):
        for damping in (0.0, 4500.0):
            early, late, ms, iterations = speed_step(damping, levels)
            print(f"{name:>24}{damping:8g}{early:13.2f}{late:11.2f}{ms:9.2f}{iterations:6.2f}")


if __name__ == "__main__":
    main()
