"""Replay: a prescribed path given by a recorded tow-point trajectory.

Typically the ``timeseries.csv`` of a coupled (JSBSim) run: replaying its flown path in the
prescribed mode separates the effect of a smooth, flown path from that of the force feedback
(the cable pulling on the aircraft). Position and velocity are interpolated linearly in time
between the recorded levels (exact at them, so a replay on the recording's own time grid
sees exactly the recorded boundary values); the winch is the loop's own actor.
"""

from __future__ import annotations

import numpy as np

from towflight.errors import ModelError
from towflight.towpoint.base import TowPointState


class ReplayPath:
    """A tow point moving along recorded positions and velocities (fixed frame, SI).

    Args:
        time: recorded times, s, increasing, shape (K,).
        position: recorded tow-point positions, m, shape (K, 3).
        velocity: recorded tow-point velocities, m/s, shape (K, 3).
    """

    def __init__(self, time: np.ndarray, position: np.ndarray, velocity: np.ndarray) -> None:
        self.time = np.asarray(time, dtype=float)
        self.position = np.asarray(position, dtype=float)
        self.velocity = np.asarray(velocity, dtype=float)
        if self.time.ndim != 1 or self.time.size < 2 or np.any(np.diff(self.time) <= 0):
            raise ModelError("ReplayPath", "time", "needs at least two increasing times")
        if self.position.shape != (self.time.size, 3) or self.velocity.shape != self.position.shape:
            raise ModelError("ReplayPath", "position", "and velocity must be (times, 3) arrays")
        if not (np.all(np.isfinite(self.position)) and np.all(np.isfinite(self.velocity))):
            raise ModelError("ReplayPath", "position", "or velocity has missing (NaN) values")

    def _at(self, values: np.ndarray, time: float) -> np.ndarray:
        if not self.time[0] - 1e-9 <= time <= self.time[-1] + 1e-9:
            raise ModelError(
                "ReplayPath",
                "time",
                f"t = {time:g} s is outside the recording ({self.time[0]:g}-{self.time[-1]:g} s)",
            )
        return np.array([np.interp(time, self.time, values[:, k]) for k in range(3)])

    def state_at(self, time: float) -> TowPointState:
        """The recorded path at any time (``towpoint.base.state_within_step``)."""
        return self.state(time)

    def state(self, time: float) -> TowPointState:
        return TowPointState(
            time=time,
            position=self._at(self.position, time),
            velocity=self._at(self.velocity, time),
        )

    # --- TowPoint protocol --------------------------------------------------------------
    def initial_velocity(self) -> np.ndarray:
        return self._at(self.velocity, 0.0)

    def start(self, tow_force: np.ndarray) -> TowPointState:
        return self.state(0.0)

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        return self.state(time)
