"""The winch driven by a schedule: cable paid out (or reeled in) at a given speed u_c(t).

``PayoutSchedule`` is the schedule itself: the winch speed u_c and the cable paid out since
t = 0, the exact integral of u_c (``Schedule.integral``), so that the cable length
L(t) = L(0) + paid out carries no quadrature error. ``ScheduleWinch`` is the ``Winch`` of
``[winch] model = "schedule"`` (the paper: u_c is given); the motor winch takes the same
schedule as its command (winch/motor.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from towflight.schedule import Schedule
from towflight.winch.base import PrescribedPayout, WinchState


@dataclass(frozen=True)
class PayoutSchedule:
    """A winch paying out at ``speed`` (a schedule of time, m/s; positive pays out).

    Attributes:
        speed: u_c(t), m/s.
    """

    speed: Schedule

    @classmethod
    def still(cls) -> PayoutSchedule:
        """A winch that holds the cable (u_c = 0)."""
        return cls(Schedule.constant(0.0))

    def payout_speed(self, time: float) -> float:
        """u_c at ``time``, m/s."""
        return float(self.speed(time))

    def paid_out(self, time: float) -> float:
        """Cable paid out from t = 0 to ``time``, m (negative once more is reeled in)."""
        return float(self.speed.integral(0.0, time))

    def length(self, initial_length: float, time: float) -> float:
        """Unstretched cable length at ``time``: L(0) plus what was paid out, m."""
        return initial_length + self.paid_out(time)


class ScheduleWinch:
    """u_c is the schedule (the ``Winch`` interface; the tension is not used).

    A function of time: its state at any time, substeps included, is exact (``state_at``).
    """

    def __init__(self, schedule: PayoutSchedule | Schedule | None = None) -> None:
        if isinstance(schedule, Schedule):
            schedule = PayoutSchedule(schedule)
        self.schedule = schedule or PayoutSchedule.still()
        self.time = 0.0

    def state_at(self, time: float) -> WinchState:
        """The winch at ``time``: u_c(t) and its exact integral."""
        return PrescribedPayout(
            time=time,
            payout_speed=self.schedule.payout_speed(time),
            paid_out=self.schedule.paid_out(time),
            drum_speed=0.0,
            motor_torque=0.0,
            tension=0.0,
        )

    def start(self, tension: float) -> WinchState:
        self.time = 0.0
        return self.state_at(0.0)

    def advance(self, time: float, tension: float, dt: float) -> WinchState:
        self.time = time
        return self.state_at(time)

    def save_state(self) -> dict[str, Any]:
        return {"time": self.time}

    def restore_state(self, saved: dict[str, Any]) -> WinchState:
        self.time = float(saved["time"])
        return self.state_at(self.time)
