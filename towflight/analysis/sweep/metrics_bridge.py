"""The metrics of one run's timeseries for the sweep table.

MERGE NOTE (issue 12/14): this is a bridge. ``run_metrics`` belongs in
``towflight/analysis/metrics.py`` (the one home of metrics, which ``compare`` also uses); the
lead moves it there at merge and points ``execute.py`` and the tests at it. ``circle_fit`` is
imported from where it lives today (compare.py), to move with it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from towflight.analysis.metrics import circle_fit

#: the last part of the run that the "settled" metrics average over (fraction of its time)
FINAL_FRACTION = 0.25
#: below this heading change over the final window the aircraft flies straight: no orbit
MIN_TURN_RAD = 0.2


def run_metrics(
    timeseries: Mapping[str, np.ndarray], final_fraction: float = FINAL_FRACTION
) -> dict[str, float]:
    """Peaks over the whole run and the settled state over its last ``final_fraction``.

    - tension_aircraft_end_max_N / _min_N, tension_body_end_max_N: extremes over the run;
    - tension_aircraft_end_final_N: the mean over the final window;
    - body_below_aircraft_m: mean of body_z - aircraft_z over the final window (z down);
    - aircraft_orbit_radius_m: the least-squares circle through the aircraft's xy path in the
      final window; body_orbit_radius_m: the body's mean distance from that circle's centre
      (in a steady turn both fly about one centre), body_inside_m their difference. NaN
      when the aircraft turns less than MIN_TURN_RAD over the window (no orbit to fit).
    - final_window_s: the window's length, simulated_time_s: how far the run got.
    """
    time = np.asarray(timeseries["time_s"], dtype=float)
    nan = math.nan
    if time.size == 0:
        return {"simulated_time_s": 0.0}
    tension_aircraft = np.asarray(timeseries["tension_aircraft_end_N"], dtype=float)
    tension_body = np.asarray(timeseries["tension_body_end_N"], dtype=float)
    start = time[-1] - final_fraction * (time[-1] - time[0])
    final = time >= start
    ax, ay, az = (np.asarray(timeseries[f"aircraft_{c}_m"], dtype=float)[final] for c in "xyz")
    bx, by, bz = (np.asarray(timeseries[f"body_{c}_m"], dtype=float)[final] for c in "xyz")
    metrics = {
        "tension_aircraft_end_max_N": float(np.max(tension_aircraft)),
        "tension_aircraft_end_min_N": float(np.min(tension_aircraft)),
        "tension_body_end_max_N": float(np.max(tension_body)),
        "tension_aircraft_end_final_N": float(np.mean(tension_aircraft[final])),
        "body_below_aircraft_m": float(np.mean(bz - az)),
        "aircraft_orbit_radius_m": nan,
        "body_orbit_radius_m": nan,
        "body_inside_m": nan,
        "final_window_s": float(time[-1] - start),
        "simulated_time_s": float(time[-1]),
    }
    if ax.size >= 3 and _heading_change(ax, ay) >= MIN_TURN_RAD:
        cx, cy, radius = circle_fit(ax, ay)
        body_radius = float(np.mean(np.hypot(bx - cx, by - cy)))
        metrics["aircraft_orbit_radius_m"] = radius
        metrics["body_orbit_radius_m"] = body_radius
        metrics["body_inside_m"] = radius - body_radius
    return metrics


def _heading_change(x: np.ndarray, y: np.ndarray) -> float:
    """Total turn of the track (rad, unwrapped) from its successive chords."""
    heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    return float(abs(heading[-1] - heading[0])) if heading.size else 0.0
