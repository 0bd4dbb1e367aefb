"""The interface between the tow point (the aircraft end of the cable) and the simulation.

A tow point is advanced once per cable step. It receives the force the cable exerts on it
(T t at s = L: the cable pulls the aircraft towards the body) and returns where the tow point
is and how fast it moves (the winch, which sets how fast the cable is paid out, is the loop's
own actor beside it: towflight/winch/). A prescribed path ignores the force; a JSBSim
aircraft flies with it.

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
        outputs: extra per-step outputs for timeseries.csv (e.g. ``aircraft_roll_rad``).
    """

    time: float
    position: np.ndarray
    velocity: np.ndarray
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


def state_within_step(
    tow_point: TowPoint, start: TowPointState, end: TowPointState, time: float
) -> TowPointState:
    """The tow point at a time inside its last step, for the loop's substeps (issue 9).

    A tow point with a ``state_at(time)`` method (the prescribed and replayed paths, which
    are functions of time) is evaluated there exactly. Any other (the JSBSim aircraft) has
    flown the whole step once, with the cable force of the step's start held, as the
    staggered coupling does for every step; its motion within the step is interpolated
    linearly between the two levels (second order, like the box scheme), so the cable's
    substeps see the flight the aircraft actually flew, without flying it again.
    """
    state_at = getattr(tow_point, "state_at", None)
    if state_at is not None:
        return state_at(time)
    span = end.time - start.time
    w = (time - start.time) / span if span > 0.0 else 1.0
    return TowPointState(
        time=time,
        position=(1.0 - w) * start.position + w * end.position,
        velocity=(1.0 - w) * start.velocity + w * end.velocity,
        outputs=end.outputs,
    )
