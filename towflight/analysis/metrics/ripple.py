"""The tension ripple and the tension measures of a window of a run.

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
from dataclasses import dataclass

import numpy as np

from towflight.analysis.metrics.columns import TIME_EPS, Columns, column

#: width of the centred moving average the ripple is measured against, s
AVERAGE_WIDTH_S = 5.0
#: length of the window after a change over which the ripple is measured, s
RIPPLE_WINDOW_S = 10.0
#: width of the second, shorter average: the 5 s average leaves in the ripple a smooth
#: tension change that takes a few seconds (a rolled-out turn's), this one only oscillations
#: of periods up to about 1 s (the cable's axial and near-end transverse waves)
FAST_AVERAGE_WIDTH_S = 1.0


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
    time = column(columns, "time_s")
    aircraft_end = column(columns, "tension_aircraft_end_N")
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
        peak_body_end=float(np.max(column(columns, "tension_body_end_N")[window])),
        fast_ripple_rms=fast,
    )
