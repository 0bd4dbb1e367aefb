"""Issue 15's winch measures (docs/winch.md, "Measures"): one command, figures printed.

    python benchmarks/winch_measures.py            # all (a few minutes on a loaded machine)
    python benchmarks/winch_measures.py step       # only the payout-command step

step: scenarios/winch-step-payout.toml with the schedule and the motor winch: how each run
ends, the length, the aircraft-end tension's range. ripple: manoeuvre 1's first 30 s with the
schedule and the motor winch without and with a jerk limit (peak-to-peak of the tension minus
its 2 s running mean over 10-15 s and 20-25 s, after the ramps' corners). tension: the
constant-tension winch (the defaults; `tension:winch.key=value` overrides): holding 1300 N at
150 m/s, holding the rest tension 1192 N through the speed-up to 165 m/s (t = 60-70 s), and
through the level turn (scenarios/winch-constant-tension-turn.toml): the aircraft-end tension
(10 s windows: mean, range, the fast oscillation's peak to peak), length and u_c; when the 1 s
mean first comes within 2 % of the set-point, when the speed limit is reached, and a perfect
controller's hold time from the formula.
"""

from __future__ import annotations

import math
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


#: (label, scenario, overrides, t_0 the time the case starts from, the steady tension T_s of
#: 500 m and its slope a = dT_s/dL at that flight condition (`towflight steady`, docs/winch.md),
#: b the cable's damping of payout speed)
TENSION_CASES = (
    ("1300 N at 150 m/s", "winch-constant-tension", ["duration_s=40"], 0.0, 1192.0, 0.89, 15.0),
    (
        "1192 N, 150 -> 165 m/s at 60-70 s",
        "winch-constant-tension",
        ["winch.tension_setpoint_N=1192", "duration_s=90"],
        70.0,
        1414.0,
        1.07,
        16.0,
    ),
    (
        "1192 N, level turn entered at 10-15 s",
        "winch-constant-tension-turn",
        [],
        15.0,
        1339.0,
        0.93,
        15.0,
    ),
)


def hold_time(gap: float, slope: float, damper: float, max_speed: float) -> float:
    """A perfect controller's hold time from a gap T_s(L_0) - T_set: u_c = gap/b grows at
    lambda = a/b until |u_c| = u_max, t = ln(u_max b / |gap|) / lambda (docs/winch.md)."""
    return math.log(max_speed * damper / abs(gap)) / (slope / damper)


def tension(overrides: list[str] | None = None) -> None:
    """Each case: how fast the 1 s mean tension comes within 2 % of the set-point, how long
    it stays there before the speed limit (against the formula), and the fast oscillation
    (the tension minus its 1 s mean, peak to peak) every 10 s."""
    for label, name, case, start, steady, slope, damper in TENSION_CASES:
        outcome, records = _run(name, case + (overrides or []))
        sc = scenario_io.load(SCENARIOS / f"{name}.toml", case + (overrides or []))
        setpoint, max_speed = sc["winch"]["tension_setpoint_N"], sc["winch"]["max_speed_m_s"]
        print(
            f"constant tension {label}: {outcome.status} at {outcome.simulated_time:g} s "
            f"{outcome.message[:60]}"
        )
        t = np.array([r.time for r in records])
        tension = np.array([r.tension[-1] for r in records])
        mean = np.convolve(tension, np.ones(11) / 11, mode="same")
        fast = tension - mean
        limited = np.array([bool(r.aircraft_outputs["winch_speed_limited"]) for r in records])
        for a in range(0, int(t[-1]), 10):
            window = (t >= a) & (t < a + 10.0)
            r = records[int(np.nonzero(window)[0][-1])]
            print(
                f"  {a:3d}-{a + 10:3d} s: T {tension[window].mean():6.0f} N "
                f"({tension[window].min():5.0f}-{tension[window].max():5.0f}, fast p-p "
                f"{np.ptp(fast[window][5:-5]):5.1f})  L {r.cable_length:6.1f} m  "
                f"u_c {r.payout_speed:6.2f} m/s"
            )
        inside = np.abs(mean - setpoint) <= 0.02 * setpoint
        after = t >= start
        stop = t[limited & after][0] if (limited & after).any() else t[-1]
        # settled: the first time from which the 1 s mean stays within 2 % for 3 s
        settled = [
            i
            for i in np.nonzero(inside & after & (t < stop))[0]
            if inside[(t >= t[i]) & (t < t[i] + 3.0)].all()
        ]
        if not settled:
            print("  the 1 s mean never settles within 2 % of the set-point before the limit")
        else:
            reached = t[settled[0]]
            out = t[~inside & (t > reached)]
            left = min(out[0] if len(out) else t[-1], stop)
            span = (t >= reached) & (t < stop)
            print(
                f"  within 2 % from t = {reached:.1f} s ({reached - start:.1f} s after t_0 = "
                f"{start:g} s) to {left:.1f} s; speed limit "
                + (f"at t = {stop:.1f} s" if (limited & after).any() else "not reached")
                + f"; held {left - reached:.1f} s; largest 1 s mean error before the limit "
                f"{np.abs(mean[span] - setpoint).max():.1f} N"
            )
        gap = steady - setpoint
        print(
            f"  perfect controller from L = 500 m at t_0: u_0 = {gap / damper:.1f} m/s, "
            f"lambda = {slope / damper:.3f} 1/s, t_hold = "
            f"{hold_time(gap, slope, damper, max_speed):.1f} s"
        )


if __name__ == "__main__":
    chosen = sys.argv[1:] or ["step", "ripple", "tension"]
    for name in chosen:
        if name.startswith("tension"):
            tension(name.split(":")[1:])  # tension:key=value:... sets scenario keys
        else:
            {"step": step, "ripple": ripple}[name]()
