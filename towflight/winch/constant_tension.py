"""The constant-tension winch: pays out or reels in to hold a tension (docs/winch.md).

An outer PI loop on the tension error at the aircraft end sets the drum's speed command,

    u_cmd = clip(K_p (T - T_set) + K_i integral(T - T_set), -u_max, u_max),

and the drum (towflight/winch/drum.py) follows it within its own limits. The gains are
designed against a spring-like cable, T = k (D - L) with D the distance the cable spans
and L the length paid out (paying out slackens it): then dT/dt = k (dD/dt - u_c), and with a
drum much faster than this loop the tension error obeys

    e'' + k K_p e' + k K_i e = k d^2D/dt^2,

so K_p = 2 zeta_T omega_T / k and K_i = omega_T^2 / k give the natural frequency omega_T and
damping zeta_T, and a steady drift dD/dt is paid out with no tension error.

A towed cable is such a spring only above its axial resonance (about 5 rad/s on 500 m);
below it the cable answers the payout speed as a damper, and in steady flight a longer cable pulls
harder (dT/dL > 0), and then holding a tension by paying out when it is high is unstable on
the long time scale, and the gains (designed against the spring) are too slow against the
cable's answer to the payout speed: docs/winch.md, "Constant tension on a 500 m drogue tow".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from towflight.winch.base import WinchState
from towflight.winch.drum import Drum, DrumParameters


@dataclass(frozen=True)
class TensionLoop:
    """The outer loop's set-point, speed limit and design.

    Attributes:
        tension_setpoint: T_set, the tension held at the aircraft end, N.
        max_speed: u_max, the largest payout or reel-in speed commanded, m/s.
        design_stiffness: k, the cable stiffness the gains are designed for, N/m.
        frequency: omega_T, the loop's natural frequency against that stiffness, rad/s.
        damping: zeta_T, its damping ratio.
    """

    tension_setpoint: float = 1300.0
    max_speed: float = 15.0
    design_stiffness: float = 1320.0
    frequency: float = 1.0
    damping: float = 0.7

    def __post_init__(self) -> None:
        for name in (
            "tension_setpoint",
            "max_speed",
            "design_stiffness",
            "frequency",
            "damping",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive number, not {value}")

    @property
    def proportional_gain(self) -> float:
        """K_p = 2 zeta_T omega_T / k, (m/s)/N."""
        return 2.0 * self.damping * self.frequency / self.design_stiffness

    @property
    def integral_gain(self) -> float:
        """K_i = omega_T^2 / k, (m/s)/(N s)."""
        return self.frequency**2 / self.design_stiffness


class ConstantTensionWinch:
    """A drum commanded by a tension loop (the ``Winch`` interface)."""

    def __init__(self, loop: TensionLoop | None = None, params: DrumParameters | None = None):
        self.loop = loop or TensionLoop()
        self.params = params or DrumParameters()
        self.drum = Drum(self.params)
        self.integral = 0.0  # of the tension error, N s
        self.speed_limited = False
        self.current = self.start(0.0)

    def _state(self, time: float, tension: float) -> WinchState:
        drum, last = self.drum, self.drum.last
        self.current = WinchState(
            time=time,
            payout_speed=drum.speed,
            paid_out=drum.paid_out,
            drum_speed=drum.speed / self.params.radius,
            motor_torque=last.torque,
            tension=tension,
            slipping=last.slipping,
            torque_limited=last.torque_limited,
            speed_limited=self.speed_limited,
        )
        return self.current

    def start(self, tension: float) -> WinchState:
        """At t = 0 the drum is at rest and holds the tension."""
        self.drum = Drum(self.params)
        self.drum.last.torque = self.drum.hold(tension)
        self.integral = 0.0
        self.speed_limited = False
        return self._state(0.0, tension)

    def speed_command(self, tension: float, dt: float) -> float:
        """The outer PI loop over one step with the tension held (anti-windup at u_max)."""
        loop = self.loop
        error = tension - loop.tension_setpoint
        trial = loop.proportional_gain * error + loop.integral_gain * (self.integral + error * dt)
        self.speed_limited = abs(trial) > loop.max_speed
        if not self.speed_limited:
            self.integral += error * dt
            return trial
        return math.copysign(loop.max_speed, trial)

    def advance(self, time: float, tension: float, dt: float) -> WinchState:
        self.drum.advance(self.speed_command(tension, dt), tension, dt)
        return self._state(time, tension)

    def save_state(self) -> dict[str, Any]:
        return {
            "drum": self.drum.save_state(),
            "integral": self.integral,
            "speed_limited": self.speed_limited,
            "state": self.current.saved(),
        }

    def restore_state(self, saved: dict[str, Any]) -> WinchState:
        self.drum.restore_state(saved["drum"])
        self.integral = float(saved["integral"])
        self.speed_limited = bool(saved["speed_limited"])
        self.current = WinchState.from_saved(saved["state"])
        return self.current
