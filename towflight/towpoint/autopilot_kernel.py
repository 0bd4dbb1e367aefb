"""The autopilot's step compiled: the four loops of ``autopilot.py`` on a small state array.

The flight model runs the autopilot before each of its steps (120 Hz for learjet35: 12 times a
0.1 s cable step), where the loops as Python scalar code cost about as much as JSBSim's own
step. Here they are one numba kernel (``cache=True``, as cable/kernels.py) on

- ``state``: the controller's memory (``S_*`` below): the last call's time, the altitude and
  ground-track references, the bank command, the four control integrators, the bank correction
  and the saturation flags of the last call;
- ``program``: what does not change during a flight: the gains (``G_*``, in
  ``AutopilotGains``' field order) and the three schedules (speed, climb rate, turn rate),
  each packed by ``pack_schedule`` with its antiderivative at the breakpoints.

The arithmetic is that of the loops as they were written in Python, operation by operation
(numba keeps IEEE order without ``fastmath``), so the commands are the same floats; the
schedules are evaluated here as ``Schedule.__call__`` and ``Schedule.integral`` evaluate them
(linear or half-cosine pieces, constant outside the breakpoints, right-continuous at a jump).
``math.remainder`` has no numba implementation: ``ieee_remainder`` is CPython's algorithm
(exact: every operation in it is).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from towflight.schedule import Schedule
from towflight.schedule_kernels import integral as schedule_integral
from towflight.schedule_kernels import value as schedule_value

STANDARD_GRAVITY = 9.80665  # m/s^2

# ----------------------------------------------------------------------------- state layout
S_TIME = 0  # time of the last call, s
S_ALTITUDE_REFERENCE = 1  # m: integrates the climb-rate schedule
S_TRACK_REFERENCE = 2  # rad: integrates the turn-rate schedule
S_BANK_COMMAND = 3  # rad: follows the bank demand at a bounded roll rate
S_THROTTLE_INTEGRAL = 4
S_ELEVATOR_INTEGRAL = 5
S_AILERON_INTEGRAL = 6
S_RUDDER_INTEGRAL = 7
S_BANK_CORRECTION = 8  # rad: the turn-rate loop's integral
S_SATURATED = 9  # the SATURATION_BITS active at the last call, as a float
STATE_SIZE = 10

#: the saturation flags' bits, in the order in which the loops test them (so that two limits
#: reached at the same step are logged in that order)
SATURATION_BITS = (
    "climb_rate_correction",
    "bank",
    "bank_correction",
    "throttle_full",
    "throttle_idle",
    "elevator",
    "aileron",
    "rudder",
)

# ---------------------------------------------------------------------------- program layout
# the gains, packed by name (GAIN_FIELDS: AutopilotGains' fields)
G_SPEED_P = 0
G_SPEED_I = 1
G_ALTITUDE_P = 2
G_CLIMB_RATE_CORRECTION_LIMIT = 3
G_CLIMB_P = 4
G_CLIMB_I = 5
G_PITCH_RATE_DAMPING = 6
G_TURN_COMPENSATION = 7
G_TURN_RATE_I = 8
G_TRACK_P = 9
G_TRACK_RATE_LIMIT = 10
G_BANK_LIMIT = 11
G_ROLL_RATE_LIMIT = 12
G_BANK_P = 13
G_BANK_I = 14
G_ROLL_RATE_DAMPING = 15
G_SIDESLIP_P = 16
G_SIDESLIP_I = 17
GAIN_COUNT = 18
GAIN_FIELDS = (
    "speed_p",
    "speed_i",
    "altitude_p",
    "climb_rate_correction_limit",
    "climb_p",
    "climb_i",
    "pitch_rate_damping",
    "turn_compensation",
    "turn_rate_i",
    "track_p",
    "track_rate_limit_rad_s",
    "bank_limit_rad",
    "roll_rate_limit_rad_s",
    "bank_p",
    "bank_i",
    "roll_rate_damping",
    "sideslip_p",
    "sideslip_i",
)
# then where each schedule's block starts
P_SPEED = GAIN_COUNT
P_CLIMB_RATE = GAIN_COUNT + 1
P_TURN_RATE = GAIN_COUNT + 2
_HEADER = GAIN_COUNT + 3


def pack_schedule(schedule: Schedule) -> np.ndarray:
    """A schedule as the kernel reads it: ``Schedule.block`` (towflight/schedule_kernels.py)."""
    return schedule.block


def pack_program(
    gains: object, speed: Schedule, climb_rate: Schedule, turn_rate: Schedule
) -> np.ndarray:
    """The kernel's program: ``gains`` (an ``AutopilotGains``) and the three schedules."""
    gain_values = [float(getattr(gains, name)) for name in GAIN_FIELDS]
    blocks = [pack_schedule(s) for s in (speed, climb_rate, turn_rate)]
    starts = []
    offset = _HEADER
    for block in blocks:
        starts.append(float(offset))
        offset += block.size
    return np.concatenate([np.array(gain_values + starts), *blocks])


# --------------------------------------------------------------------------------- helpers
@njit(cache=True)
def clip(value: float, low: float, high: float) -> float:
    """min(max(value, low), high) for low <= high, the same float in every case (NaN and
    signed zeros included)."""
    return low if low > value else (high if high < value else value)


@njit(cache=True)
def ieee_remainder(x: float, y: float) -> float:
    """``math.remainder(x, y)``: x - n y with n the integer nearest x / y (ties to even);
    CPython's algorithm, whose operations are all exact."""
    if math.isnan(x):
        return x
    if math.isnan(y):
        return y
    if math.isinf(x) or y == 0.0:  # CPython raises ValueError here
        return math.nan
    if math.isinf(y):
        return x
    absx = abs(x)
    absy = abs(y)
    m = np.fmod(absx, absy)
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:  # half-way: the nearest even multiple decides
        r = m - 2.0 * np.fmod(0.5 * (absx - m), absy)
    return math.copysign(1.0, x) * r


# ------------------------------------------------------------------------------ the step
@njit(cache=True)
def autopilot_step(
    state: np.ndarray,
    program: np.ndarray,
    time: float,
    airspeed: float,
    altitude: float,
    climb_rate: float,
    roll: float,
    roll_rate: float,
    pitch_rate: float,
    yaw_rate: float,
    turn_rate: float,
    sideslip: float,
    track: float,
    hold_track: bool,
) -> tuple[float, float, float, float, int]:
    """One autopilot call at ``time`` (s, SI units, radians; see ``FlightMeasurement``).

    Returns the commands (throttle 0..1, elevator, aileron, rudder -1..1) and the saturation
    bits that changed since the last call (``SATURATION_BITS``); ``state`` is updated.
    ``hold_track`` False leaves the heading unheld (``FlightMeasurement.track_rad`` None).
    """
    g = program
    dt = time - state[S_TIME]
    state[S_TIME] = time
    start = time - dt  # not always the last call's time to the bit: as Schedule.integral had it
    state[S_ALTITUDE_REFERENCE] += schedule_integral(program, int(g[P_CLIMB_RATE]), start, time)
    state[S_TRACK_REFERENCE] += schedule_integral(program, int(g[P_TURN_RATE]), start, time)
    saturated = 0

    # speed hold: airspeed error -> throttle, PI, with conditional integration (anti-windup:
    # no winding up while the throttle is at a stop and the error pushes further into it)
    error = schedule_value(program, int(g[P_SPEED]), time) - airspeed
    unclipped = state[S_THROTTLE_INTEGRAL] + g[G_SPEED_P] * error
    if 0.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
        state[S_THROTTLE_INTEGRAL] += g[G_SPEED_I] * error * dt
    throttle = clip(state[S_THROTTLE_INTEGRAL] + g[G_SPEED_P] * error, 0.0, 1.0)

    # altitude and climb-rate hold -> elevator
    correction = g[G_ALTITUDE_P] * (state[S_ALTITUDE_REFERENCE] - altitude)
    limit = g[G_CLIMB_RATE_CORRECTION_LIMIT]
    if abs(correction) > limit:
        saturated |= 1 << 0
    demand = schedule_value(program, int(g[P_CLIMB_RATE]), time) + clip(correction, -limit, limit)
    error = demand - climb_rate
    # damp the rate of the pitch attitude, q cos(phi) - r sin(phi), not the body rate q: in a
    # steady banked turn q = w sin(phi) is not zero, and damping it would bias the elevator
    # nose down just when the turn needs more lift
    cos_roll = math.cos(roll)
    pitch_attitude_rate = pitch_rate * cos_roll - yaw_rate * math.sin(roll)
    # a level turn's extra load factor 1/cos(bank) - 1 (bank bounded at 60 deg) as a
    # feedforward; more climb needs nose up, i.e. negative elevator
    extra_load = 1.0 / (0.5 if cos_roll < 0.5 else cos_roll) - 1.0
    proportional = (
        -g[G_CLIMB_P] * error
        + g[G_PITCH_RATE_DAMPING] * pitch_attitude_rate
        - g[G_TURN_COMPENSATION] * extra_load
    )
    unclipped = state[S_ELEVATOR_INTEGRAL] + proportional
    if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) == (error > 0.0):
        state[S_ELEVATOR_INTEGRAL] -= g[G_CLIMB_I] * error * dt
    elevator = clip(state[S_ELEVATOR_INTEGRAL] + proportional, -1.0, 1.0)

    # turn-rate hold -> bank command -> aileron
    commanded_rate = schedule_value(program, int(g[P_TURN_RATE]), time)
    if hold_track and commanded_rate == 0.0:
        # heading hold on the straight legs only: in a turn the commanded rate is flown as
        # such (its radius), and the lag of the roll-in is made up once straight again
        track_error = ieee_remainder(state[S_TRACK_REFERENCE] - track, 2.0 * math.pi)
        limit = g[G_TRACK_RATE_LIMIT]
        commanded_rate += clip(g[G_TRACK_P] * track_error, -limit, limit)
    speed = 1.0 if airspeed < 1.0 else airspeed
    # a coordinated turn at rate w and airspeed V banks atan(w V / g)
    coordinated_bank = math.atan(commanded_rate * speed / STANDARD_GRAVITY)
    wanted = coordinated_bank + state[S_BANK_CORRECTION]
    bank_limit = g[G_BANK_LIMIT]
    if abs(wanted) > bank_limit:
        saturated |= 1 << 1
    target = clip(wanted, -bank_limit, bank_limit)
    step = g[G_ROLL_RATE_LIMIT] * dt
    rate_limited = abs(target - state[S_BANK_COMMAND]) > step
    state[S_BANK_COMMAND] += clip(target - state[S_BANK_COMMAND], -step, step)
    # the turn-rate integral trims out what the coordinated-turn formula misses (tow force,
    # sideslip, climb); it is held during the roll-in, when the turn rate lags by design
    if not rate_limited:
        state[S_BANK_CORRECTION] += g[G_TURN_RATE_I] * (commanded_rate - turn_rate) * dt
        state[S_BANK_CORRECTION] = clip(state[S_BANK_CORRECTION], -0.2, 0.2)
    if abs(state[S_BANK_CORRECTION]) >= 0.2:
        saturated |= 1 << 2
    error = state[S_BANK_COMMAND] - roll
    proportional = g[G_BANK_P] * error - g[G_ROLL_RATE_DAMPING] * roll_rate
    unclipped = state[S_AILERON_INTEGRAL] + proportional
    if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
        state[S_AILERON_INTEGRAL] += g[G_BANK_I] * error * dt
    aileron = clip(state[S_AILERON_INTEGRAL] + proportional, -1.0, 1.0)

    # turn coordination: positive sideslip (wind from the right) is cancelled by yawing
    # right, i.e. negative rudder
    error = -sideslip
    unclipped = state[S_RUDDER_INTEGRAL] + g[G_SIDESLIP_P] * error
    if -1.0 < unclipped < 1.0 or (unclipped >= 1.0) != (error > 0.0):
        state[S_RUDDER_INTEGRAL] += g[G_SIDESLIP_I] * error * dt
    rudder = clip(state[S_RUDDER_INTEGRAL] + g[G_SIDESLIP_P] * error, -1.0, 1.0)

    if throttle >= 1.0:
        saturated |= 1 << 3
    if throttle <= 0.0:
        saturated |= 1 << 4
    if abs(elevator) >= 1.0:
        saturated |= 1 << 5
    if abs(aileron) >= 1.0:
        saturated |= 1 << 6
    if abs(rudder) >= 1.0:
        saturated |= 1 << 7
    changed = saturated ^ int(state[S_SATURATED])
    state[S_SATURATED] = float(saturated)
    return throttle, elevator, aileron, rudder, changed
