"""The wind field interface and its two simplest components.

Positions are in the fixed frame of the cable and body (x forward along the initial heading,
y right, z down; origin at the tow point at t = 0, ``towflight.environment``), m; a wind is the
air's velocity in that frame, m/s, as ``Environment.wind`` is (the loads take the velocity
relative to it). A field is evaluated for many points at once, each at its own time: the cable
nodes, the body and the aircraft are at different places and, within a step, may be wanted at
different instants (e.g. the half step).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class WindField(Protocol):
    """The air's velocity at given places and times."""

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        """(N, 3) wind, m/s, at (N, 3) fixed-frame positions, m, and time(s), s (a number, or
        one time per point)."""
        ...


def as_points(positions: np.ndarray, time: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions as an (N, 3) float array and the time as an (N,) array (a number broadcast)."""
    points = np.asarray(positions, dtype=float)
    if points.ndim == 1:
        points = points.reshape(1, 3)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {points.shape}")
    times = np.broadcast_to(np.asarray(time, dtype=float), (points.shape[0],))
    return points, times


@dataclass(frozen=True)
class SteadyWind:
    """The uniform, constant wind of ``Environment.wind``."""

    wind_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        points, _ = as_points(positions, time)
        return np.broadcast_to(np.asarray(self.wind_m_s, dtype=float), points.shape).copy()


@dataclass(frozen=True)
class CompositeWind:
    """The sum of several fields (steady or profile wind, gusts, turbulence)."""

    components: tuple[WindField, ...]

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        points, times = as_points(positions, time)
        total = np.zeros_like(points)
        for component in self.components:
            total += component.velocity(points, times)
        return total
