"""The steady turn of ``towflight steady`` against MoorDyn v2 flown into the same turn and settled.

    pip install -e '.[bench]'
    python benchmarks/steady_turn_vs_moordyn.py            # 40 segments, 150 s settled
    python benchmarks/steady_turn_vs_moordyn.py --segments 80 --settle 200

The case is benchmarks/vs_moordyn.toml (500 m of the paper's cable, a 31 kg drogue with
C_D S = 0.05 m^2, 150 m/s, uniform air 1.22 kg/m^3), turning right at 0.0748 rad/s. MoorDyn
(lumped mass, RK4, the set-up of benchmarks/vs_moordyn.py: its static start, a 70 s spin-up
to 150 m/s in straight flight) enters the turn over a 5 s half-cosine and holds it for
``--settle`` seconds; its state then (averaged over the last 10 s, which also shows how
settled it is) is compared with towflight's steady turn on the paper's 31-node mesh at
dt = 0.1 s, solved directly. Printed: both codes' tensions at both ends, the body's depth
below the aircraft, its orbit radius and its lag angle, and their differences.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import vs_moordyn as case  # noqa: E402  (the shared MoorDyn set-up of this case)


def moordyn_turn(segments: int, settle: float, workdir: Path) -> dict:
    """Fly MoorDyn into the steady turn; the settled tensions and the drogue's geometry."""
    import moordyn

    dtm = 2.5e-3 * 40 / segments
    infile = workdir / f"turn-{segments}.txt"
    infile.write_text(case.moordyn_input(segments, dtm))
    started = time.perf_counter()
    system = moordyn.Create(str(infile))
    origin = np.array([0.0, 0.0, -case.DEPTH])
    moordyn.Init(system, list(origin), [0.0, 0.0, 0.0])
    line = moordyn.GetLine(system, 1)
    drogue = moordyn.GetPoint(system, 2)
    dt = case.COUPLING_DT

    def speed(t: float) -> float:
        ramp = case.SPIN_UP_RAMP
        return case.SPEED * 0.5 * (1.0 - math.cos(math.pi * min(t, ramp) / ramp))

    x, t = 0.0, 0.0
    for _ in range(int(round((case.SPIN_UP_RAMP + case.SPIN_UP_HOLD) / dt))):
        moordyn.Step(system, [x, 0.0, -case.DEPTH], [speed(t), 0.0, 0.0], t, dt)
        x += 0.5 * (speed(t) + speed(t + dt)) * dt
        t += dt
    # the turn: benchmarks/vs_moordyn.py's path (entry at TURN_START), shifted to x
    duration = case.TURN_START + case.TURN_ENTRY + settle
    times = np.arange(int(round(duration / dt)) + 1) * dt
    position, velocity = case.path(times)
    md_position = case.to_moordyn(position) + origin + np.array([x, 0.0, 0.0])
    md_velocity = case.to_moordyn(velocity)
    samples = []
    last = int(round(10.0 / dt))
    for k in range(len(times) - 1):
        moordyn.Step(system, list(md_position[k]), list(md_velocity[k]), t, dt)
        t += dt
        if k + 1 >= len(times) - last:
            aircraft = np.array(md_position[k + 1]) * np.array([1.0, -1.0, -1.0])
            body = np.array(moordyn.GetPointPos(drogue)) * np.array([1.0, -1.0, -1.0])
            psi = case.heading(times[k + 1])
            samples.append(
                (
                    moordyn.GetLineFairTen(line),
                    float(np.linalg.norm(moordyn.GetLineNodeTen(line, 0))),
                    *geometry(aircraft, body, psi),
                )
            )
    moordyn.Close(system)
    s = np.array(samples)
    return {
        "tension_aircraft_end_N": s[:, 0].mean(),
        "tension_body_end_N": s[:, 1].mean(),
        "body_below_aircraft_m": s[:, 2].mean(),
        "body_orbit_radius_m": s[:, 3].mean(),
        "body_lag_angle_rad": s[:, 4].mean(),
        "spread_aircraft_end_N": np.ptp(s[:, 0]),
        "wall_time_s": time.perf_counter() - started,
    }


def geometry(aircraft: np.ndarray, body: np.ndarray, psi: float) -> tuple[float, float, float]:
    """(depth below the aircraft, orbit radius, lag angle) of the body, towflight's frame
    (z down), for a right turn at heading psi: the centre is R to the aircraft's right."""
    radius = case.SPEED / case.TURN_RATE
    centre = aircraft + radius * np.array([-math.sin(psi), math.cos(psi), 0.0])
    a = math.atan2(aircraft[1] - centre[1], aircraft[0] - centre[0])
    b = math.atan2(body[1] - centre[1], body[0] - centre[0])
    lag = (a - b + math.pi) % (2.0 * math.pi) - math.pi
    return body[2] - aircraft[2], float(np.hypot(*(body - centre)[:2])), lag


def towflight_turn() -> dict:
    from towflight import scenario
    from towflight.analysis.steady_tow import steady

    sc = scenario.load(case.CASE, [])
    return steady(sc, case.TURN_RATE).summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=40)
    parser.add_argument("--settle", type=float, default=150.0, help="seconds held in the turn")
    args = parser.parse_args()
    tf = towflight_turn()
    with tempfile.TemporaryDirectory() as work:
        md = moordyn_turn(args.segments, args.settle, Path(work))
    print(
        f"steady right turn at {case.TURN_RATE} rad/s, {case.SPEED} m/s; towflight: 31 nodes, "
        f"solved directly in {tf['solve_time_s']:.3f} s; MoorDyn: {args.segments} segments, "
        f"{args.settle:g} s in the turn ({md['wall_time_s']:.1f} s), last 10 s averaged "
        f"(aircraft-end tension spread {md['spread_aircraft_end_N']:.3g} N)"
    )
    print(f"{'quantity':28s} {'towflight':>12s} {'MoorDyn':>12s} {'difference':>12s}")
    for key in (
        "tension_aircraft_end_N",
        "tension_body_end_N",
        "body_below_aircraft_m",
        "body_orbit_radius_m",
        "body_lag_angle_rad",
    ):
        a, b = tf[key], md[key]
        print(f"{key:28s} {a:12.4f} {b:12.4f} {a - b:+12.4f} ({(a - b) / b:+.2%})")


if __name__ == "__main__":
    main()
