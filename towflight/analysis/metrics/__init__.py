"""Every measure towflight takes of a run, as plain functions on arrays and timeseries columns.

The columns are those of ``timeseries.csv``, as a dict of arrays or a DataFrame
(``columns``). Nothing here runs a simulation or writes a file: the comparison
(``analysis/comparison.py``), the staggering study, the paper-reproduction script and parameter
sweeps all measure through these. One module a theme:

- ``ripple``: the tension ripple after a change of the commanded turn or climb rate, and a
  window's ripple and peak tensions (``window_metrics``);
- ``paths``: two runs against each other (distances, differences at common times);
- ``orbits``: circle fit, orbit radius, heading lag, a body's orbit about the aircraft's centre;
- ``oscillations``: settling time, the body's swing period, a signal's dominant period;
- ``throttle``: what the tow costs the aircraft;
- ``summary``: a run in a few numbers (``run_summary``, a sweep's row).

Every public name is importable from here as well.
"""

from __future__ import annotations

from towflight.analysis.metrics.columns import TIME_EPS, Columns, column, max_or_nan
from towflight.analysis.metrics.orbits import (
    circle_fit,
    heading_change,
    heading_lag,
    orbit_about_centre,
    orbit_radius,
)
from towflight.analysis.metrics.oscillations import dominant_period, settle_time, swing_period
from towflight.analysis.metrics.paths import (
    common_times,
    horizontal_distance,
    max_abs_difference,
    path_to_path_distance,
    tow_point_path_change,
)
from towflight.analysis.metrics.ripple import (
    AVERAGE_WIDTH_S,
    FAST_AVERAGE_WIDTH_S,
    NO_WINDOW,
    RIPPLE_WINDOW_S,
    WindowMetrics,
    centred_moving_average,
    tension_ripple,
    window_metrics,
)
from towflight.analysis.metrics.summary import (
    MIN_TURN_RAD,
    TAIL_FRACTION,
    RunSummary,
    run_summary,
)
from towflight.analysis.metrics.throttle import ThrottleCost, throttle_cost

__all__ = [
    "AVERAGE_WIDTH_S",
    "FAST_AVERAGE_WIDTH_S",
    "MIN_TURN_RAD",
    "NO_WINDOW",
    "RIPPLE_WINDOW_S",
    "TAIL_FRACTION",
    "TIME_EPS",
    "Columns",
    "RunSummary",
    "ThrottleCost",
    "WindowMetrics",
    "centred_moving_average",
    "circle_fit",
    "column",
    "common_times",
    "dominant_period",
    "heading_change",
    "heading_lag",
    "horizontal_distance",
    "max_abs_difference",
    "max_or_nan",
    "orbit_about_centre",
    "orbit_radius",
    "path_to_path_distance",
    "run_summary",
    "settle_time",
    "swing_period",
    "tension_ripple",
    "throttle_cost",
    "tow_point_path_change",
    "window_metrics",
]
