"""Discrete gusts of the "1 - cosine" shape (MIL-F-8785C 3.7.3, MIL-HDBK-1797 4.9.2).

The specifications' gust, met at distance x into it,

    v(x) = (V_m / 2) (1 - cos(pi x / d_m)),    0 <= x <= 2 d_m, zero elsewhere,

rises to its peak V_m at x = d_m and falls back over the same distance. Here ``length_m`` is
the whole gust, 2 d_m.

A gust in space is a slab of air: its front is the plane normal to ``front_normal`` at
``start_m`` along it (at t = 0), and it drifts with the mean wind (frozen in the air mass, as
the turbulence is). Every point meets it at its own time: the aircraft first, the body behind
it later, which is what loads a long cable unevenly. A gust in time (``start_s``,
``duration_s``) blows everywhere at once instead: a simpler test input, not a physical one for
a cable a kilometre long.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.weather.field import as_points


def one_minus_cosine(distance: np.ndarray, length: float) -> np.ndarray:
    """(1 - cos(2 pi x / length)) / 2 for 0 <= x <= length, else 0: the gust's shape, peak 1
    at the middle."""
    x = np.asarray(distance, dtype=float)
    inside = (x >= 0.0) & (x <= length)
    return np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * x / length)), 0.0)


@dataclass(frozen=True)
class SpatialGust:
    """A 1 - cosine gust frozen in the air mass.

    Attributes:
        amplitude_m_s: V_m, the peak gust speed, m/s.
        direction: unit vector of the gust velocity, fixed frame ((0, 0, -1): an up-gust).
        length_m: the whole gust, 2 d_m, m.
        start_m: distance of the front from the origin along ``front_normal`` at t = 0, m.
        front_normal: unit normal of the front; the gust lies on its positive side.
        drift_m_s: the velocity the air mass carries the gust with (the mean wind), m/s.
    """

    amplitude_m_s: float
    direction: tuple[float, float, float]
    length_m: float
    start_m: float
    front_normal: tuple[float, float, float] = (1.0, 0.0, 0.0)
    drift_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        points, times = as_points(positions, time)
        normal = np.asarray(self.front_normal, dtype=float)
        drift = np.asarray(self.drift_m_s, dtype=float)
        # distance into the gust, in the frame of the air that carries it
        depth = (points - times[:, None] * drift) @ normal - self.start_m
        shape = one_minus_cosine(depth, self.length_m)
        return self.amplitude_m_s * shape[:, None] * np.asarray(self.direction, dtype=float)


@dataclass(frozen=True)
class TimedGust:
    """A 1 - cosine gust in time, the same at every point: starts at ``start_s`` and lasts
    ``duration_s``."""

    amplitude_m_s: float
    direction: tuple[float, float, float]
    start_s: float
    duration_s: float

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        _, times = as_points(positions, time)
        shape = one_minus_cosine(times - self.start_s, self.duration_s)
        return self.amplitude_m_s * shape[:, None] * np.asarray(self.direction, dtype=float)
