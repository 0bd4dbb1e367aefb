"""The prescribed path of the paper: the aircraft's velocity as functions of time.

Speed V(t), turn rate Omega(t) and climb rate c(t) are schedules. The heading is
psi(t) = integral of Omega (exact for the schedules' pieces), the horizontal speed
sqrt(V^2 - c^2), and the velocity in the fixed frame (z down)

    (U, V, W) = (sqrt(V^2 - c^2) cos psi, sqrt(V^2 - c^2) sin psi, -c).

Positive turn rate turns right (towards +y), positive climb rate climbs. The position is the
integral of the velocity over each smooth piece of every step. Where speed, climb rate and
turn rate are all constant (straight and level, a steady turn, a steady climb: most steps of
most runs) it is exact in closed form: with h = sqrt(V^2 - c^2), psi_a the heading at the
piece's start a and Delta = Omega (b - a) the heading turned by its end b,

    int_a^b cos psi dt = (sin(psi_a + Delta) - sin psi_a) / Omega
                       = (b - a) cos(psi_a + Delta/2) sinc(Delta/2),
    int_a^b sin psi dt = (b - a) sin(psi_a + Delta/2) sinc(Delta/2),     sinc u = sin(u) / u,

the product form (no cancellation as Omega -> 0; sinc 0 = 1 is the straight line;
tests/unit/test_prescribed_closed_form.py checks it with sympy). Elsewhere, where a schedule
is blended (linear or half-cosine), cos psi(t) has no elementary integral (psi is then
quadratic in t, or t minus a sine), and a 5-point Gauss-Legendre rule is used (error far
below the cable's, ~(Omega dt)^10).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from towflight.errors import ModelError
from towflight.schedule import Schedule
from towflight.towpoint.base import TowPointState

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(5)
#: the same rule as Python floats (bitwise: float64 either way), for the per-step sums
_GAUSS_RULE = tuple((float(n), float(w)) for n, w in zip(_GAUSS_NODES, _GAUSS_WEIGHTS, strict=True))

#: samples per piece (between consecutive breakpoints) at which the path's schedules are
#: checked against each other; a piece's ends are included (approached from inside)
_CHECK_SAMPLES = 64


def _check_times(schedules: tuple[Schedule, ...]) -> list[float]:
    """Times from t = 0 on that see every value the schedules take together: t = 0, each
    breakpoint, and every piece through to both of its ends (a schedule is constant before
    its first breakpoint and after its last)."""
    breaks = sorted({t for s in schedules for t in s.breakpoints})
    times = [0.0, *breaks]
    for a, b in zip(breaks, breaks[1:], strict=False):
        span = b - a
        times += [a + span * k / _CHECK_SAMPLES for k in range(_CHECK_SAMPLES)]
        times.append(b - 1e-9 * span)  # the left limit at b, where a schedule may jump
    # in time order, so that the first time a check fails is the one reported
    return sorted(t for t in times if t >= 0.0)


class PrescribedPath:
    """A tow point flying given speed, turn-rate and climb-rate schedules."""

    def __init__(
        self,
        speed: Schedule,
        turn_rate: Schedule,
        climb_rate: Schedule,
        start_position: np.ndarray | None = None,
    ) -> None:
        """A path flying the schedules (speed: the flight-path speed, m/s; turn rate, rad/s,
        positive right; climb rate, m/s, positive up). The winch is the loop's own actor
        (towflight/winch/).

        Raises:
            ModelError: a speed that is not positive, or a climb rate not below the speed, at
                some time (checked at every breakpoint and through every piece).
        """
        for time in _check_times((speed, climb_rate)):
            self._check_speeds(speed(time), climb_rate(time), time)
        self.speed = speed
        self.turn_rate = turn_rate
        self.climb_rate = climb_rate
        self._breaks = sorted(
            set(speed.breakpoints + turn_rate.breakpoints + climb_rate.breakpoints)
        )
        #: per interval between breakpoints (before the first, between, after the last):
        #: (horizontal speed, turn rate, climb rate) where all three schedules are constant
        #: there (the closed form applies), else None
        self._steady = tuple(
            self._steady_flight(a, b)
            for a, b in zip([-math.inf, *self._breaks], [*self._breaks, math.inf], strict=True)
        )
        self._last_heading = (math.nan, 0.0)  # (t, psi(t)) of the last heading asked for
        self._time = 0.0
        self._position = (
            np.zeros(3) if start_position is None else np.asarray(start_position, float)
        )
        self._velocity_now = self._velocity(self._time)  # at self._time, for state()
        # the start of the last step, for state_at (the loop's substeps)
        self._step_start = (self._time, self._position.copy())

    def heading(self, time: float) -> float:
        cached_time, psi = self._last_heading
        if time == cached_time:  # a step's start is the last step's end
            return psi
        psi = self.turn_rate.integral(0.0, time)
        self._last_heading = (time, psi)
        return psi

    def _steady_flight(self, a: float, b: float) -> tuple[float, float, float] | None:
        """(horizontal speed, turn rate, climb rate) on the interval (a, b) between
        consecutive breakpoints (or +-inf) if all three schedules are constant there; else
        None. Their values are taken inside the interval, clear of a jump at either end."""
        schedules = (self.speed, self.turn_rate, self.climb_rate)
        if not all(_constant_between(s, a, b) for s in schedules):
            return None
        if math.isinf(a) or math.isinf(b):
            inside = (
                0.0 if math.isinf(a) and math.isinf(b) else (b - 1.0 if math.isinf(a) else a + 1.0)
            )
        else:
            inside = a + 0.5 * (b - a)
        speed, climb = self.speed(inside), self.climb_rate(inside)
        self._check_speeds(speed, climb, inside)
        return math.sqrt(speed * speed - climb * climb), self.turn_rate(inside), climb

    @staticmethod
    def _check_speeds(speed: float, climb: float, time: float) -> None:
        if not speed > 0.0:
            raise ModelError(
                "PrescribedPath", "speed", f"must be positive; it is {speed} at t = {time:g} s"
            )
        if not abs(climb) < speed:
            raise ModelError(
                "PrescribedPath",
                "climb_rate",
                f"({climb} m/s at t = {time:g} s) must be smaller than the speed ({speed} m/s): "
                "the speed is the flight-path speed",
            )

    def velocity(self, time: float) -> np.ndarray:
        return np.array(self._velocity(time))

    def _velocity(self, time: float) -> tuple[float, float, float]:
        """The velocity's components as floats (the Gauss sums below need no arrays)."""
        speed, climb = self.speed(time), self.climb_rate(time)
        self._check_speeds(speed, climb, time)  # two comparisons; the path was checked whole
        horizontal = math.sqrt(speed * speed - climb * climb)
        psi = self.heading(time)
        # 0.0 - climb, not -climb: level flight gives +0.0, not -0.0, in the results
        return horizontal * math.cos(psi), horizontal * math.sin(psi), 0.0 - climb

    def _displacement(self, t0: float, t1: float) -> np.ndarray:
        breaks = self._breaks
        first, last = bisect.bisect_right(breaks, t0), bisect.bisect_left(breaks, t1)
        if first == last and self._steady[first] is not None:  # most steps: one steady piece
            return np.array(self._steady_displacement(t0, t1, self._steady[first]))
        edges = [t0, *breaks[first:last], t1]  # the breakpoints strictly inside the step
        x = y = z = 0.0
        for k, (a, b) in enumerate(zip(edges, edges[1:], strict=False)):
            flight = self._steady[first + k]
            if flight is not None:
                u, v, w = self._steady_displacement(a, b, flight)
                x, y, z = x + u, y + v, z + w
                continue
            half = 0.5 * (b - a)
            for node, weight in _GAUSS_RULE:
                u, v, w = self._velocity(a + half * (node + 1.0))
                factor = weight * half
                x, y, z = x + factor * u, y + factor * v, z + factor * w
        return np.array([x, y, z])

    def _steady_displacement(
        self, a: float, b: float, flight: tuple[float, float, float]
    ) -> tuple[float, float, float]:
        """The displacement from a to b where speed, climb and turn rate are constant
        (``flight`` = horizontal speed, turn rate, climb rate): the closed form of the module's
        docstring."""
        horizontal, turn_rate, climb = flight
        half_turn = 0.5 * turn_rate * (b - a)
        psi = self.heading(a) + half_turn  # the heading at the piece's middle
        along = horizontal * (b - a) * (math.sin(half_turn) / half_turn if half_turn else 1.0)
        return along * math.cos(psi), along * math.sin(psi), (0.0 - climb) * (b - a)

    def state(self) -> TowPointState:
        return TowPointState(
            time=self._time,
            position=self._position.copy(),
            velocity=np.array(self._velocity_now),
        )

    def _state(self, time: float, position: np.ndarray) -> TowPointState:
        return TowPointState(
            time=time,
            position=position,
            velocity=self.velocity(time),
        )

    def state_at(self, time: float) -> TowPointState:
        """The path at any time of its last step, exactly (``towpoint.base.state_within_step``)."""
        start_time, start_position = self._step_start
        if not start_time - 1e-9 <= time <= self._time + 1e-9:
            raise ValueError(f"t = {time} s is outside the last step ({start_time}-{self._time} s)")
        return self._state(time, start_position + self._displacement(start_time, time))

    # --- TowPoint protocol --------------------------------------------------------------
    def initial_velocity(self) -> np.ndarray:
        return self.velocity(0.0)

    def start(self, tow_force: np.ndarray) -> TowPointState:
        return self.state()

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        self._step_start = (self._time, self._position)  # replaced below, never modified
        self._position = self._position + self._displacement(self._time, time)
        self._time = time
        self._velocity_now = self._velocity(time)  # once: the state's and the next step's
        return self.state()


def _constant_between(schedule: Schedule, a: float, b: float) -> bool:
    """Whether ``schedule`` is constant on the open interval (a, b), which holds none of its
    breakpoints (a, b: consecutive breakpoints of the path, or +-inf)."""
    times, values = schedule.times, schedule.values
    if schedule.is_constant or b <= times[0] or a >= times[-1]:
        return True  # constant before its first breakpoint and after its last
    k = bisect.bisect_right(times, a) - 1  # the piece (a, b) lies in
    return values[k] == values[k + 1]  # a blend between equal values is that value
