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
``ControlCommands``, so it can be tested or reused with another flight model.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from towflight.schedule import Schedule

STANDARD_GRAVITY = 9.80665  # m/s^2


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


def _clip(value: float, low: float, high: float) -> float:
    """min(max(value, low), high) for low <= high, the same float in every case (NaN and
    signed zeros included); measured 0.3 us a call here against 1.8 us for the builtins."""
    return low if low > value else (high if high < value else value)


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
    trimmed control positions), then ``update`` once per flight-model step.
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
        # evaluated once per flight-model step: the constant ones without a range test, the
        # two integrals reusing the previous step's antiderivative
        self._speed = _schedule_function(speed_m_s)
        self._climb_rate = _schedule_function(climb_rate_m_s)
        self._turn_rate = _schedule_function(turn_rate_rad_s)
        self._climb_integral = _RunningIntegral(climb_rate_m_s)
        self._track_integral = _RunningIntegral(turn_rate_rad_s)
        self._time = 0.0
        self.altitude_reference_m = 0.0
        self.bank_command_rad = 0.0
        self._throttle_integral = 0.0
        self._elevator_integral = 0.0
        self._aileron_integral = 0.0
        self._rudder_integral = 0.0
        self._bank_correction = 0.0
        self.track_reference_rad = 0.0
        self.saturation = SaturationLog()

    def reset(
        self,
        time: float,
        altitude_m: float,
        trim: ControlCommands,
        roll_rad: float,
        track_rad: float = 0.0,
    ) -> None:
        """Start at ``time`` from a trimmed state with the trimmed controls ``trim``."""
        self._time = time
        self.altitude_reference_m = altitude_m
        self.track_reference_rad = track_rad
        self.bank_command_rad = roll_rad
        self._throttle_integral = trim.throttle
        self._elevator_integral = trim.elevator
        self._aileron_integral = trim.aileron
        self._rudder_integral = trim.rudder
        # the trimmed start is straight: its bank (non-zero under a one-sided pull, e.g. an
        # underwing tow point) is the bank correction to start from, so that the transfer is
        # bumpless laterally too
        self._bank_correction = roll_rad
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
        fields in order, the commands as (throttle, elevator, aileron, rudder).

        The flight model calls this once per step (120 Hz), where building the dataclasses
        and reading them back cost a fifth of the controller's time.
        """
        g = self.gains
        dt = time - self._time
        self._time = time
        # the same floats as Schedule.integral(time - dt, time), the antiderivative at the
        # start of the interval reused from the previous call (see _RunningIntegral)
        self.altitude_reference_m += self._climb_integral.over(time - dt, time)
        self.track_reference_rad += self._track_integral.over(time - dt, time)

        throttle = self._speed_loop(time, airspeed_m_s, dt, g)
        elevator = self._climb_loop(
            time, altitude_m, climb_rate_m_s, roll_rad, pitch_rate_rad_s, yaw_rate_rad_s, dt, g
        )
        aileron = self._roll_loop(
            time, airspeed_m_s, roll_rad, roll_rate_rad_s, turn_rate_rad_s, track_rad, dt, g
        )
        rudder = self._sideslip_loop(sideslip_rad, dt, g)
        log = self.saturation
        log.note(time, "throttle_full", throttle >= 1.0)
        log.note(time, "throttle_idle", throttle <= 0.0)
        log.note(time, "elevator", abs(elevator) >= 1.0)
        log.note(time, "aileron", abs(aileron) >= 1.0)
        log.note(time, "rudder", abs(rudder) >= 1.0)
        return throttle, elevator, aileron, rudder

    def _speed_loop(self, time: float, airspeed: float, dt: float, g: AutopilotGains) -> float:
        error = self._speed(time) - airspeed
        unclipped = self._throttle_integral + g.speed_p * error
        # conditional integration: stop winding up while the throttle is at a stop and the
        # error pushes further into it (anti-windup)
        if 0.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
            self._throttle_integral += g.speed_i * error * dt
        return _clip(self._throttle_integral + g.speed_p * error, 0.0, 1.0)

    def _climb_loop(
        self,
        time: float,
        altitude: float,
        climb_rate: float,
        roll: float,
        pitch_rate: float,
        yaw_rate: float,
        dt: float,
        g: AutopilotGains,
    ) -> float:
        correction = g.altitude_p * (self.altitude_reference_m - altitude)
        limit = g.climb_rate_correction_limit
        self.saturation.note(time, "climb_rate_correction", abs(correction) > limit)
        demand = self._climb_rate(time) + _clip(correction, -limit, limit)
        error = demand - climb_rate
        # damp the rate of the pitch attitude, q cos(phi) - r sin(phi), rather than the body rate
        # q: in a steady banked turn q = w sin(phi) is not zero, and damping it would bias the
        # elevator nose down just when the turn needs more lift
        cos_roll = math.cos(roll)
        pitch_attitude_rate = pitch_rate * cos_roll - yaw_rate * math.sin(roll)
        # more climb needs nose up, i.e. negative elevator
        extra_load = 1.0 / (0.5 if cos_roll < 0.5 else cos_roll) - 1.0  # max(cos, 0.5)
        proportional = (
            -g.climb_p * error
            + g.pitch_rate_damping * pitch_attitude_rate
            - g.turn_compensation * extra_load
        )
        unclipped = self._elevator_integral + proportional
        if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) == (error > 0.0):
            self._elevator_integral -= g.climb_i * error * dt
        return _clip(self._elevator_integral + proportional, -1.0, 1.0)

    def _roll_loop(
        self,
        time: float,
        airspeed: float,
        roll: float,
        roll_rate: float,
        turn_rate: float,
        track: float | None,
        dt: float,
        g: AutopilotGains,
    ) -> float:
        commanded_rate = self._turn_rate(time)
        if track is not None and commanded_rate == 0.0:
            # heading hold on the straight legs only: in a turn the commanded rate is flown
            # as such (its radius), and the lag of the roll-in is made up once straight again
            track_error = math.remainder(self.track_reference_rad - track, 2.0 * math.pi)
            limit = g.track_rate_limit_rad_s
            commanded_rate += _clip(g.track_p * track_error, -limit, limit)
        speed = 1.0 if airspeed < 1.0 else airspeed  # max(airspeed, 1.0)
        coordinated_bank = math.atan(commanded_rate * speed / STANDARD_GRAVITY)
        wanted = coordinated_bank + self._bank_correction
        bank_limit = g.bank_limit_rad
        self.saturation.note(time, "bank", abs(wanted) > bank_limit)
        target = _clip(wanted, -bank_limit, bank_limit)
        step = g.roll_rate_limit_rad_s * dt
        rate_limited = abs(target - self.bank_command_rad) > step
        self.bank_command_rad += _clip(target - self.bank_command_rad, -step, step)
        # the turn-rate integral trims out what the coordinated-turn formula misses (tow force,
        # sideslip, climb); it is held during the roll-in, when the turn rate lags by design
        if not rate_limited:
            self._bank_correction += g.turn_rate_i * (commanded_rate - turn_rate) * dt
            self._bank_correction = _clip(self._bank_correction, -0.2, 0.2)
        self.saturation.note(time, "bank_correction", abs(self._bank_correction) >= 0.2)

        error = self.bank_command_rad - roll
        proportional = g.bank_p * error - g.roll_rate_damping * roll_rate
        unclipped = self._aileron_integral + proportional
        if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
            self._aileron_integral += g.bank_i * error * dt
        return _clip(self._aileron_integral + proportional, -1.0, 1.0)

    def _sideslip_loop(self, sideslip: float, dt: float, g: AutopilotGains) -> float:
        # positive sideslip (wind from the right) is cancelled by yawing right: negative rudder
        error = -sideslip
        unclipped = self._rudder_integral + g.sideslip_p * error
        if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
            self._rudder_integral += g.sideslip_i * error * dt
        return _clip(self._rudder_integral + g.sideslip_p * error, -1.0, 1.0)


def _schedule_function(schedule: Schedule) -> Callable[[float], float]:
    """The schedule as a function of time; a constant one (every value the same float, sign
    of zero included) as a function returning it, without the schedule's range tests."""
    value = schedule.values[0]
    if len({v.hex() for v in map(float, schedule.values)}) == 1:
        return lambda _time: value
    return schedule


class _RunningIntegral:
    """The integral of a schedule over consecutive intervals, as ``Schedule.integral`` gives it
    (the difference of two antiderivatives), the antiderivative at an interval's end kept for
    the next interval's start: the same floats, one antiderivative a call instead of two."""

    def __init__(self, schedule: Schedule) -> None:
        # Schedule.antiderivative(t) is _from_first_breakpoint(t) - _from_first_breakpoint(0),
        # the second one looked up in the schedule's cache each call: here it is kept
        self._from_first_breakpoint = schedule._from_first_breakpoint
        self._at_zero = schedule._from_first_breakpoint(0.0)
        self._end: float | None = None
        self._at_end = 0.0

    def over(self, start: float, end: float) -> float:
        if start == self._end:
            at_start = self._at_end
        else:
            at_start = self._from_first_breakpoint(start) - self._at_zero
        at_end = self._from_first_breakpoint(end) - self._at_zero
        self._end, self._at_end = end, at_end
        return at_end - at_start
