"""The changes of a scenario's commanded turn and climb rates: where the studies measure.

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
    found = schedule_changes(
        parse_schedule(tow["turn_rate_rad_s"]), "turn rate", "rad/s"
    ) + schedule_changes(parse_schedule(tow["climb_rate_m_s"]), "climb rate", "m/s")
    found.sort(key=lambda c: c.time)
    merged: list[Change] = []
    for change in found:
        if merged and abs(change.time - merged[-1].time) < TIME_EPS:
            last = merged[-1]
            merged[-1] = Change(
                last.time, max(last.end, change.end), f"{last.description}, {change.description}"
            )
        else:
            merged.append(change)
    return merged
