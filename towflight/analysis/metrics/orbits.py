"""Orbits: the circle a path flies, how far a flown heading trails the commanded one, and
how a body orbits about the aircraft's centre."""

from __future__ import annotations

import math

import numpy as np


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
