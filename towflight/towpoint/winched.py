"""A tow point with a winch model beside it: the winch, not the schedule, sets u_c.

The tow point driver flies as before and its payout schedule becomes the winch's command;
the winch is advanced with the tension of the last accepted level (the magnitude of the
cable force the driver is advanced with: explicit staggering, docs/winch.md "Coupling"), and
its u_c and paid-out length replace the schedule's in the state the loop sees. The winch's
state joins the driver's outputs (timeseries.csv).

Substeps of the loop's fallback ladder interpolate this state linearly within the step
(towpoint/base.py ``state_within_step``): the winch is advanced once per output step.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from towflight.towpoint.base import TowPoint, TowPointState
from towflight.winch.base import Winch, WinchState


class WinchedTowPoint:
    """A ``TowPoint`` whose payout speed comes from a ``Winch``."""

    def __init__(self, tow_point: TowPoint, winch: Winch) -> None:
        self.tow_point = tow_point
        self.winch = winch
        self.time = 0.0

    def initial_velocity(self) -> np.ndarray:
        return self.tow_point.initial_velocity()

    def _with_winch(self, state: TowPointState, winch: WinchState) -> TowPointState:
        return replace(
            state,
            payout_speed=winch.payout_speed,
            paid_out=winch.paid_out,
            outputs={**state.outputs, **winch.outputs()},
        )

    def start(self, tow_force: np.ndarray) -> TowPointState:
        state = self.tow_point.start(tow_force)
        self.time = state.time
        tension = float(np.linalg.norm(tow_force))
        return self._with_winch(state, self.winch.start(state.payout_speed, tension))

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        state = self.tow_point.advance(time, tow_force)
        dt, self.time = time - self.time, time
        tension = float(np.linalg.norm(tow_force))
        return self._with_winch(state, self.winch.advance(time, state.payout_speed, tension, dt))
