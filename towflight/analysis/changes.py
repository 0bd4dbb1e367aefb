"""The changes of a scenario's commands (turn and climb rates, payout): where the studies measure.

A change excites a transient in the cable; the comparison measures the tension ripple after
each one (``metrics.window_metrics``), the staggering study the ripple's change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from towflight.analysis.metrics import TIME_EPS
from towflight.scenario import schedule as parse_schedule
from towflight.schedule import Schedule


@dataclass(frozen=True)
class Change:
    """A change of the commanded turn rate and/or climb rate.

    Attributes:
        time: when the command starts to change, s (the ripple window starts here).
        end: when it reaches its new value, s (equal to ``time`` for a jump).
        description: what changes, e.g. "turn rate 0 -> 0.0748 rad/s".
    """

    time: float
    end: float
    description: str


def schedule_changes(schedule: Schedule, name: str, unit: str) -> list[Change]:
    """The changes of one schedule: each run of breakpoints over which its value moves.

    Consecutive breakpoints with different values belong to one change (a ramp, a jump, or a
    ramp that continues into another); breakpoints where the value stays put separate changes.
    """
    if schedule.is_constant:
        return []
    times, values = schedule.times, schedule.values
    changes: list[Change] = []
    k = 0
    while k < len(times) - 1:
        if values[k + 1] == values[k]:
            k += 1
            continue
        start = k
        while k < len(times) - 1 and values[k + 1] != values[k]:
            k += 1
        changes.append(
            Change(
                time=times[start],
                end=times[k],
                description=f"{name} {values[start]:.4g} -> {values[k]:.4g} {unit}",
            )
        )
    return changes


def command_changes(scenario: dict[str, Any]) -> list[Change]:
    """The changes of the commanded turn and climb rates of a validated scenario, in time order.

    Changes that start at the same time (the paper's turn and climb both begin at t = 10 s)
    are one change: they excite one transient.
    """
    tow = scenario["tow"]
    return merge_simultaneous(
        schedule_changes(parse_schedule(tow["turn_rate_rad_s"]), "turn rate", "rad/s")
        + schedule_changes(parse_schedule(tow["climb_rate_m_s"]), "climb rate", "m/s")
    )


def merge_simultaneous(changes: list[Change]) -> list[Change]:
    """``changes`` in time order, those that start at the same time made one (they excite one
    transient): it lasts until the later end, its description lists both."""
    merged: list[Change] = []
    for change in sorted(changes, key=lambda c: c.time):
        if merged and abs(change.time - merged[-1].time) < TIME_EPS:
            last = merged[-1]
            merged[-1] = Change(
                last.time, max(last.end, change.end), f"{last.description}, {change.description}"
            )
        else:
            merged.append(change)
    return merged


def payout_corners(scenario: dict[str, Any]) -> list[Change]:
    """The corners of the payout command (``tow.payout_speed_m_s``): every breakpoint where it
    jumps or its slope changes (a ramp's start and end), in time order.

    A winch model meets the payout where its acceleration jumps: the ripple after each corner
    is what the winch comparison measures (the paper's ramps of manoeuvre 1 at 10 and 20 s).
    """
    speed = parse_schedule(scenario["tow"]["payout_speed_m_s"])
    if speed.is_constant:
        return []
    times, values = list(speed.times), list(speed.values)

    def slope(k: int) -> float:  # over [times[k], times[k + 1]]; 0 outside the breakpoints
        if k < 0 or k + 1 >= len(times) or times[k + 1] == times[k]:
            return 0.0
        return (values[k + 1] - values[k]) / (times[k + 1] - times[k])

    corners: list[Change] = []
    for k, t in enumerate(times):
        if corners and abs(corners[-1].time - t) < TIME_EPS:
            continue  # a jump's second breakpoint
        if k + 1 < len(times) and times[k + 1] == t:
            text = f"payout command jumps {values[k]:.4g} -> {values[k + 1]:.4g} m/s"
        elif abs(slope(k) - slope(k - 1)) > 1e-12:
            text = (
                f"payout command at {values[k]:.4g} m/s, slope {slope(k - 1):.3g} -> "
                f"{slope(k):.3g} m/s^2"
            )
        else:
            continue
        corners.append(Change(t, t, text))
    return corners


def winch_changes(scenario: dict[str, Any]) -> list[Change]:
    """The payout command's corners and the turn and climb changes, merged where they fall
    together (manoeuvre 1's turn and payout ramp both start at t = 10 s)."""
    return merge_simultaneous(payout_corners(scenario) + command_changes(scenario))
