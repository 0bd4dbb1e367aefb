"""Schedules: a quantity given as a function of time (speed, turn rate, climb rate, payout).

A schedule is a constant, or breakpoints ``times_s``/``values`` with linear or half-cosine
interpolation between them, constant outside their range. A repeated time is a jump; at the
jump time itself the value after the jump is taken (right-continuous), so a step command
``times_s = [10, 10]`` is in force from t = 10 s on.

The half-cosine blend between (t0, v0) and (t1, v1),
    v0 + (v1 - v0) (1 - cos(pi (t - t0) / (t1 - t0))) / 2,
gives the paper's retrieval profile u_c(t) exactly with breakpoints [10, 20, 30, 40] and values
[0, -15, -15, 0]. The arithmetic (values and exact integrals) is compiled, in
``towflight.schedule_kernels``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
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

    @property
    def block(self) -> np.ndarray:
        """The schedule packed for the compiled evaluation (``schedule_kernels``; made once)."""
        cached = self.__dict__.get("_block_cache")
        if cached is None:  # made at the first evaluation
            cached = schedule_kernels().pack(self.times, self.values, self.interp)
            object.__setattr__(self, "_block_cache", cached)
        return cached

    def __call__(self, t: float) -> float:
        return (_KERNELS or schedule_kernels()).value(self.block, 0, float(t))

    def integral(self, t0: float, t1: float) -> float:
        """Exact integral of the schedule from t0 to t1."""
        return (_KERNELS or schedule_kernels()).integral(self.block, 0, float(t0), float(t1))

    def antiderivative(self, t: float) -> float:
        """Exact integral of the schedule from 0 to t (negative for t < 0)."""
        return (_KERNELS or schedule_kernels()).antiderivative(self.block, 0, float(t))


def schedule_kernels() -> ModuleType:
    """The compiled arithmetic (``towflight.schedule_kernels``), imported on first use: building
    and checking schedules (scenario validation, ``towflight keys``) needs no numba."""
    global _KERNELS
    if _KERNELS is None:
        from towflight import schedule_kernels as kernels

        _KERNELS = kernels
    return _KERNELS


#: ``towflight.schedule_kernels`` once imported (every step evaluates several schedules)
_KERNELS: ModuleType | None = None
