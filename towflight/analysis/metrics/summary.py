"""A run in a few numbers: the tension extremes and its settled tail (a sweep's row)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from towflight.analysis.metrics.columns import TIME_EPS, Columns, column
from towflight.analysis.metrics.orbits import heading_change, orbit_about_centre

#: the last part of a run (fraction of its time) over which its settled state is measured
TAIL_FRACTION = 0.25
#: below this heading change over the tail (rad) the aircraft's arc does not determine a
#: circle (a straight tow, or too short a piece of a wide turn): no orbit is measured
MIN_TURN_RAD = 0.2


@dataclass(frozen=True)
class RunSummary:
    """A run in a few numbers, for a table of many runs (a parameter sweep's row).

    The tension extremes are over the whole run (a payout or a turn entry may set them); the
    settled measures over its tail, ``tail_start <= t <= simulated_time``. The names are those
    of the row (``as_dict``) without their unit, and match steady.json's where they measure
    the same thing (analysis/steady_tow.py), so that a dynamic and a steady sweep compare.

    Attributes:
        simulated_time, tail_start: the run's last time and where its tail starts, s.
        tension_aircraft_end_max, tension_aircraft_end_min, tension_body_end_max,
            tension_body_end_min: extremes of the tension at each end over the run, N.
        tension_aircraft_end_tail_mean, tension_body_end_tail_mean: mean tensions, N.
        body_below_aircraft, body_below_aircraft_min, body_below_aircraft_max: how far the
            body hangs below the tow point over the tail, body z - aircraft z (z down), m.
        aircraft_orbit_radius: radius of the least-squares circle (``circle_fit``) through
            the aircraft's tail path, m.
        body_orbit_radius: the body's mean horizontal distance from that circle's centre, m
            (in a steady turn both fly about one centre; measured from the aircraft's centre
            it does not need the body's own, shorter and noisier, arc to fit a circle).
        body_inside: how far inside the aircraft's circle the body flies, m.
        body_lag_angle: the mean angle about the centre by which the body trails the
            aircraft (positive behind), rad; body_lag_distance: that angle's arc on the
            body's orbit, m.
        The last five are NaN when the aircraft turns less than MIN_TURN_RAD over the tail
        (as steady.json's radii are null in straight flight).
    """

    simulated_time: float
    tail_start: float
    tension_aircraft_end_max: float
    tension_aircraft_end_min: float
    tension_body_end_max: float
    tension_body_end_min: float
    tension_aircraft_end_tail_mean: float
    tension_body_end_tail_mean: float
    body_below_aircraft: float
    body_below_aircraft_min: float
    body_below_aircraft_max: float
    aircraft_orbit_radius: float
    body_orbit_radius: float
    body_inside: float
    body_lag_angle: float
    body_lag_distance: float

    def as_dict(self) -> dict[str, float]:
        """The fields by name with their unit, as timeseries.csv names its columns
        (``tension_aircraft_end_max_N``, ``body_below_aircraft_m``): a sweep table's row."""
        return {f"{name}_{_unit(name)}": value for name, value in asdict(self).items()}


def _unit(name: str) -> str:
    if name.startswith("tension"):
        return "N"
    if name in ("simulated_time", "tail_start"):
        return "s"
    return "rad" if name.endswith("angle") else "m"


def run_summary(columns: Columns, tail_fraction: float = TAIL_FRACTION) -> RunSummary:
    """``RunSummary`` of a run's timeseries; the tail is its last ``tail_fraction`` of time
    (0 < tail_fraction <= 1)."""
    if not 0.0 < tail_fraction <= 1.0:
        raise ValueError(f"tail_fraction must be in (0, 1], not {tail_fraction}")
    time = column(columns, "time_s")
    if time.size == 0:
        raise ValueError("run_summary: the run recorded no time level")
    start, end = float(time[0]), float(time[-1])
    tail = time >= end - tail_fraction * (end - start) - TIME_EPS
    aircraft_end = column(columns, "tension_aircraft_end_N")
    body_end = column(columns, "tension_body_end_N")
    depth = (column(columns, "body_z_m") - column(columns, "aircraft_z_m"))[tail]
    aircraft_xy = (column(columns, "aircraft_x_m")[tail], column(columns, "aircraft_y_m")[tail])
    body_xy = (column(columns, "body_x_m")[tail], column(columns, "body_y_m")[tail])
    radius = body_radius = lag = math.nan
    if aircraft_xy[0].size >= 3 and abs(heading_change(*aircraft_xy)) >= MIN_TURN_RAD:
        radius, body_radius, lag = orbit_about_centre(aircraft_xy, body_xy)
    return RunSummary(
        simulated_time=end,
        tail_start=float(time[tail][0]),
        tension_aircraft_end_max=float(np.max(aircraft_end)),
        tension_aircraft_end_min=float(np.min(aircraft_end)),
        tension_body_end_max=float(np.max(body_end)),
        tension_body_end_min=float(np.min(body_end)),
        tension_aircraft_end_tail_mean=float(np.mean(aircraft_end[tail])),
        tension_body_end_tail_mean=float(np.mean(body_end[tail])),
        body_below_aircraft=float(np.mean(depth)),
        body_below_aircraft_min=float(np.min(depth)),
        body_below_aircraft_max=float(np.max(depth)),
        aircraft_orbit_radius=radius,
        body_orbit_radius=body_radius,
        body_inside=radius - body_radius,
        body_lag_angle=lag,
        body_lag_distance=lag * body_radius,
    )
