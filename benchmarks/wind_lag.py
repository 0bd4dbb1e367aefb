"""What freezing the wind per step costs: the half-step predictor against a fixed point on
converged positions, and against a halved dt (the scheme's own time error).

    python benchmarks/wind_lag.py [--case gust|turbulence] [--duration 20]

With a wind field each cell sees the wind at its own place, but the node positions are a
running sum from the aircraft end: a wind evaluated at the new positions would fill the
banded Jacobian. The run evaluates it once per step at a predictor of the nodes' half-step
positions (``towflight.node_wind``). The reference here iterates each step to a fixed point
instead: solve, put the wind at the mean of the old and the converged new positions, solve
again, until the wind changes by less than 1e-10 m/s. Cases (straight tow, 500 m drogue,
150 m/s): ``gust``, a spatial 1 - cosine up-gust of 5 m/s and 150 m (1 s at 150 m/s) met by
the aircraft at t = 5 s; ``turbulence``, severe von Karman turbulence (seed 1). Prints the
largest differences of the aircraft-end and body-end tensions and of the body's depth.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.node_wind import prepare_node_wind, set_node_wind_between
from towflight.numerics.broyden import ConvergenceError
from towflight.simulation import Run

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "straight-tow.toml"
CASES = {
    "gust": [
        "environment.gust=[{amplitude_m_s = 5.0, start_m = 750.0, length_m = 150.0}]",
    ],
    "turbulence": [
        "environment.turbulence.model=von_karman",
        "environment.turbulence.intensity=severe",
        "environment.turbulence.seed=1",
    ],
}


class FixedPointRun(Run):
    """The run loop with every step iterated until the wind is that of its own solution
    (prescribed tow point, no payout; ``Run.run`` without its failure handling)."""

    def run_fixed_point(self) -> tuple[list, list[int]]:
        sim = self.sim
        x, tow = self._start()
        self._record(x, tow, 0)
        self.tension_scale = float(np.max(self.system.split(x)[1][0]))
        self.speed = max(float(np.linalg.norm(tow.velocity)), 1.0)
        solver = self._new_solver()
        passes: list[int] = []
        x_previous = None
        system = self.system
        for n in range(1, int(round(sim.duration / sim.dt)) + 1):
            t_new = round(n * sim.dt, 10)
            tow_new = sim.tow_point.advance(t_new, system.tension_on_aircraft(x))
            prepare_node_wind(system, x, tow.position, tow.time, sim.dt)
            guess = x if x_previous is None else 2.0 * x - x_previous
            count = 0
            for _ in range(29):
                count += 1
                residual = system.step_equations(x, tow_new.velocity, 0.0, sim.dt)
                try:
                    x_new, _ = solver.solve(residual, guess)
                except ConvergenceError as exc:
                    raise SystemExit(f"fixed point: step {n} did not converge: {exc}") from exc
                change = set_node_wind_between(
                    system, x, x_new, tow.position, tow_new.position, tow.time, sim.dt
                )
                guess = x_new
                if change < 1e-10:
                    break
            passes.append(count)
            system.accept(x, x_new, sim.dt)
            x_previous, x, tow = x, x_new, tow_new
            self._record(x, tow_new, 0)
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
    parser.add_argument("--case", default="gust", choices=tuple(CASES))
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    base = [f"duration_s={args.duration}", *CASES[args.case]]
    runs: dict[str, dict] = {}
    for label, extra in {"predictor": [], "predictor, dt/2": ["dt_s=0.05"]}.items():
        sc = scenario_io.load(SCENARIO, base + extra)
        started = time.perf_counter()
        outcome = Run(assemble.simulation(sc)).run()
        assert outcome.status == "completed", outcome.message
        runs[label] = series(outcome.records)
        print(f"{label}: {time.perf_counter() - started:.1f} s wall")
    sc = scenario_io.load(SCENARIO, base)
    started = time.perf_counter()
    records, passes = FixedPointRun(assemble.simulation(sc)).run_fixed_point()
    runs["fixed point"] = series(records)
    print(
        f"fixed point: {time.perf_counter() - started:.1f} s wall, passes per step: "
        f"median {np.median(passes):.0f}, max {max(passes)}"
    )
    reference = runs["fixed point"]
    swing = float(np.ptp(reference["aircraft"]))
    print(f"\n{args.case}: aircraft-end tension swing (fixed point) {swing:.1f} N")
    print("largest difference from the fixed point    aircraft end N   body end N   body depth m")
    for label in ("predictor", "predictor, dt/2"):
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
