"""The drum, its motor, its slip clutch and its speed controller (docs/winch.md).

The drum with its wound cable is one rotating mass (the motor's inertia is lumped into it):

    J d(omega)/dt = T r - tau - c omega,        u_c = omega r,

with T the tension at the aircraft end, r the drum radius, tau the holding torque the motor
transmits through the slip clutch (positive resists payout) and c a viscous bearing
friction. In the cable's speed, with the equivalent mass M = J / r^2:

    M du_c/dt = T - tau / r - (c / r^2) u_c.

The speed controller follows a reference u_ref that moves towards the command at no more
than the acceleration limit a_max, with the reference's acceleration and the measured
tension fed forward and a PI loop on the speed error e = u_ref - u_c:

    a_d = clip(du_ref/dt + 2 zeta omega_n e + omega_n^2 integral(e), -a_max, a_max),
    tau = clip(T r - c omega - J a_d / r, -tau_max, tau_max), then clip(tau, -T_max r, T_max r).

Where nothing saturates the error obeys e'' + 2 zeta omega_n e' + omega_n^2 e = 0 (the
closed loop's natural frequency omega_n and damping zeta are the gains); a step command
ramps u_c at exactly a_max; the motor's torque limit tau_max caps the acceleration below
a_max; and above the clutch capacity T_max r the clutch slips and the cable drags the drum
out until the tension falls back to T_max. The integral is frozen while anything saturates
(anti-windup). The drum is integrated in substeps of at most 0.05 / omega_n with the
tension held (explicit Euler, exact for a constant acceleration).

With a jerk limit j_max (``max_jerk``) the reference's acceleration a_ref also changes at no
more than j_max, and it is aimed at the rate that can still be braked to zero within the
remaining speed error e_c = u_cmd - u_ref at that jerk:

    a_target = clip(sign(e_c) sqrt(2 j_max |e_c|), -a_max, a_max),  also within e_c / h,
    da_ref/dt = clip((a_target - a_ref) / h, -j_max, j_max),

so a step or a ramp's corner is rounded over a_max / j_max seconds instead of switching the
acceleration at once (a ramp of rate a is then followed with a lag of a^2 / (2 j_max) in speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from towflight.parameters import check_parameters, non_negative, parameter, positive
from towflight.winch.base import WinchState


@dataclass(frozen=True)
class DrumParameters:
    """Drum, motor, clutch and speed loop; the defaults and their sources are in docs/winch.md.

    Each field carries its unit, meaning and allowed range as metadata
    (``towflight.parameters.parameter``); the drum checks itself against it at construction and
    the scenario layer declares its ``[winch]`` keys from it.

    Raises:
        ModelError: a field outside its range (at construction).
    """

    inertia: float = parameter(
        1.0, "kg m^2", "drum with its wound cable (and the motor), J", check=positive
    )
    radius: float = parameter(
        0.15, "m", "drum radius r (where the cable leaves the drum)", check=positive
    )
    friction: float = parameter(0.0, "N m s/rad", "viscous bearing friction c", check=non_negative)
    motor_torque_limit: float = parameter(
        600.0, "N m", "motor torque limit either way, tau_max", check=positive
    )
    max_acceleration: float = parameter(
        2.0, "m/s^2", "largest |du_c/dt| commanded, a_max", check=positive
    )
    max_tension: float = parameter(
        3000.0,
        "N",
        "the slip clutch (brake) slips above this tension T_max and the cable runs out",
        check=positive,
    )
    speed_loop_frequency: float = parameter(
        10.0, "rad/s", "natural frequency of the drum's speed loop, omega_n", check=positive
    )
    speed_loop_damping: float = parameter(
        0.7, "", "damping ratio of the drum's speed loop, zeta", check=positive
    )
    max_jerk: float = parameter(
        0.0,
        "m/s^3",
        "largest |d^2u_c/dt^2| of the drum's speed reference, j_max",
        check=non_negative,
        note="(rounds a ramp's corners over a_max / j_max s); 0: no limit (the reference's "
        "acceleration switches at once)",
    )

    def __post_init__(self) -> None:
        check_parameters(self)

    @property
    def equivalent_mass(self) -> float:
        """M = J / r^2, kg: the drum's inertia seen by the cable."""
        return self.inertia / self.radius**2

    @property
    def clutch_torque(self) -> float:
        """T_max r, N m: the torque the slip clutch transmits before it slips."""
        return self.max_tension * self.radius

    @property
    def substep(self) -> float:
        """The longest internal step, s (0.05 / omega_n: the PI's Euler error stays small)."""
        return 0.05 / self.speed_loop_frequency


@dataclass
class DrumStep:
    """What one substep did: the holding torque and which limit was active."""

    torque: float
    slipping: bool
    torque_limited: bool


class Drum:
    """The drum's state (speed, reference, integral, paid-out length) and its substep."""

    def __init__(self, params: DrumParameters, speed: float = 0.0) -> None:
        self.params = params
        self.speed = float(speed)  # u_c, m/s
        self.reference = float(speed)  # u_ref, m/s
        self.integral = 0.0  # of the speed error, m
        self.paid_out = 0.0  # m
        self.reference_rate = 0.0  # du_ref/dt, m/s^2 (carried only with a jerk limit)
        self.last = DrumStep(0.0, False, False)

    #: the state a checkpoint saves (floats; the last substep's outcome besides)
    SAVED = ("speed", "reference", "integral", "paid_out", "reference_rate")

    def save_state(self) -> dict[str, float | bool]:
        last = self.last
        return {
            **{name: getattr(self, name) for name in self.SAVED},
            "torque": last.torque,
            "slipping": last.slipping,
            "torque_limited": last.torque_limited,
        }

    def restore_state(self, saved: dict[str, float | bool]) -> None:
        for name in self.SAVED:
            setattr(self, name, float(saved[name]))
        self.last = DrumStep(
            float(saved["torque"]), bool(saved["slipping"]), bool(saved["torque_limited"])
        )

    def hold(self, tension: float) -> float:
        """The holding torque at rest-free steady speed: T r - c omega, N m."""
        p = self.params
        return tension * p.radius - p.friction * self.speed / p.radius

    def advance(self, command: float, tension: float, dt: float) -> DrumStep:
        """Advance by dt (in substeps) towards the commanded speed with the tension held."""
        n = max(1, math.ceil(dt / self.params.substep - 1e-9))
        h = dt / n
        for _ in range(n):
            self.last = self._substep(command, tension, h)
        return self.last

    def _substep(self, command: float, tension: float, h: float) -> DrumStep:
        p = self.params
        r, J, c = p.radius, p.inertia, p.friction
        a_max, wn, zeta = (
            p.max_acceleration,
            p.speed_loop_frequency,
            p.speed_loop_damping,
        )
        if p.max_jerk > 0.0:
            step = self._jerk_limited_step(command, h)
        else:
            step = min(max(command - self.reference, -a_max * h), a_max * h)
        self.reference += step
        error = self.reference - self.speed
        wanted = step / h + 2.0 * zeta * wn * error + wn**2 * self.integral
        accel = min(max(wanted, -a_max), a_max)
        omega = self.speed / r
        needed = tension * r - c * omega - J * accel / r
        torque = min(max(needed, -p.motor_torque_limit), p.motor_torque_limit)
        torque_limited = torque != needed
        clutch = p.clutch_torque
        slipping = abs(torque) > clutch
        torque = min(max(torque, -clutch), clutch)
        if accel == wanted and not torque_limited and not slipping:
            self.integral += error * h  # anti-windup: frozen while a limit is active
        speed_rate = r * (tension * r - torque - c * omega) / J
        new_speed = self.speed + h * speed_rate
        self.paid_out += 0.5 * (self.speed + new_speed) * h
        self.speed = new_speed
        return DrumStep(torque, slipping, torque_limited)

    def _jerk_limited_step(self, command: float, h: float) -> float:
        """The reference's change over a substep under the jerk limit (module docstring)."""
        p = self.params
        a_max, j_max = p.max_acceleration, p.max_jerk
        gap = command - self.reference
        # the rate a whose braking at j_max per substep, a h + (a - j h) h + ... =
        # a^2 / (2 j) + a h / 2, covers the gap (the continuous sqrt(2 j gap), discretised)
        half = 0.5 * j_max * h
        braking = math.sqrt(half * half + 2.0 * j_max * abs(gap)) - half
        target = math.copysign(min(braking, a_max), gap)
        if abs(target * h) > abs(gap):
            target = gap / h  # do not step past the command
        change = min(max(target - self.reference_rate, -j_max * h), j_max * h)
        self.reference_rate += change
        return self.reference_rate * h

    def state(self, time: float, tension: float, speed_limited: bool = False) -> WinchState:
        """The winch's state as the loop sees it, from the drum's speed and its last substep."""
        last = self.last
        return WinchState(
            time=time,
            payout_speed=self.speed,
            paid_out=self.paid_out,
            drum_speed=self.speed / self.params.radius,
            motor_torque=last.torque,
            tension=tension,
            slipping=last.slipping,
            torque_limited=last.torque_limited,
            speed_limited=speed_limited,
        )
