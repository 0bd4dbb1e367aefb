"""The motor winch: the payout schedule is the command a real drum follows (docs/winch.md).

The drum (towflight/winch/drum.py) follows the commanded payout speed within its
acceleration (and jerk) and torque limits and slips above ``max_tension``; its speed is the
cable's u_c. The command is read at the level the step ends at (as the schedule model puts
u_c of the new level into the step equations) and held over the step.
"""

from __future__ import annotations

from typing import Any

from towflight.winch.base import WinchState
from towflight.winch.drum import Drum, DrumParameters
from towflight.winch.schedule import PayoutSchedule


class MotorWinch:
    """A speed-controlled drum: command in, u_c out (the ``Winch`` interface)."""

    def __init__(
        self, command: PayoutSchedule | None = None, params: DrumParameters | None = None
    ) -> None:
        self.command = command or PayoutSchedule.still()
        self.params = params or DrumParameters()
        self.drum = Drum(self.params)
        self.current = self.start(0.0)

    def _state(self, time: float, tension: float) -> WinchState:
        self.current = self.drum.state(time, tension)
        return self.current

    def start(self, tension: float) -> WinchState:
        """At t = 0 the drum runs at the command and holds the tension."""
        self.drum = Drum(self.params, speed=self.command.payout_speed(0.0))
        self.drum.last.torque = self.drum.hold(tension)
        return self._state(0.0, tension)

    def advance(self, time: float, tension: float, dt: float) -> WinchState:
        self.drum.advance(self.command.payout_speed(time), tension, dt)
        return self._state(time, tension)

    def save_state(self) -> dict[str, Any]:
        return {"drum": self.drum.save_state(), "state": self.current.saved()}

    def restore_state(self, saved: dict[str, Any]) -> WinchState:
        self.drum.restore_state(saved["drum"])
        self.current = WinchState.from_saved(saved["state"])
        return self.current
