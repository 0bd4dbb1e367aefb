"""The autopilot's per-step shortcuts give the same floats as what they replace."""

from __future__ import annotations

import math

from towflight.schedule import Schedule
from towflight.towpoint.autopilot import _clip, _RunningIntegral, _schedule_function

TURN = Schedule((10.0, 12.0, 93.0, 95.0), (0.0, 0.0748, 0.0748, 0.0), "cosine")
CLIMB = Schedule((0.0, 30.0, 30.0, 60.0), (0.0, 5.0, -2.0, 0.0), "linear")


def _same(a: float, b: float) -> bool:
    """Bitwise equal (signed zeros told apart, NaN equal to NaN)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a.hex() == b.hex()


def test_clip_is_min_of_max_bit_for_bit() -> None:
    values = [-2.0, -1.0, -0.5, -0.0, 0.0, 0.5, 1.0, 2.0, math.nan, math.inf, -math.inf]
    bounds = [(-1.0, 1.0), (0.0, 1.0), (-0.0, 0.0), (0.0, -0.0), (-0.2, 0.2)]
    for value in values:
        for low, high in bounds:
            assert _same(_clip(value, low, high), min(max(value, low), high)), (value, low, high)


def test_running_integral_is_the_schedules_integral_bit_for_bit() -> None:
    # the autopilot's 120 Hz steps through jumps, cosine blends and past the schedules' ends
    dt = 1.0 / 120.0
    for schedule in (TURN, CLIMB, Schedule.constant(0.0), Schedule.constant(150.0)):
        running = _RunningIntegral(schedule)
        previous = 0.0
        total = 0.0
        for k in range(1, 120 * 100):
            time = k * dt
            step = time - previous
            previous = time
            got = running.over(time - step, time)
            assert _same(got, schedule.integral(time - step, time)), (schedule, time)
            total += got
        # and the sum is the integral over the whole run
        exact = schedule.antiderivative(time)
        assert math.isclose(total, exact, rel_tol=1e-9, abs_tol=1e-9), (schedule, total, exact)


def test_schedule_function_is_the_schedule() -> None:
    signed_zero = Schedule((0.0, 5.0), (0.0, -0.0))  # constant by value, not by bits
    for schedule in (TURN, CLIMB, Schedule.constant(150.0), Schedule.constant(0.0), signed_zero):
        function = _schedule_function(schedule)
        for time in (-1.0, 0.0, 3.0, 5.0, 10.0, 11.0, 30.0, 94.0, 200.0):
            assert _same(function(time), schedule(time)), (schedule, time)
