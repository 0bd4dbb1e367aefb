"""The optional series a run may carry beyond the contract (winch state, wind), for every viewer.

Each line is a timeseries.csv column (results/layout.py spells them), read from
``RunData.extra``, which the reader and ``RunData.from_records`` fill alike. A group (the
winch, the wind) is present when a run has any of its trigger columns; a run without them has
none of its plots, in the figures, the rerun recording or the viewer. One table drives all
three, so a plot has the same panels, names and colours wherever it is drawn.

Wind components are in the paper's fixed frame: x along the initial heading, y to its right,
z down.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from towflight.results import RunData
from towflight.results.layout import (
    PAYOUT_SPEED,
    WINCH_DRUM_SPEED,
    WINCH_MOTOR_TORQUE,
    WINCH_SLIPPING,
    WINCH_SPEED_LIMITED,
    WINCH_TENSION,
    WINCH_TORQUE_LIMITED,
    WIND_AIRCRAFT_COLUMNS,
    WIND_BODY_COLUMNS,
)
from towflight.viz.style import AIRCRAFT_COLOR, BODY_COLOR, THIRD_COLOR


@dataclass(frozen=True)
class Line:
    """One column drawn as one line (or, for a state, as shaded intervals)."""

    key: str  # short name, the last part of its rerun entity path
    column: str  # timeseries.csv column
    label: str
    color: str  # hex


@dataclass(frozen=True)
class Chart:
    """One panel: lines of one quantity and unit."""

    key: str
    title: str  # the quantity, e.g. "drum speed"
    unit: str
    lines: tuple[Line, ...]

    @property
    def label(self) -> str:
        """Axis label: the quantity and its unit."""
        return f"{self.title} ({self.unit})"

    @property
    def heading(self) -> str:
        """A plot's title: the axis label, capitalised."""
        return self.label[0].upper() + self.label[1:]


@dataclass(frozen=True)
class Group:
    """The charts of one optional part of a run, and its on/off states."""

    key: str
    title: str  # short, e.g. "Winch"
    description: str  # a figure's title
    triggers: tuple[str, ...]  # the group is present when any of these columns is
    charts: tuple[Chart, ...]
    states: tuple[Line, ...] = ()  # 0/1 columns, shaded where 1

    def present_in(self, columns: Iterable[str]) -> bool:
        names = set(columns)
        return any(name in names for name in self.triggers)

    def lines(self, data: RunData, chart: Chart) -> list[tuple[Line, np.ndarray]]:
        """The lines of ``chart`` this run has, with their values."""
        return [
            (line, data.extra[line.column]) for line in chart.lines if line.column in data.extra
        ]

    def charts_in(self, data: RunData) -> list[tuple[Chart, list[tuple[Line, np.ndarray]]]]:
        """The charts of this group that have at least one line in ``data``."""
        found = [(chart, self.lines(data, chart)) for chart in self.charts]
        return [(chart, lines) for chart, lines in found if lines]

    def states_in(self, data: RunData) -> list[tuple[Line, np.ndarray]]:
        """The state columns this run has, as booleans."""
        return [
            (line, np.asarray(data.extra[line.column]) > 0.5)
            for line in self.states
            if line.column in data.extra
        ]


def _one_line(key: str, quantity: str, unit: str, column: str, color: str, label: str) -> Chart:
    return Chart(key, quantity, unit, (Line(key, column, label, color),))


WINCH = Group(
    key="winch",
    title="Winch",
    description="The winch: payout and drum speed, tension and torque",
    triggers=(WINCH_DRUM_SPEED, WINCH_TENSION),
    charts=(
        _one_line("payout", "payout speed u_c", "m/s", PAYOUT_SPEED, THIRD_COLOR, "at the drum"),
        _one_line("drum_speed", "drum speed", "rad/s", WINCH_DRUM_SPEED, "#6a4c9c", "drum"),
        _one_line("tension", "tension at the winch", "N", WINCH_TENSION, AIRCRAFT_COLOR, "tension"),
        _one_line("torque", "motor torque", "N m", WINCH_MOTOR_TORQUE, "#8e6c1f", "holding torque"),
    ),
    states=(
        Line("slipping", WINCH_SLIPPING, "slip clutch slipping", "#c0392b"),
        Line("torque_limited", WINCH_TORQUE_LIMITED, "motor at its torque limit", "#e69a1f"),
        Line("speed_limited", WINCH_SPEED_LIMITED, "at the speed limit", "#2e6fb7"),
    ),
)

_AXES = (("x", "x, forward"), ("y", "y, right"), ("z", "z, down"))

WIND = Group(
    key="wind",
    title="Wind",
    description="The wind at the aircraft and at the body",
    triggers=(*WIND_AIRCRAFT_COLUMNS, *WIND_BODY_COLUMNS),
    charts=tuple(
        Chart(
            axis,
            f"wind {name}",
            "m/s",
            (
                Line("aircraft", aircraft, "at the aircraft", AIRCRAFT_COLOR),
                Line("body", body, "at the body", BODY_COLOR),
            ),
        )
        for (axis, name), aircraft, body in zip(
            _AXES, WIND_AIRCRAFT_COLUMNS, WIND_BODY_COLUMNS, strict=True
        )
    ),
)

#: every optional group, in the order the viewers draw them
GROUPS = (WINCH, WIND)


def groups_in(data: RunData) -> list[Group]:
    """The optional groups ``data`` has."""
    return [group for group in GROUPS if group.present_in(data.extra)]


def group_columns(groups: list[Group], data: RunData) -> list[str]:
    """The columns of ``groups`` (their lines and states) that ``data`` has."""
    names = [
        line.column
        for group in groups
        for line in (*(line for chart in group.charts for line in chart.lines), *group.states)
    ]
    return [name for name in dict.fromkeys(names) if name in data.extra]


def rgb255(color: str) -> tuple[int, int, int]:
    """A hex colour as 0..255 integers (rerun, viser)."""
    value = color.lstrip("#")
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16)
