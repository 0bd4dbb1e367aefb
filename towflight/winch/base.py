"""The interface between a winch model and the simulation loop (docs/winch.md).

The winch is one actor beside the tow point: the loop advances it once per cable step with
the tension at the aircraft end of the cable (the tension of the last accepted level:
explicit staggering, as for the tow point's cable force). It returns the cable's speed at
the drum, u_c, which is the paper's payout speed, the length paid out since t = 0, and its
own state for the results. A winch that follows a command (the schedule, the motor) holds
its command schedule itself.

Sign convention: u_c > 0 pays cable out; the drum speed omega = u_c / r has the same sign;
the motor torque is the holding torque, positive when it resists payout (it balances T r at
rest).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Protocol


@dataclass(frozen=True)
class WinchState:
    """The winch at one time level.

    Attributes:
        time: s.
        payout_speed: u_c = omega r, the cable's speed at the drum, m/s (positive pays out).
        paid_out: cable paid out since t = 0, the integral of u_c, m.
        drum_speed: omega, rad/s (positive pays out).
        motor_torque: holding torque on the drum, N m (positive resists payout).
        tension: the tension at the aircraft end the winch was advanced with, N.
        slipping: the slip clutch (brake) is at its capacity and the cable drags the drum out.
        torque_limited: the motor is at its torque limit.
        speed_limited: the constant-tension loop commands its largest speed.
    """

    time: float
    payout_speed: float
    paid_out: float
    drum_speed: float
    motor_torque: float
    tension: float
    slipping: bool = False
    torque_limited: bool = False
    speed_limited: bool = False

    def outputs(self) -> dict[str, float]:
        """The columns of timeseries.csv (docs/results-format.md)."""
        return {
            "winch_drum_speed_rad_s": self.drum_speed,
            "winch_motor_torque_N_m": self.motor_torque,
            "winch_tension_N": self.tension,
            "winch_slipping": float(self.slipping),
            "winch_torque_limited": float(self.torque_limited),
            "winch_speed_limited": float(self.speed_limited),
        }

    def saved(self) -> dict[str, Any]:
        """The state as plain numbers (a checkpoint's; JSON keeps floats exactly)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_saved(cls, saved: dict[str, Any]) -> WinchState:
        return cls(**{f.name: saved[f.name] for f in fields(cls)})


class PrescribedPayout(WinchState):
    """The state of a winch whose u_c is given (the schedule): no drum, no columns of its own
    (timeseries.csv is the paper's, as before the winch models)."""

    def outputs(self) -> dict[str, float]:
        return {}


class Winch(Protocol):
    """What the simulation loop needs from a winch model."""

    def start(self, tension: float) -> WinchState:
        """Initialise at t = 0 holding ``tension`` (N), the steady tension at the aircraft end."""
        ...

    def advance(self, time: float, tension: float, dt: float) -> WinchState:
        """Advance by ``dt`` to ``time`` with the tension at the aircraft end ``tension`` (N)
        held over the step (the last accepted level's)."""
        ...

    def save_state(self) -> dict[str, Any]:
        """Everything the next step depends on, as plain numbers (for a checkpoint)."""
        ...

    def restore_state(self, saved: dict[str, Any]) -> WinchState:
        """Put the winch back where ``save_state`` was taken; returns its state there."""
        ...


def winch_within_step(winch: Winch, start: WinchState, end: WinchState, time: float) -> WinchState:
    """The winch at a time inside its last step, for the loop's substeps (issue 9).

    A winch with a ``state_at(time)`` method (the schedule, a function of time) is evaluated
    there exactly, as the prescribed path is. A dynamic winch (the drum) has been advanced
    over the whole step once with the tension of the step's start held; within the step its
    speed and paid-out length are interpolated linearly between the two levels, so that the
    length at a substep's end is the one its u_c carries it to at the step's end.
    """
    state_at = getattr(winch, "state_at", None)
    if state_at is not None:
        return state_at(time)
    span = end.time - start.time
    w = (time - start.time) / span if span > 0.0 else 1.0
    return type(end)(
        **{
            **end.saved(),
            "time": time,
            "payout_speed": (1.0 - w) * start.payout_speed + w * end.payout_speed,
            "paid_out": (1.0 - w) * start.paid_out + w * end.paid_out,
        }
    )
