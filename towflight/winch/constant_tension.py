"""The constant-tension winch: pays out or reels in to hold a tension (docs/winch.md).

Over times longer than its axial resonance a towed cable answers the payout speed u_c as a
damper, T = T_s(L) - b u_c, with T_s the steady tension of the length L paid out
(dT_s/dL = a > 0: a longer cable pulls harder) and b about 15 N s/m on a 500 m drogue tow
(docs/winch.md, "Constant tension on a 500 m drogue tow"). The loop is designed against that
damper: the tension error e = T - T_set goes through a second-order low-pass at omega_f
(damping zeta_f), e_f'' + 2 zeta_f omega_f e_f' + omega_f^2 e_f = omega_f^2 e, and is
integrated into the drum's speed command,

    u_cmd = clip(K_i integral(e_f) dt, -u_max, u_max),   K_i = omega_T / b_d,

so that against the damper (a = 0, ideal drum) the tension error closes at about omega_T
(the loop s^3 + 2 zeta_f omega_f s^2 + omega_f^2 s + omega_T omega_f^2, stable for
omega_T < 2 zeta_f omega_f). There is no proportional path: the integral and the two poles
of the low-pass give the command a roll-off of 60 dB per decade, so that the cable's lightly
damped stretching mode (about 5.4 rad/s on 500 m, where the cable is a spring, not a damper)
sees a loop gain below one. With a > 0 the closed loop keeps one real root in (0, a/b): the
length's drift, the zero dynamics of holding T = T_set (u_c = (T_s(L) - T_set)/b grows as
e^(a t / b)), which no controller removes; the set-point is held until u_max is reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from towflight.parameters import check_parameters, parameter, positive
from towflight.winch.base import WinchState
from towflight.winch.drum import Drum, DrumParameters


@dataclass(frozen=True)
class TensionLoop:
    """The outer loop's set-point, speed limit and design (module docstring).

    Each field carries its unit, meaning and allowed range as metadata
    (``towflight.parameters.parameter``), as ``DrumParameters``' do.

    Raises:
        ModelError: a field outside its range (at construction).
    """

    tension_setpoint: float = parameter(
        1300.0, "N", "the tension held at the aircraft end, T_set", check=positive
    )
    max_speed: float = parameter(
        15.0, "m/s", "the largest payout or reel-in speed, u_max", check=positive
    )
    design_damper: float = parameter(
        15.0,
        "N s/m",
        "the cable's damping of payout speed b_d the tension loop is designed for",
        check=positive,
        note="(measured on the 500 m drogue tow, docs/winch.md)",
    )
    frequency: float = parameter(
        0.6,
        "rad/s",
        "the rate omega_T the tension error closes at against that b_d",
        check=positive,
    )
    rolloff: float = parameter(
        1.5,
        "rad/s",
        "the low-pass on the tension error, omega_f",
        check=positive,
        note="(well below the cable's stretching mode)",
    )
    damping: float = parameter(0.7, "", "the low-pass's damping ratio, zeta_f", check=positive)

    def __post_init__(self) -> None:
        check_parameters(self)

    @property
    def integral_gain(self) -> float:
        """K_i = omega_T / b_d, (m/s)/(N s)."""
        return self.frequency / self.design_damper


class ConstantTensionWinch:
    """A drum commanded by a tension loop (the ``Winch`` interface)."""

    def __init__(self, loop: TensionLoop | None = None, params: DrumParameters | None = None):
        self.loop = loop or TensionLoop()
        self.params = params or DrumParameters()
        self.drum = Drum(self.params)
        self.integral = 0.0  # of the filtered tension error, N s
        self.filtered = 0.0  # e_f, N
        self.filtered_rate = 0.0  # de_f/dt, N/s
        self.speed_limited = False
        self.current = self.start(0.0)

    def _state(self, time: float, tension: float) -> WinchState:
        self.current = self.drum.state(time, tension, self.speed_limited)
        return self.current

    def start(self, tension: float) -> WinchState:
        """At t = 0 the drum is at rest and holds the tension; the low-pass starts on the
        present error (no kick from a filter that starts at zero)."""
        self.drum = Drum(self.params)
        self.drum.last.torque = self.drum.hold(tension)
        self.integral = 0.0
        self.filtered, self.filtered_rate = tension - self.loop.tension_setpoint, 0.0
        self.speed_limited = False
        return self._state(0.0, tension)

    def speed_command(self, tension: float, dt: float) -> float:
        """The low-pass and the integral over one step with the tension held.

        Substeps h <= 0.05 / omega_f (semi-implicit Euler on the low-pass); the integral is
        clamped where the command is u_max (anti-windup: it leaves the limit as soon as the
        filtered error changes sign).
        """
        loop = self.loop
        error = tension - loop.tension_setpoint
        n = max(1, math.ceil(dt * loop.rolloff / 0.05))
        h = dt / n
        wf, zf = loop.rolloff, loop.damping
        bound = loop.max_speed / loop.integral_gain  # the integral of u_cmd = u_max
        filtered, rate, integral = self.filtered, self.filtered_rate, self.integral
        for _ in range(n):
            rate += h * (wf * wf * (error - filtered) - 2.0 * zf * wf * rate)
            filtered += h * rate
            integral = max(-bound, min(bound, integral + h * filtered))
        self.filtered, self.filtered_rate, self.integral = filtered, rate, integral
        command = loop.integral_gain * integral
        self.speed_limited = abs(integral) >= bound
        return max(-loop.max_speed, min(loop.max_speed, command))

    def advance(self, time: float, tension: float, dt: float) -> WinchState:
        self.drum.advance(self.speed_command(tension, dt), tension, dt)
        return self._state(time, tension)

    def save_state(self) -> dict[str, Any]:
        return {
            "drum": self.drum.save_state(),
            "integral": self.integral,
            "filtered": self.filtered,
            "filtered_rate": self.filtered_rate,
            "speed_limited": self.speed_limited,
            "state": self.current.saved(),
        }

    def restore_state(self, saved: dict[str, Any]) -> WinchState:
        self.drum.restore_state(saved["drum"])
        self.integral = float(saved["integral"])
        self.filtered = float(saved["filtered"])
        self.filtered_rate = float(saved["filtered_rate"])
        self.speed_limited = bool(saved["speed_limited"])
        self.current = WinchState.from_saved(saved["state"])
        return self.current
