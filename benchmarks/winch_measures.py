"""Issue 15's winch measures (docs/winch.md, "Measures"): one command, figures printed.

    python benchmarks/winch_measures.py            # all (several minutes on a loaded machine)
    python benchmarks/winch_measures.py step       # only the payout-command step

step: scenarios/winch-step-payout.toml with the schedule and the motor winch: how each run
ends, the length, the aircraft-end tension's range. ripple: manoeuvre 1's first 30 s with both
(peak-to-peak of the tension minus its 2 s running mean after the ramps' corners). tension:
scenarios/winch-constant-tension.toml at 150 m/s and started at 165 m/s: length, tension and
u_c every 15 s, and when the speed limit is first reached.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.simulation import simulate

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _run(name: str, overrides: list[str]):
    sc = scenario_io.load(SCENARIOS / f"{name}.toml", overrides)
    outcome = simulate(assemble.simulation(sc))
    return outcome, outcome.records


def step() -> None:
    for model in ("schedule", "motor"):
        outcome, records = _run("winch-step-payout", [f"winch.model={model}"])
        tension = np.array([r.tension[-1] for r in records])
        print(
            f"step, {model}: {outcome.status} at t = {outcome.simulated_time:g} s "
            f"{outcome.message[:90]}; length {records[-1].cable_length:.2f} m; aircraft-end "
            f"tension {tension.min():.0f}-{tension.max():.0f} N, last {tension[-1]:.0f} N"
        )


def ripple() -> None:
    for model in ("schedule", "motor"):
        _, records = _run("paper-1-circle-payout", [f"winch.model={model}", "duration_s=30"])
        t = np.array([r.time for r in records])
        tension = np.array([r.tension[-1] for r in records])
        fast = tension - np.convolve(tension, np.ones(21) / 21, mode="same")
        spans = [np.ptp(fast[(t >= a) & (t < a + 5.0)]) for a in (10.0, 20.0)]
        print(
            f"manoeuvre 1, {model}: ripple {spans[0]:.1f} N after 10 s, {spans[1]:.1f} N after 20 s"
        )


def tension() -> None:
    for label, overrides in (("150 -> 165 m/s", []), ("165 m/s", ["tow.speed_m_s=165.0"])):
        outcome, records = _run("winch-constant-tension", overrides)
        print(f"constant tension 1300 N, {label}: {outcome.status} at {outcome.simulated_time:g} s")
        for r in records[::150]:
            print(
                f"  t = {r.time:5.1f} s  T = {r.tension[-1]:6.0f} N  L = {r.cable_length:6.1f} m  "
                f"u_c = {r.payout_speed:6.2f} m/s"
            )
        limited = [r.time for r in records if r.aircraft_outputs["winch_speed_limited"]]
        print(
            f"  speed limit first reached at t = {limited[0]:g} s"
            if limited
            else "  speed limit not reached"
        )


if __name__ == "__main__":
    chosen = sys.argv[1:] or ["step", "ripple", "tension"]
    for name in chosen:
        {"step": step, "ripple": ripple, "tension": tension}[name]()
