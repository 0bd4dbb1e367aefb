"""The payout schedule (towflight/winch/schedule.py), the one winch of the three tow points."""

import numpy as np
import pytest
from scipy.integrate import quad

from towflight.schedule import Schedule
from towflight.towpoint.prescribed import PrescribedPath
from towflight.towpoint.replay import ReplayPath
from towflight.winch.schedule import PayoutSchedule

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


def test_the_tow_points_report_the_same_winch() -> None:
    still = Schedule.constant(0.0)
    prescribed = PrescribedPath(Schedule.constant(150.0), still, still, SPEED)
    times = np.linspace(0.0, 12.0, 7)
    replay = ReplayPath(times, np.zeros((7, 3)), np.tile([150.0, 0.0, 0.0], (7, 1)), SPEED)
    winch = PayoutSchedule(SPEED)
    for time in times[1:]:
        a = prescribed.advance(float(time), np.zeros(3))
        b = replay.advance(float(time), np.zeros(3))
        for state in (a, b):
            assert state.payout_speed == winch.payout_speed(float(time))
            assert state.paid_out == winch.paid_out(float(time))
