"""The interface between the tow point (the aircraft end of the cable) and the simulation.

A tow point is advanced once per cable step. It receives the force the cable exerts on it
(T t at s = L: the cable pulls the aircraft towards the body) and returns where the tow point
is, how fast it moves and how fast the winch pays out. A prescribed path ignores the force; a
JSBSim aircraft flies with it.

All vectors are in the paper's fixed frame (origin at the aircraft at t = 0, x along the
initial heading, y right, z down), SI units.
"""

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class TowPointState:
    """The aircraft end of the cable at one time level.

    Attributes:
        time: s.
        position: tow point position, m, shape (3,).
        velocity: tow point velocity relative to the ground, m/s, shape (3,).
        payout_speed: winch speed u_c, m/s; positive pays cable out.
        paid_out: cable paid out since t = 0, the integral of u_c, m (negative when reeled in).
        outputs: extra per-step outputs for timeseries.csv (e.g. ``aircraft_roll_rad``).
    """

    time: float
    position: np.ndarray
    velocity: np.ndarray
    payout_speed: float
    paid_out: float = 0.0
    outputs: dict[str, float] = field(default_factory=dict)


class TowPoint(Protocol):
    """What the simulation needs from a tow point driver."""

    def initial_velocity(self) -> np.ndarray:
        """The steady velocity at t = 0 the equilibrium start is computed for, m/s."""
        ...

    def start(self, tow_force: np.ndarray) -> TowPointState:
        """Initialise at t = 0 in equilibrium with the steady cable force (N, fixed frame)."""
        ...

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        """Advance to ``time`` with the cable force of the last step acting on the tow point."""
        ...
