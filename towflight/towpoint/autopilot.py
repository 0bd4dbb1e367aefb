"""The towing aircraft's autopilot: it flies the speed, turn-rate and climb-rate schedules.

Four loops, each run once per JSBSim step (a discrete-time controller at the flight model's rate):

- Speed hold: airspeed error -> throttle, proportional-integral (PI).
- Altitude and climb-rate hold: the altitude reference integrates the climb-rate schedule
  exactly (``Schedule.integral``); the climb-rate demand is the schedule plus a proportional
  correction towards that reference, and the climb-rate error drives the elevator through a PI
  law, with pitch-rate feedback for damping.
- Turn-rate hold: the rate demand is the schedule; on straight legs (zero commanded rate)
  plus a proportional correction towards a ground-track reference that integrates the
  schedule, so that after a turn the aircraft settles on the commanded heading, the roll-in
  and roll-out lags made up. A coordinated turn at rate w and true
  airspeed V needs the bank angle atan(w V / g). That bank angle, plus a slow integral
  correction on the measured turn rate, is the bank demand; the bank command follows it at a
  bounded roll rate (12 deg/s by default), so a step in the commanded turn rate is flown as a
  pilot or a real autopilot would: a roll-in of a few seconds, not an instantaneous bank.
  Bank error and roll rate -> aileron.
- Turn coordination: sideslip -> rudder, PI, so the turn stays balanced (sideslip near zero).

Sign conventions are JSBSim's normalised controls as used by its bundled jets: positive elevator
pitches the nose down, positive aileron rolls right, positive rudder yaws the nose left.
Positive turn rate turns right (towards +y of the fixed frame), positive climb rate climbs.

The controller has no dependence on JSBSim: it maps ``FlightMeasurement`` to
``ControlCommands``, so it can be tested or reused with another flight model. The loops'
arithmetic is compiled (``autopilot_kernel.py``): at 120 Hz, as Python scalar code, it cost
about as much as JSBSim's own step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from towflight.schedule import Schedule
from towflight.towpoint import autopilot_kernel as kernel
from towflight.towpoint.autopilot_kernel import STANDARD_GRAVITY

__all__ = [
    "STANDARD_GRAVITY",
    "Autopilot",
    "AutopilotGains",
    "ControlCommands",
    "FlightMeasurement",
    "SATURATION_LIMITS",
    "Saturation",
    "SaturationLog",
]


@dataclass(frozen=True)
class AutopilotGains:
    """Loop gains and limits. Controls are normalised (-1..1, throttle 0..1).

    The defaults were tuned on the learjet35 model (7 t) at 150 m/s and 3000 m with a 1 kN tow
    force: a 0.0748 rad/s level turn is flown with the altitude within 1 m and the radius within
    0.1 %, a 5 m/s climb with the altitude within 3.3 m of the reference (the lag behind a
    step), 0.03 m after 30 s. They act on normalised controls; other aircraft may need their
    own (``jsbsim_aircraft.GAINS_FOR_AIRCRAFT``): with these, the bundled global5000's pitch
    loop oscillates in a climb. The surface gains were tuned with +-20 deg of elevator, +-15 of
    aileron and +-20 of rudder; with the type certificate's travel (16 up, 18, 30 deg) they are
    scaled by 20/16, 15/18 and 20/30, so each asks for the same deflection per error as tuned
    (without the scaling the turn's altitude error doubles: 2.5 m against 1.2 m). The roll
    loop's bank and roll-rate gains were then raised (1.25 -> 2.0, 0.33 -> 0.8) for the roll
    inertia with the fuel in the tip tanks (2.9 times the earlier one): with the scaled gains
    alone the roll-in to the 49 deg bank overshoots by 6.2 deg and the tow point's lateral
    acceleration peaks at 15.0 m/s^2; with these, 3.2 deg and 13.4 m/s^2, as before the
    inertia was corrected (3.1 deg, 13.3 m/s^2), the roll-in time unchanged (4.2 s to 90 %).
    """

    speed_p: float = 0.10  # throttle per m/s of airspeed error
    speed_i: float = 0.02  # throttle per (m/s s)
    altitude_p: float = 0.25  # m/s of climb-rate demand per m of altitude error
    climb_rate_correction_limit: float = 5.0  # m/s, bound on the altitude correction
    climb_p: float = 0.0375  # elevator per m/s of climb-rate error
    climb_i: float = 0.01875  # elevator per (m/s s)
    pitch_rate_damping: float = 0.5  # elevator per rad/s of pitch attitude rate
    # elevator (nose up) per unit of 1/cos(bank) - 1, the extra load factor of a level turn:
    # a feedforward so the altitude does not sag while the integrator finds the turn's trim
    turn_compensation: float = 0.1875
    turn_rate_i: float = 2.0  # rad of bank per (rad/s s) of turn-rate error
    # straight legs: rad/s of turn-rate demand per rad of ground-track error. The track
    # reference integrates the turn-rate schedule, so after a turn the aircraft settles on the
    # commanded heading despite the roll-in and roll-out lags (10 s time constant, bounded)
    track_p: float = 0.1
    track_rate_limit_rad_s: float = 0.03
    bank_limit_rad: float = math.radians(60.0)
    roll_rate_limit_rad_s: float = math.radians(12.0)  # bound on the bank command's rate
    bank_p: float = 2.0  # aileron per rad of bank error
    bank_i: float = 0.25  # aileron per (rad s)
    roll_rate_damping: float = 0.8  # aileron per rad/s of roll rate
    sideslip_p: float = 4.0 / 3.0  # rudder per rad of sideslip
    sideslip_i: float = 4.0 / 3.0  # rudder per (rad s)


@dataclass(frozen=True)
class FlightMeasurement:
    """What the autopilot senses at one instant (SI units, radians).

    Attributes:
        time: s.
        airspeed_m_s: true airspeed.
        altitude_m: height above sea level.
        climb_rate_m_s: rate of climb (minus the down velocity).
        roll_rad: bank angle, positive right wing down.
        roll_rate_rad_s, pitch_rate_rad_s, yaw_rate_rad_s: body rates p, q and r.
        turn_rate_rad_s: rate of change of heading, positive turning right.
        sideslip_rad: beta, positive with the relative wind from the right.
        track_rad: ground-track angle from the start's heading, positive right; None leaves
            the heading unheld (only the turn rate is flown).
    """

    time: float
    airspeed_m_s: float
    altitude_m: float
    climb_rate_m_s: float
    roll_rad: float
    roll_rate_rad_s: float
    pitch_rate_rad_s: float
    yaw_rate_rad_s: float
    turn_rate_rad_s: float
    sideslip_rad: float
    track_rad: float | None = None


@dataclass(frozen=True)
class ControlCommands:
    """Normalised control commands: throttle 0..1, the surfaces -1..1."""

    throttle: float
    elevator: float
    aileron: float
    rudder: float


#: what each saturation means, by the name the log uses
SATURATION_LIMITS = {
    "throttle_full": "throttle at full (1): the speed loop asks for more thrust than there is",
    "throttle_idle": "throttle at idle (0): the speed loop asks for less thrust than idle",
    "elevator": "elevator at its stop (|command| = 1)",
    "aileron": "aileron at its stop (|command| = 1)",
    "rudder": "rudder at its stop (|command| = 1)",
    "bank": "bank demand at bank_limit_rad",
    "bank_correction": "turn-rate integral (bank correction) at its +-0.2 rad bound",
    "climb_rate_correction": "altitude correction at climb_rate_correction_limit",
}


@dataclass
class Saturation:
    """One interval during which a limit of the autopilot was reached.

    Attributes:
        limit: a key of ``SATURATION_LIMITS``.
        start_s, end_s: when it began and ended (end None: still saturated at the last step).
    """

    limit: str
    start_s: float
    end_s: float | None = None

    def as_dict(self) -> dict[str, object]:
        return {"limit": self.limit, "start_s": self.start_s, "end_s": self.end_s}

    def describe(self) -> str:
        end = "the end" if self.end_s is None else f"{self.end_s:g} s"
        return f"{SATURATION_LIMITS[self.limit]}, from {self.start_s:g} s to {end}"


class SaturationLog:
    """The intervals during which each autopilot limit was active (one entry per interval)."""

    def __init__(self) -> None:
        self.intervals: list[Saturation] = []
        self._open: dict[str, Saturation] = {}

    def note(self, time: float, limit: str, active: bool) -> None:
        if active and limit not in self._open:
            entry = Saturation(limit, round(time, 9))
            self._open[limit] = entry
            self.intervals.append(entry)
        elif not active and limit in self._open:
            self._open.pop(limit).end_s = round(time, 9)


class Autopilot:
    """Flies three schedules of time: airspeed, turn rate and climb rate.

    Call ``reset`` once at the trimmed start (bumpless transfer: the integrators start at the
    trimmed control positions), then ``update`` once per flight-model step. The loops run in
    ``autopilot_kernel.autopilot_step`` (compiled) on this object's ``state`` and ``program``
    arrays; a flight model calling it at its own rate may call the kernel directly and hand
    the changed saturation bits to ``note_saturations``.
    """

    def __init__(
        self,
        speed_m_s: Schedule,
        turn_rate_rad_s: Schedule,
        climb_rate_m_s: Schedule,
        gains: AutopilotGains | None = None,
    ) -> None:
        self.speed_m_s = speed_m_s
        self.turn_rate_rad_s = turn_rate_rad_s
        self.climb_rate_m_s = climb_rate_m_s
        self.gains = gains or AutopilotGains()
        self.program = kernel.pack_program(self.gains, speed_m_s, climb_rate_m_s, turn_rate_rad_s)
        self.state = np.zeros(kernel.STATE_SIZE)
        self.saturation = SaturationLog()

    @property
    def altitude_reference_m(self) -> float:
        """The altitude the climb loop holds: the start's plus the climb-rate schedule's
        integral."""
        return float(self.state[kernel.S_ALTITUDE_REFERENCE])

    @property
    def track_reference_rad(self) -> float:
        """The ground track the straight legs hold: the turn-rate schedule's integral."""
        return float(self.state[kernel.S_TRACK_REFERENCE])

    @property
    def bank_command_rad(self) -> float:
        """The bank command, following the bank demand at the bounded roll rate."""
        return float(self.state[kernel.S_BANK_COMMAND])

    def reset(
        self,
        time: float,
        altitude_m: float,
        trim: ControlCommands,
        roll_rad: float,
        track_rad: float = 0.0,
    ) -> None:
        """Start at ``time`` from a trimmed state with the trimmed controls ``trim``."""
        state = self.state
        state[:] = 0.0
        state[kernel.S_TIME] = time
        state[kernel.S_ALTITUDE_REFERENCE] = altitude_m
        state[kernel.S_TRACK_REFERENCE] = track_rad
        state[kernel.S_BANK_COMMAND] = roll_rad
        state[kernel.S_THROTTLE_INTEGRAL] = trim.throttle
        state[kernel.S_ELEVATOR_INTEGRAL] = trim.elevator
        state[kernel.S_AILERON_INTEGRAL] = trim.aileron
        state[kernel.S_RUDDER_INTEGRAL] = trim.rudder
        # the trimmed start is straight: its bank (non-zero under a one-sided pull, e.g. an
        # underwing tow point) is the bank correction to start from, so that the transfer is
        # bumpless laterally too
        state[kernel.S_BANK_CORRECTION] = roll_rad
        self.saturation = SaturationLog()

    def update(self, m: FlightMeasurement) -> ControlCommands:
        """The commands to hold until the next call (at ``m.time``)."""
        return ControlCommands(
            *self.update_values(
                m.time,
                m.airspeed_m_s,
                m.altitude_m,
                m.climb_rate_m_s,
                m.roll_rad,
                m.roll_rate_rad_s,
                m.pitch_rate_rad_s,
                m.yaw_rate_rad_s,
                m.turn_rate_rad_s,
                m.sideslip_rad,
                m.track_rad,
            )
        )

    def update_values(
        self,
        time: float,
        airspeed_m_s: float,
        altitude_m: float,
        climb_rate_m_s: float,
        roll_rad: float,
        roll_rate_rad_s: float,
        pitch_rate_rad_s: float,
        yaw_rate_rad_s: float,
        turn_rate_rad_s: float,
        sideslip_rad: float,
        track_rad: float | None = None,
    ) -> tuple[float, float, float, float]:
        """``update`` without the two dataclasses: the measurement as ``FlightMeasurement``'s
        fields in order, the commands as (throttle, elevator, aileron, rudder)."""
        throttle, elevator, aileron, rudder, changed = kernel.autopilot_step(
            self.state,
            self.program,
            float(time),
            float(airspeed_m_s),
            float(altitude_m),
            float(climb_rate_m_s),
            float(roll_rad),
            float(roll_rate_rad_s),
            float(pitch_rate_rad_s),
            float(yaw_rate_rad_s),
            float(turn_rate_rad_s),
            float(sideslip_rad),
            0.0 if track_rad is None else float(track_rad),
            track_rad is not None,
        )
        if changed:
            self.note_saturations(time, changed)
        return throttle, elevator, aileron, rudder

    def note_saturations(self, time: float, changed: int) -> None:
        """Log the limits whose bits (``autopilot_kernel.SATURATION_BITS``) changed at
        ``time``, as the kernel returned them."""
        active = int(self.state[kernel.S_SATURATED])
        for bit, limit in enumerate(kernel.SATURATION_BITS):
            if changed >> bit & 1:
                self.saturation.note(time, limit, bool(active >> bit & 1))
