"""Oscillations: settling, the body's swing, a signal's dominant period."""

from __future__ import annotations

import math

import numpy as np

from towflight.analysis.metrics.columns import Columns, column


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
    t = column(columns, "time_s")
    mask = t >= start
    heading = np.array(
        [
            column(columns, "aircraft_vx_m_s")[mask][-1],
            column(columns, "aircraft_vy_m_s")[mask][-1],
        ]
    )
    heading /= np.linalg.norm(heading)
    normal = np.array([-heading[1], heading[0]])
    relative = np.column_stack(
        [
            column(columns, "body_x_m")[mask] - column(columns, "aircraft_x_m")[mask],
            column(columns, "body_y_m")[mask] - column(columns, "aircraft_y_m")[mask],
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
