"""The compiled autopilot (towpoint/autopilot_kernel.py): its schedules against ``Schedule`` and
their closed-form integrals, its helpers against the builtins they stand for, and its loops
against analytic responses (a PI loop's ramp and anti-windup, the bank command's rate limit,
the altitude reference of a climb ramp)."""

from __future__ import annotations

import math
import random
from dataclasses import fields

import numpy as np
import pytest

from towflight.schedule import Schedule
from towflight.towpoint import autopilot_kernel as kernel
from towflight.towpoint.autopilot import Autopilot, AutopilotGains, ControlCommands

TURN = Schedule((10.0, 12.0, 93.0, 95.0), (0.0, 0.0748, 0.0748, 0.0), "cosine")
CLIMB = Schedule((0.0, 30.0, 30.0, 60.0), (0.0, 5.0, -2.0, 0.0), "linear")
DT = 1.0 / 120.0


def _same(a: float, b: float) -> bool:
    """Bitwise equal (signed zeros told apart, NaN equal to NaN)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a.hex() == b.hex()


def test_gains_are_packed_by_name() -> None:
    assert tuple(f.name for f in fields(AutopilotGains)) == kernel.GAIN_FIELDS
    gains = AutopilotGains(speed_p=0.125, sideslip_i=0.5, bank_limit_rad=1.0)
    program = kernel.pack_program(gains, CLIMB, CLIMB, TURN)
    assert program[kernel.G_SPEED_P] == 0.125
    assert program[kernel.G_SIDESLIP_I] == 0.5
    assert program[kernel.G_BANK_LIMIT] == 1.0


def test_clip_is_min_of_max_bit_for_bit() -> None:
    values = [-2.0, -1.0, -0.5, -0.0, 0.0, 0.5, 1.0, 2.0, math.nan, math.inf, -math.inf]
    bounds = [(-1.0, 1.0), (0.0, 1.0), (-0.0, 0.0), (0.0, -0.0), (-0.2, 0.2)]
    for value in values:
        for low, high in bounds:
            got = kernel.clip(value, low, high)
            assert _same(got, min(max(value, low), high)), (value, low, high)


def test_ieee_remainder_is_math_remainder_bit_for_bit() -> None:
    two_pi = 2.0 * math.pi
    rng = random.Random(1)
    cases = [0.0, -0.0, math.pi, -math.pi, two_pi, 3 * math.pi, -3 * math.pi, 5e-324, 1e300]
    cases += [rng.uniform(-50.0, 50.0) for _ in range(2000)]
    for x in cases:
        for y in (two_pi, 1.0, 0.5, -two_pi, math.inf):
            assert _same(kernel.ieee_remainder(x, y), math.remainder(x, y)), (x, y)
    # half-way cases: ties go to the even multiple
    assert kernel.ieee_remainder(2.5, 1.0) == 0.5 and kernel.ieee_remainder(3.5, 1.0) == -0.5
    assert math.isnan(kernel.ieee_remainder(math.inf, 1.0))
    assert math.isnan(kernel.ieee_remainder(1.0, 0.0))


@pytest.mark.parametrize(
    "schedule",
    [TURN, CLIMB, Schedule.constant(150.0), Schedule((0.0, 5.0), (0, -0.0))],
    ids=["cosine", "linear-with-jump", "constant", "signed-zero"],
)
def test_a_schedule_packed_into_the_program_is_the_schedule(schedule: Schedule) -> None:
    # the program holds three blocks one after the other: each must be read from its own
    # start (a wrong offset reads another schedule's breakpoints)
    program = kernel.pack_program(AutopilotGains(), TURN, schedule, CLIMB)
    start = int(program[kernel.P_CLIMB_RATE])
    assert start > kernel.P_TURN_RATE
    for k in range(-240, 120 * 100, 7):
        time = k * DT
        assert _same(kernel.schedule_value(program, start, time), float(schedule(time))), time
        got = kernel.schedule_integral(program, start, time - DT, time)
        assert _same(got, schedule.integral(time - DT, time)), time


def test_schedule_integral_against_closed_forms() -> None:
    # a linear ramp 0 -> 5 over 30 s integrates to 5 t^2 / 60; after the jump to -2 and the
    # ramp back to 0, the second piece adds -2 (t - 30) + (t - 30)^2 / 30
    block = kernel.pack_schedule(CLIMB)
    for t in (0.0, 7.3, 29.99, 30.0, 41.5, 60.0, 75.0):
        exact = 5.0 * min(t, 30.0) ** 2 / 60.0
        if t > 30.0:
            s = min(t, 60.0) - 30.0
            exact += -2.0 * s + s * s / 30.0
        got = kernel.schedule_integral(block, 0, 0.0, t)
        assert math.isclose(got, exact, rel_tol=1e-13, abs_tol=1e-12), (t, got, exact)
    # the half-cosine blend 0 -> w over [10, 12] integrates to w (x - (T / pi) sin(pi x / T)) / 2
    block = kernel.pack_schedule(TURN)
    w, span = 0.0748, 2.0
    for t in (10.5, 11.0, 12.0, 50.0):
        x = min(t, 12.0) - 10.0
        exact = 0.5 * w * (x - span / math.pi * math.sin(math.pi * x / span))
        exact += w * max(t - 12.0, 0.0)
        got = kernel.schedule_integral(block, 0, 0.0, t)
        assert math.isclose(got, exact, rel_tol=1e-13), (t, got, exact)


def _level(autopilot: Autopilot, time: float, airspeed: float = 150.0, **kw: float):
    """One update of a level, wings-level aircraft at 3000 m (the other inputs zero)."""
    m = dict(roll=0.0, turn_rate=0.0)
    m.update(kw)
    return autopilot.update_values(
        time, airspeed, 3000.0, 0.0, m["roll"], 0.0, 0.0, 0.0, m["turn_rate"], 0.0
    )


def test_speed_loop_is_a_pi_ramp_with_anti_windup() -> None:
    """A constant airspeed error e: throttle = trim + kp e + ki e t (the integrator's ramp),
    until the stop at 1; while there it stops integrating, so the throttle leaves the stop at
    the first step the error reverses (no wound-up integral to unwind)."""
    gains = AutopilotGains()
    trim, error = 0.5, 2.0  # m/s too slow
    autopilot = Autopilot(Schedule.constant(150.0), Schedule.constant(0.0), Schedule.constant(0.0))
    autopilot.reset(0.0, 3000.0, ControlCommands(trim, 0.0, 0.0, 0.0), 0.0)
    saturated_at = None
    for k in range(1, 120 * 20):
        time = k * DT
        throttle = _level(autopilot, time, airspeed=150.0 - error)[0]
        ramp = trim + gains.speed_p * error + gains.speed_i * error * time
        if ramp < 1.0 - 1e-9:
            assert math.isclose(throttle, ramp, rel_tol=1e-12), (time, throttle, ramp)
        elif ramp > 1.0 + 1e-9:
            saturated_at = saturated_at or time
            assert throttle == 1.0
    assert saturated_at is not None and saturated_at < 20.0
    # the integral was held at the stop: 1 - kp e (the value that just reached it), so a
    # reversed error of the same size gives 1 - 2 kp e at once
    reversed_throttle = _level(autopilot, 20.0, airspeed=150.0 + error)[0]
    held = reversed_throttle + gains.speed_p * error
    assert 1.0 - gains.speed_p * error - gains.speed_i * error * DT <= held
    assert held <= 1.0 - gains.speed_p * error + gains.speed_i * error * DT
    assert [s.limit for s in autopilot.saturation.intervals] == ["throttle_full"]
    assert autopilot.saturation.intervals[0].end_s == 20.0


def test_bank_command_follows_a_turn_rate_step_at_the_roll_rate_limit() -> None:
    """A step to w = 0.0748 rad/s at 150 m/s asks for the bank atan(w V / g) = 48.9 deg; the
    command ramps to it at roll_rate_limit_rad_s (12 deg/s) and then stays."""
    gains = AutopilotGains()
    step = Schedule((1.0, 1.0), (0.0, 0.0748))
    autopilot = Autopilot(Schedule.constant(150.0), step, Schedule.constant(0.0))
    autopilot.reset(0.0, 3000.0, ControlCommands(0.5, 0.0, 0.0, 0.0), 0.0)
    bank = math.atan(0.0748 * 150.0 / kernel.STANDARD_GRAVITY)
    for k in range(1, 120 * 8):
        time = k * DT
        _level(autopilot, time, turn_rate=0.0748 if time >= 1.0 else 0.0)
        ramp = gains.roll_rate_limit_rad_s * (time - 1.0 + DT) if time >= 1.0 else 0.0
        expected = min(ramp, bank)
        assert math.isclose(autopilot.bank_command_rad, expected, abs_tol=1e-12), time
    assert math.isclose(autopilot.bank_command_rad, bank, rel_tol=1e-12)


def test_altitude_reference_integrates_the_climb_schedule() -> None:
    autopilot = Autopilot(Schedule.constant(150.0), Schedule.constant(0.0), CLIMB)
    autopilot.reset(0.0, 3000.0, ControlCommands(0.5, 0.0, 0.0, 0.0), 0.0)
    for k in range(1, 120 * 45 + 1):
        _level(autopilot, k * DT)
    s = 45.0 - 30.0
    exact = 3000.0 + 5.0 * 30.0**2 / 60.0 - 2.0 * s + s * s / 30.0
    assert math.isclose(autopilot.altitude_reference_m, exact, rel_tol=1e-12)


def test_kernel_reports_the_saturation_bits_that_changed() -> None:
    autopilot = Autopilot(Schedule.constant(150.0), Schedule.constant(0.0), Schedule.constant(0.0))
    autopilot.reset(0.0, 3000.0, ControlCommands(0.5, 0.0, 0.0, 0.0), 0.0)
    state, program = autopilot.state, autopilot.program
    args = (3000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False)
    full = 1 << kernel.SATURATION_BITS.index("throttle_full")
    idle = 1 << kernel.SATURATION_BITS.index("throttle_idle")
    assert kernel.autopilot_step(state, program, DT, 150.0, *args)[4] == 0
    assert kernel.autopilot_step(state, program, 2 * DT, 50.0, *args)[4] == full  # far too slow
    assert kernel.autopilot_step(state, program, 3 * DT, 50.0, *args)[4] == 0  # still
    assert kernel.autopilot_step(state, program, 4 * DT, 250.0, *args)[4] == full | idle
    assert np.isfinite(state).all()
