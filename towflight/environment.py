"""The air the cable and body move through."""

from dataclasses import dataclass, field

import numpy as np

from towflight.atmosphere import isa_density
from towflight.weather.field import WindField


@dataclass(frozen=True)
class Environment:
    """The atmosphere in the fixed frame (x forward, y right, z down).

    Attributes:
        air_density: rho, kg/m^3: the uniform density, or in the standard atmosphere the
            density at the fixed frame's origin (z = 0).
        gravity: g, m/s^2, acting along +z.
        wind: air velocity in the fixed frame, m/s (the loads use velocity relative to it).
        isa_origin_altitude_m: None for a uniform atmosphere; else the altitude above sea
            level of the fixed frame's origin (the tow point at t = 0), and a point at depth z
            feels the standard atmosphere's density at ``isa_origin_altitude_m - z``
            (``density_at``).
        wind_field: None for the uniform ``wind`` alone; else the wind that varies in space
            and time (``towflight.weather``: profile, gusts, turbulence), evaluated at every
            node, the body and the aircraft (``towflight.node_wind``); ``wind`` is then its
            value at the origin at t = 0 (the start's, and the steady solves').
    """

    air_density: float = 1.22
    gravity: float = 9.81
    wind: np.ndarray = field(default_factory=lambda: np.zeros(3))
    isa_origin_altitude_m: float | None = None
    wind_field: WindField | None = None

    @classmethod
    def standard(
        cls, origin_altitude_m: float, gravity: float = 9.81, wind: np.ndarray | None = None
    ) -> "Environment":
        """The standard atmosphere with the fixed frame's origin at ``origin_altitude_m``."""
        return cls(
            air_density=float(isa_density(origin_altitude_m)),
            gravity=gravity,
            wind=np.zeros(3) if wind is None else np.asarray(wind, dtype=float),
            isa_origin_altitude_m=float(origin_altitude_m),
        )

    @property
    def layered(self) -> bool:
        """True when the density depends on the altitude (the standard atmosphere)."""
        return self.isa_origin_altitude_m is not None

    def density_at(self, depth_m: np.ndarray) -> np.ndarray:
        """Air density, kg/m^3, at fixed-frame depths z (m, positive down)."""
        depth = np.asarray(depth_m, dtype=float)
        if self.isa_origin_altitude_m is None:
            return np.full(depth.shape, self.air_density)
        return np.asarray(isa_density(self.isa_origin_altitude_m - depth))
