"""Schedules: a quantity given as a function of time (speed, turn rate, climb rate, payout).

A schedule is a constant, or breakpoints ``times_s``/``values`` with linear or half-cosine
interpolation between them, constant outside their range. A repeated time is a jump; at the
jump time itself the value after the jump is taken (right-continuous), so a step command
``times_s = [10, 10]`` is in force from t = 10 s on.

The half-cosine blend between (t0, v0) and (t1, v1),
    v0 + (v1 - v0) (1 - cos(pi (t - t0) / (t1 - t0))) / 2,
gives the paper's retrieval profile u_c(t) exactly with breakpoints [10, 20, 30, 40] and values
[0, -15, -15, 0].
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

INTERPOLATIONS = ("linear", "cosine")


@dataclass(frozen=True)
class Schedule:
    """A piecewise function of time.

    Attributes:
        times: breakpoint times, s, non-decreasing (a repeated time is a jump).
        values: values at the breakpoints.
        interp: "linear" or "cosine".
    """

    times: tuple[float, ...]
    values: tuple[float, ...]
    interp: str = "linear"

    def __post_init__(self) -> None:
        if len(self.times) != len(self.values) or not self.times:
            raise ValueError("times_s and values must be non-empty and of equal length")
        if any(b < a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("times_s must be non-decreasing (repeat a time for a jump)")
        if self.interp not in INTERPOLATIONS:
            raise ValueError(f"interp must be one of {INTERPOLATIONS}, not {self.interp!r}")
        if not all(math.isfinite(v) for v in (*self.times, *self.values)):
            raise ValueError("times_s and values must be finite numbers")

    @classmethod
    def constant(cls, value: float) -> Schedule:
        return cls((0.0,), (float(value),))

    @property
    def is_constant(self) -> bool:
        return len(set(self.values)) == 1

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the schedule or its slope may change (integrators should stop there)."""
        return tuple(sorted(set(self.times))) if not self.is_constant else ()

    def __call__(self, t: float) -> float:
        times, values = self.times, self.values
        if t < times[0]:
            return values[0]
        if t >= times[-1]:
            return values[-1]
        # last breakpoint at or before t: right-continuous at jumps
        k = bisect.bisect_right(times, t) - 1  # numpy's searchsorted costs ~5 us on a tuple
        t0, t1 = times[k], times[k + 1]
        v0, v1 = values[k], values[k + 1]
        w = (t - t0) / (t1 - t0)
        if self.interp == "cosine":
            w = 0.5 * (1.0 - math.cos(math.pi * w))
        return v0 + (v1 - v0) * w

    def integral(self, t0: float, t1: float) -> float:
        """Exact integral of the schedule from t0 to t1."""
        if t0 == 0.0:  # the antiderivative is exactly 0 there: the same float, one call
            return self.antiderivative(t1)
        return self.antiderivative(t1) - self.antiderivative(t0)

    def antiderivative(self, t: float) -> float:
        """Exact integral of the schedule from 0 to t (negative for t < 0)."""
        at_zero = self.__dict__.get("_at_zero_cache")
        if at_zero is None:  # the tow point asks every step: computed once
            at_zero = self._from_first_breakpoint(0.0)
            object.__setattr__(self, "_at_zero_cache", at_zero)
        return self._from_first_breakpoint(t) - at_zero

    def _from_first_breakpoint(self, t: float) -> float:
        times, values = self.times, self.values
        at_breaks = self._at_breakpoints
        if t < times[0]:
            return values[0] * (t - times[0])
        if t >= times[-1]:
            return at_breaks[-1] + values[-1] * (t - times[-1])
        k = bisect.bisect_right(times, t) - 1  # numpy's searchsorted costs ~5 us on a tuple
        return at_breaks[k] + self._piece_integral(k, t)

    def _piece_integral(self, k: int, t: float) -> float:
        """Integral from breakpoint k to t, within the piece between breakpoints k and k+1."""
        t0, t1 = self.times[k], self.times[k + 1]
        v0, v1 = self.values[k], self.values[k + 1]
        span = t1 - t0
        x = t - t0
        if self.interp == "linear":
            return v0 * x + (v1 - v0) * 0.5 * x * x / span
        return v0 * x + (v1 - v0) * 0.5 * (x - span / math.pi * math.sin(math.pi * x / span))

    @property
    def _at_breakpoints(self) -> tuple[float, ...]:
        """Integral from the first breakpoint to each breakpoint (computed once)."""
        cached = self.__dict__.get("_at_breakpoints_cache")
        if cached is None:
            totals = [0.0]
            for k in range(len(self.times) - 1):
                jump = self.times[k + 1] == self.times[k]
                totals.append(
                    totals[-1] + (0.0 if jump else self._piece_integral(k, self.times[k + 1]))
                )
            cached = tuple(totals)
            object.__setattr__(self, "_at_breakpoints_cache", cached)
        return cached
