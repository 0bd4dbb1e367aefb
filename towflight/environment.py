"""The air the cable and body move through."""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Environment:
    """Uniform atmosphere in the fixed frame (x forward, y right, z down).

    Attributes:
        air_density: rho, kg/m^3.
        gravity: g, m/s^2, acting along +z.
        wind: air velocity in the fixed frame, m/s (the loads use velocity relative to it).
    """

    air_density: float = 1.22
    gravity: float = 9.81
    wind: np.ndarray = field(default_factory=lambda: np.zeros(3))
