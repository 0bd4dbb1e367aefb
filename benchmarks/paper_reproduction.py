"""Run the paper's three manoeuvres and measure every behaviour the paper describes.

    python benchmarks/paper_reproduction.py [--out runs/paper] [--figures docs/images/paper]

Prints the numbers quoted in docs/paper-reproduction.md and writes the figures there. The
measures (ripple, circle fit, settling, swing and oscillation periods) are
towflight/analysis/metrics/'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.analysis.metrics import (
    circle_fit,
    dominant_period,
    settle_time,
    swing_period,
    tension_ripple,
)
from towflight.results import load_timeseries
from towflight.runner import run_scenario
from towflight.viz.plots import write_figures

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {
    1: ROOT / "scenarios" / "paper-1-circle-payout.toml",
    2: ROOT / "scenarios" / "paper-2-climbing-circle-payout.toml",
    3: ROOT / "scenarios" / "paper-3-climbing-semicircle-retrieval.toml",
}


def at(ts: dict, column: str, time: float) -> float:
    return float(np.interp(time, ts["time_s"], ts[column]))


def ripple(ts: dict, column: str, start: float) -> float:
    """The comparison's ripple: RMS over 10 s of the signal minus its centred 5 s average."""
    return tension_ripple(ts["time_s"], ts[column], start)[0]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "paper")
    parser.add_argument("--figures", type=Path, default=ROOT / "docs" / "images" / "paper")
    args = parser.parse_args()
    runs = {}
    for number, path in SCENARIOS.items():
        sc = scenario_io.load(path)
        out = args.out / path.stem
        outcome = run_scenario(assemble.simulation(sc), sc, out)
        print(
            f"manoeuvre {number}: {outcome.status}, {outcome.steps} steps, {outcome.wall_time:.2f} s wall"
        )
        write_figures(out, args.figures / f"manoeuvre-{number}")
        runs[number] = load_timeseries(out)

    L, B = "tension_aircraft_end_N", "tension_body_end_N"
    m1, m2, m3 = runs[1], runs[2], runs[3]
    print("\n## manoeuvre 1")
    print(
        f"initial tensions: aircraft {at(m1, L, 0):.0f} N, body {at(m1, B, 0):.0f} N, ratio {at(m1, L, 0) / at(m1, B, 0):.3f}"
    )
    early = (m1["time_s"] >= 10) & (m1["time_s"] <= 25)
    print(
        f"payout start (10-25 s): aircraft min {m1[L][early].min():.0f} N, body min {m1[B][early].min():.0f} N"
    )
    for t in (30, 60, 90):
        print(
            f"  t = {t} s: aircraft {at(m1, L, t):.0f} N, body {at(m1, B, t):.0f} N, length {at(m1, 'cable_length_m', t):.0f} m"
        )
    for t in (10.0, 94.0):
        print(
            f"ripple after {t:g} s: aircraft {ripple(m1, L, t):.2f} N, body {ripple(m1, B, t):.2f} N"
        )
    rate_105 = np.gradient(m1[L], m1["time_s"])[np.searchsorted(m1["time_s"], 105.0)]
    rate_118 = np.gradient(m1[L], m1["time_s"])[np.searchsorted(m1["time_s"], 118.0)]
    print(f"aircraft-end tension rate at 105 s {rate_105:.1f} N/s, at 118 s {rate_118:.1f} N/s")
    print(
        f"settling after payout stops (within 0.5 %): aircraft {settle_time(m1['time_s'], m1[L], 120):.1f} s, body {settle_time(m1['time_s'], m1[B], 120):.1f} s"
    )
    print(
        f"final: length {m1['cable_length_m'][-1]:.3f} m, nodes {int(m1['node_count'][0])} -> {int(m1['node_count'][-1])}, aircraft {m1[L][-1]:.0f} N, body {m1[B][-1]:.0f} N"
    )
    turn = (m1["time_s"] > 15) & (m1["time_s"] < 90)
    cx, cy, radius = circle_fit(m1["aircraft_x_m"][turn], m1["aircraft_y_m"][turn])
    body_radius = np.hypot(m1["body_x_m"] - cx, m1["body_y_m"] - cy)
    print(f"aircraft circle radius {radius:.1f} m")
    for t in (20, 30, 40, 50, 60, 70, 80, 90):
        k = np.searchsorted(m1["time_s"], t)
        print(
            f"  t = {t} s: body {body_radius[k]:.1f} m from the centre (cable {m1['cable_length_m'][k]:.0f} m)"
        )

    print("module drag sweep (manoeuvre 1, body.drag_coefficient):")
    for cd in (1.3, 2.6, 5.19, 10.4):
        sc = scenario_io.load(SCENARIOS[1], [f"body.drag_coefficient={cd}"])
        out = args.out / f"drag-{cd}"
        run_scenario(assemble.simulation(sc), sc, out)
        ts = load_timeseries(out)
        r = np.hypot(ts["body_x_m"] - cx, ts["body_y_m"] - cy)
        picks = [np.searchsorted(ts["time_s"], t) for t in (30, 60, 90)]
        print(
            f"  C_D1 {cd}: T(L)/T(0) {ts[L][0] / ts[B][0]:.2f}; body radius "
            + " / ".join(f"{r[k]:.0f}" for k in picks)
            + " m; module-end tension "
            + " / ".join(f"{ts[B][k]:.0f}" for k in picks)
            + " N"
        )

    print("\n## manoeuvre 2 against 1")
    for column in (L, B):
        diff = np.abs(m2[column] - m1[column]) / m1[column]
        print(f"{column}: largest relative difference {diff.max():.4f}, mean {diff.mean():.4f}")
    print(f"final altitude gain {-m2['aircraft_z_m'][-1]:.0f} m")

    print("\n## manoeuvre 3")
    print(f"initial: aircraft {at(m3, L, 0):.0f} N, body {at(m3, B, 0):.0f} N")
    rise = (m3["time_s"] >= 10) & (m3["time_s"] <= 20)
    print(
        f"rise 10-20 s: aircraft peak {m3[L][rise].max():.0f} N, body peak {m3[B][rise].max():.0f} N"
    )
    print(
        f"steady retrieval 20-30 s: aircraft {at(m3, L, 20):.0f} -> {at(m3, L, 30):.0f} N, body {at(m3, B, 20):.0f} -> {at(m3, B, 30):.0f} N"
    )
    print(
        f"retrieval stop, 40-52 s: aircraft {at(m3, L, 41):.0f} / {at(m3, L, 51):.0f} N, body {at(m3, B, 41):.0f} / {at(m3, B, 51):.0f} N"
    )
    print(
        f"ripple after 52 s: aircraft {ripple(m3, L, 52.0):.2f} N, body {ripple(m3, B, 52.0):.2f} N; after 10 s: aircraft {ripple(m3, L, 10.0):.2f} N"
    )
    print(
        f"final: aircraft {m3[L][-1]:.0f} N, body {m3[B][-1]:.0f} N, length {m3['cable_length_m'][-1]:.3f} m, nodes {int(m3['node_count'][-1])}"
    )
    print(
        f"swing period of the body after 52 s: {swing_period(m3, 53.0):.1f} s; tension oscillation period: {dominant_period(m3['time_s'], m3[L], 52.0, 15.0):.2f} s"
    )


if __name__ == "__main__":
    main()
