"""The winch driven by a schedule: cable paid out (or reeled in) at a given speed u_c(t).

The one home of the payout the three tow points (prescribed, replayed, JSBSim-flown) hand to
the loop in ``TowPointState``: the winch speed u_c and the cable paid out since t = 0, the
exact integral of u_c (``Schedule.integral``), so that the cable length L(t) = L(0) + paid out
carries no quadrature error. Winch models that respond to the tension sit beside this one.
"""

from __future__ import annotations

from dataclasses import dataclass

from towflight.schedule import Schedule


@dataclass(frozen=True)
class PayoutSchedule:
    """A winch paying out at ``speed`` (a schedule of time, m/s; positive pays out).

    Attributes:
        speed: u_c(t), m/s.
    """

    speed: Schedule

    @classmethod
    def still(cls) -> PayoutSchedule:
        """A winch that holds the cable (u_c = 0)."""
        return cls(Schedule.constant(0.0))

    def payout_speed(self, time: float) -> float:
        """u_c at ``time``, m/s."""
        return float(self.speed(time))

    def paid_out(self, time: float) -> float:
        """Cable paid out from t = 0 to ``time``, m (negative once more is reeled in)."""
        return float(self.speed.integral(0.0, time))

    def length(self, initial_length: float, time: float) -> float:
        """Unstretched cable length at ``time``: L(0) plus what was paid out, m."""
        return initial_length + self.paid_out(time)
