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
from pathlib import Path

import numpy as np
from fixed_point_lag import print_differences, run_fixed_point, run_variants  # beside this file

from towflight import scenario as scenario_io
from towflight.node_wind import set_node_wind_between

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


def settle_wind(system, x, x_new, tow, tow_new, ds_new, dt) -> float:
    """The wind at the mean of the two levels' positions; its change, m/s."""
    return set_node_wind_between(system, x, x_new, tow.position, tow_new.position, tow.time, dt)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="gust", choices=tuple(CASES))
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    base = [f"duration_s={args.duration}", *CASES[args.case]]
    runs = run_variants(
        {
            label: scenario_io.load(SCENARIO, base + extra)
            for label, extra in {"predictor": [], "predictor, dt/2": ["dt_s=0.05"]}.items()
        }
    )
    reference = run_fixed_point(scenario_io.load(SCENARIO, base), settle_wind, 1e-10)
    swing = float(np.ptp(reference["aircraft"]))
    print(f"\n{args.case}: aircraft-end tension swing (fixed point) {swing:.1f} N")
    print_differences(reference, runs)


if __name__ == "__main__":
    main()
