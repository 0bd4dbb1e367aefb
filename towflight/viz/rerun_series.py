"""The scalar series of a rerun recording: which plots a run has, their styles and columns.

Every run has the tension at both ends, the cable length and the node count; a run has the
body's attitude, the aircraft's bank, airspeed and throttle, the winch's state and the wind
only when it records them (viz/series.py for the last two), so that a drogue run or a
prescribed path has no empty plots. What a run has is decided from its first levels
(``plots_for``) and kept for the rest of the recording.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import rerun as rr

from towflight.results import RunData
from towflight.viz.rerun_entities import (
    AIRCRAFT_AIRSPEED,
    AIRCRAFT_BANK,
    AIRCRAFT_COLOR,
    AIRCRAFT_THROTTLE,
    BODY_COLOR,
    BODY_PITCH,
    BODY_ROLL,
    BODY_YAW,
    CABLE_LENGTH,
    NODE_COUNT,
    TENSION_AIRCRAFT,
    TENSION_BODY,
    group_plot,
    group_states,
)
from towflight.viz.series import Group, Line, groups_in, rgb255

Values = Callable[[RunData], np.ndarray]


@dataclass(frozen=True)
class Scalar:
    """One plotted series: its entity, legend name, colour and values at a run's levels."""

    entity: str
    name: str
    color: tuple[int, int, int]
    values: Values


@dataclass(frozen=True)
class Plot:
    """One time-series view of the blueprint: its title, entity subtree and height share."""

    title: str
    origin: str
    share: float
    scalars: tuple[Scalar, ...]


def _extra(column: str, scale: float = 1.0) -> Values:
    return lambda data: scale * np.asarray(data.extra[column], dtype=float)


_ALWAYS = (
    Plot(
        "Tension at the ends (N)",
        "plots/tension",
        3.0,
        (
            Scalar(
                TENSION_AIRCRAFT, "aircraft end", AIRCRAFT_COLOR, lambda d: d.tension_aircraft_end
            ),
            Scalar(TENSION_BODY, "body end", BODY_COLOR, lambda d: d.tension_body_end),
        ),
    ),
    Plot(
        "Cable length (m)",
        CABLE_LENGTH,
        1.0,
        (Scalar(CABLE_LENGTH, "cable length (m)", (120, 200, 120), lambda d: d.cable_length),),
    ),
    Plot(
        "Node count",
        NODE_COUNT,
        1.0,
        (Scalar(NODE_COUNT, "nodes", (200, 200, 120), lambda d: d.node_count.astype(float)),),
    ),
)

_BODY_ATTITUDE = Plot(
    "Body attitude (deg)",
    "plots/body_attitude",
    1.5,
    tuple(
        Scalar(
            entity, f"body {name} (deg)", color, lambda d, i=i: np.degrees(d.body_attitude[:, i])
        )
        for i, (entity, name, color) in enumerate(
            (
                (BODY_ROLL, "roll", (230, 90, 90)),
                (BODY_PITCH, "pitch", (90, 200, 90)),
                (BODY_YAW, "yaw", (90, 140, 230)),
            )
        )
    ),
)

_AIRCRAFT = Plot(
    "Aircraft",
    "plots/aircraft",
    1.5,
    (
        Scalar(
            AIRCRAFT_BANK,
            "bank (deg)",
            (230, 90, 90),
            lambda d: np.degrees(d.aircraft_attitude[:, 0]),
        ),
        Scalar(AIRCRAFT_AIRSPEED, "airspeed (m/s)", (90, 200, 90), lambda d: d.aircraft_airspeed),
        Scalar(
            AIRCRAFT_THROTTLE, "throttle (%)", (200, 160, 60), lambda d: 100.0 * d.aircraft_throttle
        ),
    ),
)


def _line_entity(origin: str, line: Line, count: int) -> str:
    """A line's entity: the chart's own path when it is the chart's only line."""
    return origin if count == 1 else f"{origin}/{line.key}"


def _group_plots(group: Group, data: RunData) -> list[Plot]:
    """An optional group's charts, then its states (1 = on), as far as the run has them."""
    plots = [
        Plot(
            chart.heading,
            group_plot(group.key, chart.key),
            1.5,
            tuple(
                Scalar(
                    _line_entity(group_plot(group.key, chart.key), line, len(chart.lines)),
                    line.label,
                    rgb255(line.color),
                    _extra(line.column),
                )
                for line, _values in lines
            ),
        )
        for chart, lines in group.charts_in(data)
    ]
    states = group.states_in(data)
    if states:
        plots.append(
            Plot(
                f"{group.title} states (1 = on)",
                group_states(group.key),
                1.0,
                tuple(
                    Scalar(
                        f"{group_states(group.key)}/{line.key}",
                        line.label,
                        rgb255(line.color),
                        _extra(line.column),
                    )
                    for line, _flags in states
                ),
            )
        )
    return plots


def plots_for(data: RunData) -> list[Plot]:
    """The plots of a run whose first levels are ``data``."""
    plots = list(_ALWAYS)
    if data.body_attitude is not None:
        plots.append(_BODY_ATTITUDE)
    if data.is_coupled:
        plots.append(_AIRCRAFT)
    for group in groups_in(data):
        plots += _group_plots(group, data)
    return plots


def log_series_styles(rec: rr.RecordingStream, plots: list[Plot]) -> None:
    """The name, colour and width of every series (static)."""
    for plot in plots:
        for scalar in plot.scalars:
            rec.log(
                scalar.entity,
                rr.SeriesLines(names=[scalar.name], colors=[scalar.color], widths=[2.0]),
                static=True,
            )


def send_series(
    rec: rr.RecordingStream, data: RunData, times: list[rr.TimeColumn], plots: list[Plot]
) -> None:
    """Log every series of ``plots`` at the levels of ``data``."""
    for plot in plots:
        for scalar in plot.scalars:
            rec.send_columns(
                scalar.entity,
                indexes=times,
                columns=rr.Scalars.columns(scalars=np.asarray(scalar.values(data), dtype=float)),
            )
