"""What the wind field costs per evaluation: 31 and 1000 points (a cable's nodes, the body
and the aircraft), for each component and for the whole field of a turbulent scenario.

    python benchmarks/weather_field.py [--modes 510] [--repeats 200]

A step evaluates the field once at every node (the loop's predictor positions), so the
figure per call is the figure per step. The points are a 500 m cable hanging 40 degrees below
and behind an aircraft at 3000 m flying at 150 m/s, at t = 300 s (positions 45 km out, as in a
long run: the cosines' arguments are large there). The variants are interleaved call by call
and the median is printed, as the machine is shared; ``uptime`` is printed for the load.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from towflight.weather import (
    FrozenTurbulence,
    SpatialGust,
    SteadyWind,
    WindProfile,
    build_wind_field,
    from_mapping,
)


def cable_points(count: int, t: float) -> np.ndarray:
    """``count`` points down a straight 500 m cable at 40 degrees below and behind the
    aircraft, which is at (150 t, 0, 0)."""
    s = np.linspace(0.0, 500.0, count)
    depression = np.radians(40.0)
    return np.column_stack(
        [150.0 * t - s * np.cos(depression), np.zeros(count), s * np.sin(depression)]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, default=510, help="Fourier modes per scale")
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()

    environment = {
        "wind_profile": {"altitude_m": [0.0, 6000.0], "wind_m_s": [[0, 0, 0], [12, -6, 0]]},
        "gust": [{"amplitude_m_s": 5.0, "start_m": 45_000.0, "length_m": 120.0}],
        "turbulence": {"model": "von_karman", "intensity": "moderate", "seed": 1,
                       "modes": args.modes},
    }  # fmt: skip
    variants = {
        "steady": SteadyWind((5.0, 0.0, 0.0)),
        "profile": WindProfile((0.0, 6000.0), ((0, 0, 0), (12, -6, 0)), 3000.0),
        "1-cos gust": SpatialGust(5.0, (0.0, 0.0, -1.0), 120.0, 45_000.0),
        "dryden": FrozenTurbulence(
            "dryden", (533.4,) * 3, 1, sigma_m_s=(2.9,) * 3, n_modes=args.modes
        ),
        "von karman": FrozenTurbulence(
            "von_karman", (762.0,) * 3, 1, sigma_m_s=(2.9,) * 3, n_modes=args.modes
        ),
        "whole field": build_wind_field(from_mapping(environment), origin_altitude_m=3000.0),
    }
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}"
          f" (1, 5, 15 min) on {os.cpu_count()} cores; {args.modes} modes per scale")  # fmt: skip
    print(
        f"{'component':<12} {'31 points, us':>14} {'1000 points, us':>16} {'ns per point-mode':>18}"
    )
    for count in (31, 1000):
        points = cable_points(count, 300.0)
        for field in variants.values():
            field.velocity(points, 300.0)  # warm up
    times = {(name, n): [] for name in variants for n in (31, 1000)}
    for r in range(args.repeats):
        for n in (31, 1000):
            points = cable_points(n, 300.0 + 0.05 * r)
            for name, field in variants.items():
                start = time.perf_counter()
                field.velocity(points, 300.0 + 0.05 * r)
                times[(name, n)].append(time.perf_counter() - start)
    for name in variants:
        small = np.median(times[(name, 31)]) * 1e6
        large = np.median(times[(name, 1000)]) * 1e6
        per = ""
        if name in ("dryden", "von karman"):
            per = f"{large * 1e3 / (1000 * args.modes):.1f}"
        print(f"{name:<12} {small:>14.0f} {large:>16.0f} {per:>18}")


if __name__ == "__main__":
    main()
