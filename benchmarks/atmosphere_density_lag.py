"""What freezing the air density per step costs: the half-step predictor against a fixed
point on converged positions, a halved dt, and the uniform atmosphere.

    python benchmarks/atmosphere_density_lag.py [--scenario scenarios/paper-2-...toml]

In the standard atmosphere each node feels the density at its own depth. The run evaluates it
once per step at a predictor of the nodes' half-step depth (``towflight.air``), which keeps
the Jacobian banded. The reference here iterates each step to a fixed point instead: solve,
put the density at the mean of the old and the converged new depths, solve again, until the
density changes by less than 1e-12. Prints the largest differences of the aircraft-end and
body-end tensions and of the body's depth between the variants (manoeuvre 2 by default: it
climbs 700 m, about 7 % in density).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.air import prepare_node_density, set_node_density_between
from towflight.environment import Environment
from towflight.numerics.broyden import ConvergenceError
from towflight.simulation import Run

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "paper-2-climbing-circle-payout.toml"


class FixedPointRun(Run):
    """The run loop with every step iterated until the density is that of its own solution
    (prescribed tow point; the loop is ``Run.run`` without its failure handling)."""

    def run_fixed_point(self) -> tuple[list, list[int]]:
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
                change = set_node_density_between(
                    system, x, x_new, tow.position, tow_new.position, ds_new
                )
                guess = x_new
                if change < 1e-12:
                    break
            passes.append(count)
            system.set_length(new_length)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(DEFAULT))
    args = parser.parse_args()
    runs: dict[str, dict] = {}
    settings = {
        "predictor": ["environment.atmosphere=isa"],
        "predictor, dt/2": ["environment.atmosphere=isa", "dt_s=0.05"],
        "uniform at the start altitude": [
            "environment.atmosphere=uniform",
            f"environment.air_density_kg_m3={Environment.standard(3000.0).air_density}",
        ],
    }
    for label, overrides in settings.items():
        sc = scenario_io.load(args.scenario, overrides)
        started = time.perf_counter()
        outcome = Run(assemble.simulation(sc)).run()
        assert outcome.status == "completed", outcome.message
        runs[label] = series(outcome.records)
        print(f"{label}: {time.perf_counter() - started:.1f} s wall")
    sc = scenario_io.load(args.scenario, ["environment.atmosphere=isa"])
    started = time.perf_counter()
    records, passes = FixedPointRun(assemble.simulation(sc)).run_fixed_point()
    runs["fixed point"] = series(records)
    print(
        f"fixed point: {time.perf_counter() - started:.1f} s wall, passes per step: "
        f"median {np.median(passes):.0f}, max {max(passes)}"
    )
    reference = runs["fixed point"]
    peak = float(np.max(reference["aircraft"]))
    print(f"\npeak aircraft-end tension (fixed point): {peak:.1f} N")
    print("largest difference from the fixed point    aircraft end N   body end N   body depth m")
    for label in ("predictor", "predictor, dt/2", "uniform at the start altitude"):
        print(
            f"  {label:40s} {largest_difference(reference, runs[label], 'aircraft'):12.4f}"
            f" {largest_difference(reference, runs[label], 'body'):12.4f}"
            f" {largest_difference(reference, runs[label], 'depth'):12.4f}"
        )
    print(
        "predictor against predictor at dt/2 (the scheme's own time error): "
        f"{largest_difference(runs['predictor'], runs['predictor, dt/2'], 'aircraft'):.4f} N"
    )


if __name__ == "__main__":
    main()
