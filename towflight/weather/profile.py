"""A wind that varies with altitude: a table, interpolated linearly."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.weather.field import as_points


@dataclass(frozen=True)
class WindProfile:
    """The wind at altitude h above sea level, linear in each fixed-frame component between
    the rows of a table, and held at the first or last row beyond the table.

    A point at depth z (fixed frame, m, positive down) is at altitude
    ``origin_altitude_m - z``, as in ``Environment.density_at``. Interpolating the components
    (not speed and direction) keeps a veering wind's change continuous and passes through
    calm without a jump of direction.

    Attributes:
        altitude_m: the table's altitudes, m, strictly increasing.
        wind_m_s: (M, 3) the wind at each altitude, m/s, fixed frame.
        origin_altitude_m: altitude of the fixed frame's origin, m.
    """

    altitude_m: tuple[float, ...]
    wind_m_s: tuple[tuple[float, float, float], ...]
    origin_altitude_m: float

    def __post_init__(self) -> None:
        altitude = np.asarray(self.altitude_m, dtype=float)
        wind = np.asarray(self.wind_m_s, dtype=float)
        if altitude.ndim != 1 or altitude.size < 1:
            raise ValueError("a wind profile needs at least one altitude")
        if wind.shape != (altitude.size, 3):
            raise ValueError(
                f"a wind profile needs one 3-vector per altitude, got {wind.shape} for "
                f"{altitude.size} altitudes"
            )
        if np.any(np.diff(altitude) <= 0.0):
            raise ValueError("the wind profile's altitudes must increase strictly")

    def at_altitude(self, altitude_m: np.ndarray) -> np.ndarray:
        """(N, 3) wind, m/s, at altitudes above sea level, m."""
        altitude = np.atleast_1d(np.asarray(altitude_m, dtype=float))
        table = np.asarray(self.altitude_m, dtype=float)
        wind = np.asarray(self.wind_m_s, dtype=float)
        return np.stack([np.interp(altitude, table, wind[:, i]) for i in range(3)], axis=-1)

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        points, _ = as_points(positions, time)
        return self.at_altitude(self.origin_altitude_m - points[:, 2])
