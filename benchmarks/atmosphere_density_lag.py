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
from pathlib import Path

import numpy as np
from fixed_point_lag import print_differences, run_fixed_point, run_variants  # beside this file

from towflight import scenario as scenario_io
from towflight.air import set_node_density_between
from towflight.environment import Environment

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "paper-2-climbing-circle-payout.toml"


def settle_density(system, x, x_new, tow, tow_new, ds_new, dt) -> float:
    """The density at the mean of the two levels' depths; its relative change."""
    return set_node_density_between(system, x, x_new, tow.position, tow_new.position, ds_new)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(DEFAULT))
    args = parser.parse_args()
    settings = {
        "predictor": ["environment.atmosphere=isa"],
        "predictor, dt/2": ["environment.atmosphere=isa", "dt_s=0.05"],
        "uniform at the start altitude": [
            "environment.atmosphere=uniform",
            f"environment.air_density_kg_m3={Environment.standard(3000.0).air_density}",
        ],
    }
    runs = run_variants(
        {label: scenario_io.load(args.scenario, overrides) for label, overrides in settings.items()}
    )
    sc = scenario_io.load(args.scenario, ["environment.atmosphere=isa"])
    reference = run_fixed_point(sc, settle_density, 1e-12)
    peak = float(np.max(reference["aircraft"]))
    print(f"\npeak aircraft-end tension (fixed point): {peak:.1f} N")
    print_differences(reference, runs)


if __name__ == "__main__":
    main()
