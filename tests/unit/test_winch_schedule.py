"""The payout schedule (towflight/winch/schedule.py): the winch of ``model = "schedule"``."""

import numpy as np
import pytest
from scipy.integrate import quad

from towflight.schedule import Schedule
from towflight.towpoint.prescribed import PrescribedPath
from towflight.towpoint.replay import ReplayPath
from towflight.winch.schedule import PayoutSchedule, ScheduleWinch

# pay out at up to 10 m/s (cosine ramps), then reel in at 4 m/s
SPEED = Schedule((1.0, 3.0, 6.0, 8.0), (0.0, 10.0, 10.0, -4.0), "cosine")


def test_paid_out_is_the_integral_of_the_speed() -> None:
    winch = PayoutSchedule(SPEED)
    for time in (0.0, 0.5, 2.0, 4.7, 7.3, 12.0):
        # an independent adaptive quadrature of u_c, to its own 1e-10
        expected, _ = quad(SPEED, 0.0, time, points=[1.0, 3.0, 6.0, 8.0], epsabs=1e-11)
        assert winch.paid_out(time) == pytest.approx(expected, abs=1e-9)
        assert winch.length(500.0, time) == pytest.approx(500.0 + expected, abs=1e-9)
        assert winch.payout_speed(time) == SPEED(time)
    assert PayoutSchedule.still().paid_out(9.0) == 0.0


def test_the_schedule_winch_is_the_schedule_and_the_tow_points_carry_none() -> None:
    """The schedule is the loop's winch (u_c and its exact integral at every level, substeps
    included); the three tow points carry no payout of their own any more."""
    winch = ScheduleWinch(SPEED)
    schedule = PayoutSchedule(SPEED)
    assert winch.start(1192.0).payout_speed == 0.0
    for time in np.linspace(0.5, 12.0, 7):
        state = winch.advance(float(time), 1192.0, 0.1)
        assert state.payout_speed == schedule.payout_speed(float(time))
        assert state.paid_out == schedule.paid_out(float(time))
        assert state.outputs() == {}  # no drum: timeseries.csv as the paper's
    resumed = ScheduleWinch(SPEED)
    assert resumed.restore_state(winch.save_state()) == state
    still = Schedule.constant(0.0)
    prescribed = PrescribedPath(Schedule.constant(150.0), still, still)
    replay = ReplayPath(np.array([0.0, 1.0]), np.zeros((2, 3)), np.tile([150.0, 0.0, 0.0], (2, 1)))
    for tow in (prescribed.advance(1.0, np.zeros(3)), replay.advance(1.0, np.zeros(3))):
        assert not hasattr(tow, "payout_speed") and not hasattr(tow, "paid_out")
