"""What the lag benchmarks share (wind_lag.py, atmosphere_density_lag.py): the run loop with
every step iterated to a fixed point of a field the run freezes per step, and the table of
how far the variants are from it.

The run evaluates the wind and the air density once per step, at a predictor of the nodes'
half-step positions, which keeps the Jacobian banded. ``FixedPointRun`` instead solves the
step, puts the field at the mean of the old and the converged new positions (``settle``),
and solves again until the field changes by less than a tolerance. It is the loop of
``Run._step`` (the tow point, the winch, the mesh's adaptation, the step equations and the
history's advance) without the fallback ladder: a step that does not converge ends it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from towflight import assemble
from towflight.air import prepare_node_density
from towflight.node_wind import prepare_node_wind
from towflight.numerics.broyden import ConvergenceError
from towflight.simulation import Run

#: settle(system, x_old, x_new, tow_old, tow_new, new_element_lengths, dt) puts the field at
#: the mean of the two levels' positions and returns how much it changed
Settle = Callable[..., float]


class FixedPointRun(Run):
    """The run loop with every step iterated until the field ``settle`` sets is that of the
    step's own solution."""

    def run_fixed_point(self, settle: Settle, tolerance: float) -> tuple[list, list[int]]:
        """(the records, the passes each step took)."""
        sim = self.sim
        x, tow = self._start()
        self._record(x, tow, self.winch, 0)
        self.tension_scale = float(np.max(self.system.split(x)[1][0]))
        self.speed = max(float(np.linalg.norm(tow.velocity)), 1.0)
        solver = self._new_solver()
        passes: list[int] = []
        x_previous = None
        for n in range(1, int(round(sim.duration / sim.dt)) + 1):
            t_new = round(n * sim.dt, 10)
            force = self.system.tension_on_aircraft(x)
            tow_new = sim.tow_point.advance(t_new, force)
            winch = sim.winch.advance(t_new, float(np.linalg.norm(force)), sim.dt)
            new_length = self.initial_length + winch.paid_out
            x, remeshed = self._adapt_mesh(x, new_length, t_new)
            if remeshed:
                solver = self._new_solver()
                x_previous = None
            system = self.system
            prepare_node_density(system, x, tow.position, sim.dt)
            prepare_node_wind(system, x, tow.position, tow.time, sim.dt)
            guess = x if x_previous is None else 2.0 * x - x_previous
            ds_new = np.diff(np.concatenate([system.arc_length[:-1], [new_length]]))
            count = 0
            for _ in range(29):
                count += 1
                residual = system.step_equations(
                    x, tow_new.velocity, winch.payout_speed, sim.dt, new_length
                )
                try:
                    x_new, _ = solver.solve(residual, guess)
                except ConvergenceError as exc:
                    raise SystemExit(f"fixed point: step {n} did not converge: {exc}") from exc
                change = settle(system, x, x_new, tow, tow_new, ds_new, sim.dt)
                guess = x_new
                if change < tolerance:
                    break
            passes.append(count)
            system.accept(x, x_new, sim.dt, new_length)
            x_previous, x, tow = x, x_new, tow_new
            self._record(x, tow_new, winch, 0)
        return self.records, passes


def series(records: list) -> dict[str, np.ndarray]:
    return {
        "time": np.array([r.time for r in records]),
        "aircraft": np.array([r.tension[-1] for r in records]),
        "body": np.array([r.tension[0] for r in records]),
        "depth": np.array([r.body_position[2] for r in records]),
    }


def largest_difference(a: dict, b: dict, key: str) -> float:
    """Largest difference on a's time levels (b interpolated, for a finer dt)."""
    return float(np.max(np.abs(a[key] - np.interp(a["time"], b["time"], b[key]))))


def run_variants(variants: dict[str, Any]) -> dict[str, dict[str, np.ndarray]]:
    """Each validated scenario run as towflight runs it, by label, its wall time printed."""
    runs = {}
    for label, sc in variants.items():
        started = time.perf_counter()
        outcome = Run(assemble.simulation(sc)).run()
        assert outcome.status == "completed", outcome.message
        runs[label] = series(outcome.records)
        print(f"{label}: {time.perf_counter() - started:.1f} s wall")
    return runs


def run_fixed_point(sc: dict[str, Any], settle: Settle, tolerance: float) -> dict:
    """The fixed-point run of a validated scenario, its wall time and passes printed."""
    started = time.perf_counter()
    records, passes = FixedPointRun(assemble.simulation(sc)).run_fixed_point(settle, tolerance)
    print(
        f"fixed point: {time.perf_counter() - started:.1f} s wall, passes per step: "
        f"median {np.median(passes):.0f}, max {max(passes)}"
    )
    return series(records)


def print_differences(reference: dict, runs: dict[str, dict]) -> None:
    """The table of each run's largest differences from the fixed point, and the predictor's
    own time error (against the run labelled "predictor, dt/2")."""
    print("largest difference from the fixed point    aircraft end N   body end N   body depth m")
    for label, run in runs.items():
        print(
            f"  {label:40s} {largest_difference(reference, run, 'aircraft'):12.4f}"
            f" {largest_difference(reference, run, 'body'):12.4f}"
            f" {largest_difference(reference, run, 'depth'):12.4f}"
        )
    print(
        "predictor against predictor at dt/2 (the scheme's own time error): "
        f"{largest_difference(runs['predictor'], runs['predictor, dt/2'], 'aircraft'):.4f} N"
    )
