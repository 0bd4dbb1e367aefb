"""The motor winch: the payout schedule is the command a real drum follows (docs/winch.md).

The drum (towflight/winch/drum.py) follows the commanded payout speed within its
acceleration and torque limits and slips above ``max_tension``; its speed is the cable's
u_c.
"""

from __future__ import annotations

from towflight.winch.base import WinchState
from towflight.winch.drum import Drum, DrumParameters


class MotorWinch:
    """A speed-controlled drum: command in, u_c out (the ``Winch`` interface)."""

    def __init__(self, params: DrumParameters | None = None) -> None:
        self.params = params or DrumParameters()
        self.drum = Drum(self.params)

    def _state(self, time: float, tension: float) -> WinchState:
        drum, last = self.drum, self.drum.last
        return WinchState(
            time=time,
            payout_speed=drum.speed,
            paid_out=drum.paid_out,
            drum_speed=drum.speed / self.params.radius,
            motor_torque=last.torque,
            tension=tension,
            slipping=last.slipping,
            torque_limited=last.torque_limited,
        )

    def start(self, command: float, tension: float) -> WinchState:
        """At t = 0 the drum runs at the command and holds the tension."""
        self.drum = Drum(self.params, speed=command)
        self.drum.last.torque = self.drum.hold(tension)
        return self._state(0.0, tension)

    def advance(self, time: float, command: float, tension: float, dt: float) -> WinchState:
        self.drum.advance(command, tension, dt)
        return self._state(time, tension)
