"""Two runs against each other: their paths and columns at the times both reached, and
their paths as curves."""

from __future__ import annotations

import math

import numpy as np

from towflight.analysis.metrics.columns import Columns, column, max_or_nan


def common_times(a: Columns, b: Columns) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, indices in a, indices in b) of the time levels both runs reached."""
    times, ia, ib = np.intersect1d(
        np.round(column(a, "time_s"), 9), np.round(column(b, "time_s"), 9), return_indices=True
    )
    return times, ia, ib


def horizontal_distance(a: Columns, b: Columns, point: str) -> tuple[np.ndarray, np.ndarray]:
    """(times in s, horizontal distance in m) between ``point`` ("aircraft" or "body") of two
    runs, at the times both runs reached (their common time levels)."""
    times, ia, ib = common_times(a, b)
    dx = column(a, f"{point}_x_m")[ia] - column(b, f"{point}_x_m")[ib]
    dy = column(a, f"{point}_y_m")[ia] - column(b, f"{point}_y_m")[ib]
    return times, np.hypot(dx, dy)


def max_abs_difference(a: Columns, b: Columns, name: str) -> float:
    """Largest |a[name] - b[name]| at the common time levels (in the column's unit)."""
    _, ia, ib = common_times(a, b)
    return max_or_nan(np.abs(column(a, name)[ia] - column(b, name)[ib]))


def tow_point_path_change(a: Columns, b: Columns) -> float:
    """Largest 3-D distance between the two runs' tow points at their common times, m."""
    _, ia, ib = common_times(a, b)
    xyz_a = np.column_stack([column(a, f"aircraft_{c}_m")[ia] for c in "xyz"])
    xyz_b = np.column_stack([column(b, f"aircraft_{c}_m")[ib] for c in "xyz"])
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
    xy_a = np.column_stack([column(a, f"{point}_x_m"), column(a, f"{point}_y_m")])
    xy_b = np.column_stack([column(b, f"{point}_x_m"), column(b, f"{point}_y_m")])
    if len(xy_a) < 2 or len(xy_b) < 2:
        return math.nan
    return _directed_path_distance(xy_a, xy_b)
