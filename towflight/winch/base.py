"""The interface between a winch model and the simulation loop (docs/winch.md).

A winch is advanced once per cable step with the tension at the aircraft end of the cable
(the tension of the last accepted level: explicit staggering, as for the tow point's cable
force) and the commanded payout speed. It returns the cable's speed at the drum, u_c, which
is the paper's payout speed, and its own state for the results.

Sign convention: u_c > 0 pays cable out; the drum speed omega = u_c / r has the same sign;
the motor torque is the holding torque, positive when it resists payout (it balances T r at
rest).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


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


class Winch(Protocol):
    """What the simulation needs from a winch model."""

    def start(self, command: float, tension: float) -> WinchState:
        """Initialise at t = 0: the drum at the commanded speed, holding ``tension`` (N)."""
        ...

    def advance(self, time: float, command: float, tension: float, dt: float) -> WinchState:
        """Advance by ``dt`` to ``time`` with the commanded payout speed ``command`` (m/s)
        and the tension at the aircraft end ``tension`` (N) held over the step."""
        ...
