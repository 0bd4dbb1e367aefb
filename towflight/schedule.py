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

import math
from dataclasses import dataclass

import numpy as np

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
        k = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = times[k], times[k + 1]
        v0, v1 = values[k], values[k + 1]
        w = (t - t0) / (t1 - t0)
        if self.interp == "cosine":
            w = 0.5 * (1.0 - math.cos(math.pi * w))
        return v0 + (v1 - v0) * w

    def integral(self, t0: float, t1: float) -> float:
        """Exact integral of the schedule from t0 to t1 (t1 >= t0)."""
        if t1 < t0:
            return -self.integral(t1, t0)
        edges = [t0, *[b for b in self.breakpoints if t0 < b < t1], t1]
        total = 0.0
        for a, b in zip(edges, edges[1:], strict=False):
            total += self._segment_integral(a, b)
        return total

    def _segment_integral(self, a: float, b: float) -> float:
        """Integral over [a, b], an interval on which the schedule is one smooth piece."""
        mid = 0.5 * (a + b)
        times, values = self.times, self.values
        if mid < times[0] or mid >= times[-1]:
            return self(mid) * (b - a)
        k = int(np.searchsorted(times, mid, side="right")) - 1
        t0, t1 = times[k], times[k + 1]
        v0, v1 = values[k], values[k + 1]
        span = t1 - t0
        if self.interp == "linear":

            def primitive(t: float) -> float:
                return v0 * t + (v1 - v0) * 0.5 * (t - t0) ** 2 / span

        else:

            def primitive(t: float) -> float:
                return v0 * t + (v1 - v0) * 0.5 * (
                    t - span / math.pi * math.sin(math.pi * (t - t0) / span)
                )

        return primitive(b) - primitive(a)
