"""Issue 15's winch measures (docs/winch.md, "Measures"): one command, figures printed.

    python benchmarks/winch_measures.py            # all (a few minutes on a loaded machine)
    python benchmarks/winch_measures.py step       # only the payout-command step

step: scenarios/winch-step-payout.toml with the schedule and the motor winch: how each run
ends, the length, the aircraft-end tension's range. ripple: manoeuvre 1's first 30 s with the
schedule and the motor winch without and with a jerk limit (peak-to-peak of the tension minus
its 2 s running mean over 10-15 s and 20-25 s, after the ramps' corners). tension: the
constant-tension winch with the tension loop at 1 and 3 rad/s: holding 1300 N at 150 m/s,
holding the rest tension 1192 N through the speed-up to 165 m/s (t = 60-70 s), and through
the level turn (scenarios/winch-constant-tension-turn.toml): the aircraft-end tension (5 s
means and range), length and u_c every 10 s, and when the speed limit is first reached.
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
    for model, jerk in (
        ("schedule", 0.0),
        ("motor", 0.0),
        ("motor", 2.0),
        ("motor", 1.0),
        ("motor", 0.5),
    ):
        overrides = [f"winch.model={model}", f"winch.max_jerk_m_s3={jerk}", "duration_s=30"]
        _, records = _run("paper-1-circle-payout", overrides)
        t = np.array([r.time for r in records])
        tension = np.array([r.tension[-1] for r in records])
        fast = tension - np.convolve(tension, np.ones(21) / 21, mode="same")
        spans = [np.ptp(fast[(t >= a) & (t < a + 5.0)]) for a in (10.0, 20.0)]
        label = model + (f", max_jerk {jerk:g} m/s^3" if jerk else "")
        print(
            f"manoeuvre 1, {label}: ripple {spans[0]:.1f} N after 10 s, {spans[1]:.1f} N after 20 s"
        )


TENSION_CASES = (
    ("1300 N at 150 m/s", "winch-constant-tension", ["duration_s=70"]),
    (
        "1192 N, 150 -> 165 m/s at 60-70 s",
        "winch-constant-tension",
        ["winch.tension_setpoint_N=1192"],
    ),
    ("1192 N, level turn entered at 10-15 s", "winch-constant-tension-turn", []),
)


def tension() -> None:
    for label, name, overrides in TENSION_CASES:
        for frequency in (1.0, 3.0):
            loop = [f"winch.tension_loop_frequency_rad_s={frequency}"]
            outcome, records = _run(name, overrides + loop)
            print(
                f"constant tension {label}, tension loop {frequency:g} rad/s: {outcome.status} at "
                f"{outcome.simulated_time:g} s {outcome.message[:60]}"
            )
            t = np.array([r.time for r in records])
            tension = np.array([r.tension[-1] for r in records])
            for start in range(0, int(t[-1]), 10):
                window = (t >= start) & (t < start + 5.0)
                r = records[int(np.nonzero(window)[0][-1])]
                print(
                    f"  {start:3d}-{start + 5:3d} s: T {tension[window].mean():6.0f} N "
                    f"({tension[window].min():5.0f}-{tension[window].max():5.0f})  "
                    f"L {r.cable_length:6.1f} m  u_c {r.payout_speed:6.2f} m/s"
                )
            limited = [r for r in records if r.aircraft_outputs["winch_speed_limited"]]
            print(
                f"  speed limit first reached at t = {limited[0].time:g} s, L = "
                f"{limited[0].cable_length:.1f} m"
                if limited
                else "  speed limit not reached"
            )


if __name__ == "__main__":
    chosen = sys.argv[1:] or ["step", "ripple", "tension"]
    for name in chosen:
        {"step": step, "ripple": ripple, "tension": tension}[name]()
