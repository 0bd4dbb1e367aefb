"""Every measure towflight takes of a run, as plain functions on arrays and timeseries columns.

The columns are those of ``timeseries.csv`` (``time_s``, ``tension_aircraft_end_N``,
``body_x_m``, ...), as a dict of arrays (``results.load_timeseries``) or anything indexable by
column name (a pandas DataFrame). SI units throughout; z points down, so a depth is a positive
z difference. Nothing here runs a simulation or writes a file: the comparison
(``analysis/comparison.py``), the staggering study, the paper-reproduction script and parameter
sweeps all measure through these.

Tension ripple (the comparison's measure of the transient after a change of the commanded
turn or climb rate at t_c): the RMS over t_c <= t < t_c + 10 s of the aircraft-end tension minus
its centred moving average, the mean of the samples within 2.5 s either side (51 samples at
dt = 0.1 s). The moving average is defined only where its whole window lies inside the run, so
near the run's ends the ripple window is cut short rather than biased by a lopsided average
(the window actually used is reported). A centred mean removes a linear trend exactly, so a
steady ramp has no ripple; a smooth change over a few seconds (a flown turn exit's) still
counts, which the "fast" ripple against a 1 s mean leaves out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

#: width of the centred moving average the ripple is measured against, s
AVERAGE_WIDTH_S = 5.0
#: length of the window after a change over which the ripple is measured, s
RIPPLE_WINDOW_S = 10.0
#: width of the second, shorter average: the 5 s average leaves in the ripple a smooth
#: tension change that takes a few seconds (a rolled-out turn's), this one only oscillations
#: of periods up to about 1 s (the cable's axial and near-end transverse waves)
FAST_AVERAGE_WIDTH_S = 1.0
#: a tolerance on times (the runs' times are multiples of dt, computed as n * dt)
TIME_EPS = 1e-9

Columns = Mapping[str, Any]


def _column(columns: Columns, name: str) -> np.ndarray:
    return np.asarray(columns[name], dtype=float)


def max_or_nan(values: np.ndarray) -> float:
    """The largest of ``values``; NaN if there are none."""
    return float(np.max(values)) if np.size(values) else math.nan


# --------------------------------------------------------------------------- tension ripple
def centred_moving_average(
    time: np.ndarray, values: np.ndarray, width: float = AVERAGE_WIDTH_S
) -> np.ndarray:
    """The mean of the samples within ``width / 2`` (s) either side of each sample.

    NaN where the window reaches past either end of the record, so that every value is a
    centred (and therefore linear-trend-free) average. On a uniform grid of step dt this is
    the boxcar of ``2 round(width / (2 dt)) + 1`` samples.
    """
    time = np.asarray(time, dtype=float)
    values = np.asarray(values, dtype=float)
    half = 0.5 * width
    sums = np.concatenate([[0.0], np.cumsum(values)])
    low = np.searchsorted(time, time - half - TIME_EPS, side="left")
    high = np.searchsorted(time, time + half + TIME_EPS, side="right")
    average = (sums[high] - sums[low]) / np.maximum(high - low, 1)
    inside = (time - half >= time[0] - TIME_EPS) & (time + half <= time[-1] + TIME_EPS)
    return np.where(inside, average, np.nan)


def tension_ripple(
    time: np.ndarray,
    tension: np.ndarray,
    start: float,
    length: float = RIPPLE_WINDOW_S,
    width: float = AVERAGE_WIDTH_S,
) -> tuple[float, float, float]:
    """(RMS ripple in N, first and last time used in s) over ``start <= t < start + length``.

    The ripple is ``tension`` minus its ``centred_moving_average`` of ``width``; samples where
    that average does not exist (within width/2 of the record's ends) are left out.
    (NaN, NaN, NaN) if no sample is left.
    """
    time = np.asarray(time, dtype=float)
    tension = np.asarray(tension, dtype=float)
    residual = tension - centred_moving_average(time, tension, width)
    window = (time >= start - TIME_EPS) & (time < start + length - TIME_EPS)
    used = window & np.isfinite(residual)
    if not np.any(used):
        return math.nan, math.nan, math.nan
    rms = float(np.sqrt(np.mean(residual[used] ** 2)))
    return rms, float(time[used][0]), float(time[used][-1])


@dataclass(frozen=True)
class WindowMetrics:
    """Tension measures over one time window of one run.

    Attributes:
        start, end: the window the ripple was measured over, s (cut to where the centred
            moving average exists; NaN if nothing is left).
        ripple_rms: RMS of the aircraft-end tension minus its centred 5 s moving average, N.
        peak_aircraft_end, peak_body_end: largest tension at either end in the window, N.
        fast_ripple_rms: the same against a centred 1 s moving average, N.
    """

    start: float
    end: float
    ripple_rms: float
    peak_aircraft_end: float
    peak_body_end: float
    fast_ripple_rms: float = math.nan


#: the measures of a run that recorded nothing
NO_WINDOW = WindowMetrics(math.nan, math.nan, math.nan, math.nan, math.nan)


def window_metrics(
    columns: Columns, start: float, length: float = RIPPLE_WINDOW_S
) -> WindowMetrics:
    """Ripple (5 s and 1 s) and peak tensions of a run over ``start <= t < start + length``."""
    time = _column(columns, "time_s")
    aircraft_end = _column(columns, "tension_aircraft_end_N")
    rms, first, last = tension_ripple(time, aircraft_end, start, length)
    window = (time >= start - TIME_EPS) & (time < start + length - TIME_EPS)
    fast, _, _ = tension_ripple(time, aircraft_end, start, length, FAST_AVERAGE_WIDTH_S)
    if not np.any(window):
        return WindowMetrics(first, last, rms, math.nan, math.nan, fast)
    return WindowMetrics(
        start=first,
        end=last,
        ripple_rms=rms,
        peak_aircraft_end=float(np.max(aircraft_end[window])),
        peak_body_end=float(np.max(_column(columns, "tension_body_end_N")[window])),
        fast_ripple_rms=fast,
    )


# --------------------------------------------------------------------------- two runs
def _common_times(a: Columns, b: Columns) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, indices in a, indices in b) of the time levels both runs reached."""
    times, ia, ib = np.intersect1d(
        np.round(_column(a, "time_s"), 9), np.round(_column(b, "time_s"), 9), return_indices=True
    )
    return times, ia, ib


def horizontal_distance(a: Columns, b: Columns, point: str) -> tuple[np.ndarray, np.ndarray]:
    """(times in s, horizontal distance in m) between ``point`` ("aircraft" or "body") of two
    runs, at the times both runs reached (their common time levels)."""
    times, ia, ib = _common_times(a, b)
    dx = _column(a, f"{point}_x_m")[ia] - _column(b, f"{point}_x_m")[ib]
    dy = _column(a, f"{point}_y_m")[ia] - _column(b, f"{point}_y_m")[ib]
    return times, np.hypot(dx, dy)


def max_abs_difference(a: Columns, b: Columns, name: str) -> float:
    """Largest |a[name] - b[name]| at the common time levels (in the column's unit)."""
    _, ia, ib = _common_times(a, b)
    return max_or_nan(np.abs(_column(a, name)[ia] - _column(b, name)[ib]))


def tow_point_path_change(a: Columns, b: Columns) -> float:
    """Largest 3-D distance between the two runs' tow points at their common times, m."""
    _, ia, ib = _common_times(a, b)
    xyz_a = np.column_stack([_column(a, f"aircraft_{c}_m")[ia] for c in "xyz"])
    xyz_b = np.column_stack([_column(b, f"aircraft_{c}_m")[ib] for c in "xyz"])
    return max_or_nan(np.linalg.norm(xyz_a - xyz_b, axis=1))


def _directed_path_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a point of polyline ``a`` to polyline ``b`` (both (K, 2))."""
    from scipy.spatial import cKDTree

    _, nearest = cKDTree(b).query(a)
    best = np.full(len(a), np.inf)
    # the nearest point of b is on one of the two segments at its nearest vertex
    for first in (nearest - 1, nearest):
        k0 = np.clip(first, 0, len(b) - 2)
        p0, p1 = b[k0], b[k0 + 1]
        segment = p1 - p0
        length2 = np.maximum(np.sum(segment * segment, axis=1), 1e-300)
        w = np.clip(np.sum((a - p0) * segment, axis=1) / length2, 0.0, 1.0)
        foot = p0 + w[:, None] * segment
        best = np.minimum(best, np.hypot(*(a - foot).T))
    return float(np.max(best))


def path_to_path_distance(a: Columns, b: Columns, point: str) -> float:
    """The largest horizontal distance from run ``a``'s path of ``point`` to run ``b``'s, m.

    Paths as curves: each point of a's xy polyline is measured to the nearest point of b's,
    whenever b passed there. Unlike the distance at the same time it does not count a path
    that is only late (a rolled-in turn flies the same circle a few seconds later). It is
    directed, from a to b, because the reverse would count b's extra length at the end of a
    late run as a difference.
    """
    xy_a = np.column_stack([_column(a, f"{point}_x_m"), _column(a, f"{point}_y_m")])
    xy_b = np.column_stack([_column(b, f"{point}_x_m"), _column(b, f"{point}_y_m")])
    if len(xy_a) < 2 or len(xy_b) < 2:
        return math.nan
    return _directed_path_distance(xy_a, xy_b)


# --------------------------------------------------------------------------- orbits
def circle_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """(centre x, centre y, radius) of the least-squares circle through the points, m.

    The algebraic (Kasa) fit: x^2 + y^2 + D x + E y + F = 0 in least squares, exact for points
    on a circle and unbiased enough for an arc of many points with metre-size scatter.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    # centre the points first: the normal equations are then well conditioned for km radii
    x0, y0 = float(np.mean(x)), float(np.mean(y))
    u, v = x - x0, y - y0
    matrix = np.column_stack([u, v, np.ones_like(u)])
    (d, e, f), *_ = np.linalg.lstsq(matrix, -(u * u + v * v), rcond=None)
    cu, cv = -0.5 * d, -0.5 * e
    return cu + x0, cv + y0, float(math.sqrt(cu * cu + cv * cv - f))


def orbit_radius(x: np.ndarray, y: np.ndarray) -> float:
    """Radius of the circle a horizontal path (x, y in m) flies, m: ``circle_fit``'s.

    Infinite for a straight path (points on a line to rounding, where the fit has no
    curvature to find); NaN for fewer than three points.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 3:
        return math.nan
    spread = np.linalg.svd(np.column_stack([x - x.mean(), y - y.mean()]), compute_uv=False)
    if spread[0] == 0.0 or spread[1] <= 1e-9 * spread[0]:
        return math.inf
    return circle_fit(x, y)[2]


def heading_lag(
    heading: np.ndarray, time: np.ndarray, turn_rate: float, turn_start: float
) -> float:
    """How far (s) a flown turn's heading trails the commanded one, turn_rate (t - turn_start).

    The mean over the samples given (pick ones in the steady turn, in time order) of the
    commanded minus the flown heading (rad), over the turn rate (rad/s): a roll-in that takes
    a few seconds leaves the heading that many seconds behind. The flown heading may be
    wrapped: it is unwrapped, on the turn of the circle nearest the commanded heading.
    """
    heading = np.unwrap(np.asarray(heading, dtype=float))
    commanded = turn_rate * (np.asarray(time, dtype=float) - turn_start)
    heading += 2.0 * math.pi * round((commanded[0] - heading[0]) / (2.0 * math.pi))
    return float(np.mean(commanded - heading) / turn_rate)


# --------------------------------------------------------------------------- oscillations
def settle_time(
    time: np.ndarray, values: np.ndarray, after: float, tolerance: float = 0.005
) -> float:
    """How long after ``after`` (s) the signal takes to stay within ``tolerance`` (relative)
    of its last value, s: the time of the last sample outside that band, less ``after``."""
    t, x = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    outside = np.flatnonzero((t >= after) & (np.abs(x / x[-1] - 1) > tolerance))
    return float(t[outside[-1]] - after) if outside.size else 0.0


def swing_period(columns: Columns, start: float) -> float:
    """Mean period (s) of the body's side-to-side swing about a straight tow point path.

    From ``start`` on, the body's horizontal offset from the tow point across the tow point's
    final heading, less its final value, is timed between zero crossings (twice the mean
    spacing of the first six). NaN with fewer than three crossings.
    """
    t = _column(columns, "time_s")
    mask = t >= start
    heading = np.array(
        [
            _column(columns, "aircraft_vx_m_s")[mask][-1],
            _column(columns, "aircraft_vy_m_s")[mask][-1],
        ]
    )
    heading /= np.linalg.norm(heading)
    normal = np.array([-heading[1], heading[0]])
    relative = np.column_stack(
        [
            _column(columns, "body_x_m")[mask] - _column(columns, "aircraft_x_m")[mask],
            _column(columns, "body_y_m")[mask] - _column(columns, "aircraft_y_m")[mask],
        ]
    )
    offset = relative @ normal
    offset = offset - offset[-1]
    crossings = t[mask][1:][np.diff(np.sign(offset)) != 0]
    return float(2 * np.mean(np.diff(crossings[:6]))) if crossings.size >= 3 else math.nan


def dominant_period(time: np.ndarray, values: np.ndarray, start: float, window: float) -> float:
    """Period (s) of the strongest oscillation of a uniformly sampled signal over
    ``start <= t <= start + window``: the Hann-windowed spectrum's peak after a quadratic
    trend is removed (resolution 1 / window in frequency)."""
    t, x = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    mask = (t >= start) & (t <= start + window)
    y = x[mask] - np.polyval(np.polyfit(t[mask], x[mask], 2), t[mask])
    spectrum = np.abs(np.fft.rfft(y * np.hanning(y.size)))
    freqs = np.fft.rfftfreq(y.size, t[1] - t[0])
    k = 1 + int(np.argmax(spectrum[1:]))
    return float(1.0 / freqs[k])


# --------------------------------------------------------------------------- the tow's cost
@dataclass
class ThrottleCost:
    """What towing costs the aircraft: the coupled flight against the same flight untowed.

    The reference is a JSBSim flight of the same schedules with the same autopilot and the tow
    force held at zero (no cable), rather than JSBSim's trim throttle without the tow: the trim
    is a straight-flight value, while a turn or a climb raises the throttle whatever the tow,
    so only the same manoeuvre flown untowed isolates what the cable costs. (It is cheap: the
    untowed flight needs no cable solve.)

    Attributes:
        mean_towed, mean_untowed: mean throttle command (0-1) over the run.
        trim_towed, trim_untowed: JSBSim's trim throttle at t = 0 with and without the
            steady cable force.
        mean_airspeed_towed, mean_airspeed_untowed, min_airspeed_towed, min_airspeed_untowed:
            true airspeed, m/s.
        aircraft_path_difference_max: largest horizontal distance between the towed and the
            untowed tow-point paths, m (what the force feedback does to the path).
    """

    mean_towed: float
    mean_untowed: float
    trim_towed: float
    trim_untowed: float
    mean_airspeed_towed: float
    mean_airspeed_untowed: float
    min_airspeed_towed: float
    min_airspeed_untowed: float
    aircraft_path_difference_max: float

    @property
    def cost(self) -> float:
        """Mean throttle towed minus untowed (throttle units, 0-1)."""
        return self.mean_towed - self.mean_untowed


def throttle_cost(
    towed: Columns, untowed: Columns, trim_towed: float, trim_untowed: float
) -> ThrottleCost:
    """The ``ThrottleCost`` of a towed flight against the untowed one (both need the columns
    ``aircraft_throttle`` and ``aircraft_airspeed_m_s``); the untowed flight is measured over
    as many levels as the towed one recorded (a towed run may stop early)."""
    common = min(len(_column(towed, "time_s")), len(_column(untowed, "time_s")))
    _, path_change = horizontal_distance(towed, untowed, "aircraft")
    throttle = _column(towed, "aircraft_throttle")
    airspeed = _column(towed, "aircraft_airspeed_m_s")
    throttle_untowed = _column(untowed, "aircraft_throttle")[:common]
    airspeed_untowed = _column(untowed, "aircraft_airspeed_m_s")[:common]
    return ThrottleCost(
        mean_towed=float(np.mean(throttle)),
        mean_untowed=float(np.mean(throttle_untowed)),
        trim_towed=trim_towed,
        trim_untowed=trim_untowed,
        mean_airspeed_towed=float(np.mean(airspeed)),
        mean_airspeed_untowed=float(np.mean(airspeed_untowed)),
        min_airspeed_towed=float(np.min(airspeed)),
        min_airspeed_untowed=float(np.min(airspeed_untowed)),
        aircraft_path_difference_max=max_or_nan(path_change),
    )


# --------------------------------------------------------------------------- a run in numbers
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


def heading_change(x: np.ndarray, y: np.ndarray) -> float:
    """The signed turn of a horizontal path (rad, positive to the right: x north, y east)
    from its first chord to its last, unwrapped; 0 for fewer than three points."""
    heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    return float(heading[-1] - heading[0]) if heading.size >= 2 else 0.0


def orbit_about_centre(
    aircraft_xy: tuple[np.ndarray, np.ndarray], body_xy: tuple[np.ndarray, np.ndarray]
) -> tuple[float, float, float]:
    """(aircraft radius m, body radius m, body lag rad) of a turning tail: the aircraft's
    ``circle_fit``, the body's mean distance from its centre, and the mean angle about that
    centre of aircraft minus body, signed by the turn's direction (positive: body behind)."""
    (ax, ay), (bx, by) = aircraft_xy, body_xy
    cx, cy, radius = circle_fit(ax, ay)
    body_radius = float(np.mean(np.hypot(bx - cx, by - cy)))
    lag = np.arctan2(ay - cy, ax - cx) - np.arctan2(by - cy, bx - cx)
    lag = (lag + math.pi) % (2.0 * math.pi) - math.pi  # the same sample's two angles
    turn = math.copysign(1.0, heading_change(ax, ay))
    return radius, body_radius, float(turn * np.mean(lag))


def run_summary(columns: Columns, tail_fraction: float = TAIL_FRACTION) -> RunSummary:
    """``RunSummary`` of a run's timeseries; the tail is its last ``tail_fraction`` of time
    (0 < tail_fraction <= 1)."""
    if not 0.0 < tail_fraction <= 1.0:
        raise ValueError(f"tail_fraction must be in (0, 1], not {tail_fraction}")
    time = _column(columns, "time_s")
    if time.size == 0:
        raise ValueError("run_summary: the run recorded no time level")
    start, end = float(time[0]), float(time[-1])
    tail = time >= end - tail_fraction * (end - start) - TIME_EPS
    aircraft_end = _column(columns, "tension_aircraft_end_N")
    body_end = _column(columns, "tension_body_end_N")
    depth = (_column(columns, "body_z_m") - _column(columns, "aircraft_z_m"))[tail]
    aircraft_xy = (_column(columns, "aircraft_x_m")[tail], _column(columns, "aircraft_y_m")[tail])
    body_xy = (_column(columns, "body_x_m")[tail], _column(columns, "body_y_m")[tail])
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
