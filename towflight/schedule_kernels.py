"""The schedules' arithmetic, compiled: values and exact integrals of a packed schedule.

The one implementation of a schedule's evaluation (``towflight.schedule.Schedule`` calls these,
and so does the compiled autopilot, ``towpoint/autopilot_kernel.py``, inside its own kernel).
A schedule is packed into a float block (``pack``):

    interpolation (0 linear, 1 cosine), constant (1: every value the same float, sign of zero
    included), the antiderivative from the first breakpoint to t = 0, the breakpoint count n,
    then the n times, the n values and the n antiderivatives from the first breakpoint to each
    breakpoint

so that several schedules can share one array (the autopilot's program); ``start`` is where a
block begins. On a piece between breakpoints (t0, v0) and (t1, v1), with x = t - t0 and
h = t1 - t0, the value and its integral from t0 are

    linear: v0 + (v1 - v0) x / h,                 v0 x + (v1 - v0) x^2 / (2 h)
    cosine: v0 + (v1 - v0) (1 - cos(pi x / h)) / 2, v0 x + (v1 - v0) (x - h sin(pi x / h) / pi) / 2

(tests/unit/test_schedule.py checks both integrals with sympy); outside the breakpoints the
end values hold, and at a repeated time (a jump) the value after it is taken. Compiled by numba
with ``cache=True`` (see cable/kernels.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

INTERP, CONSTANT, AT_ZERO, COUNT, TIMES = 0, 1, 2, 3, 4


@njit(cache=True)
def piece(block: np.ndarray, start: int, t: float) -> int:
    """Index k of the last breakpoint at or before t (right-continuous at a jump), for
    times[0] <= t < times[-1]."""
    n = int(block[start + COUNT])
    times = start + TIMES
    k = 0
    while k + 1 < n and block[times + k + 1] <= t:
        k += 1
    return k


@njit(cache=True)
def piece_integral(interp: float, t0: float, t1: float, v0: float, v1: float, t: float) -> float:
    """The integral from t0 to t of the piece between (t0, v0) and (t1, v1) (module doc)."""
    span = t1 - t0
    x = t - t0
    if interp == 0.0:
        return v0 * x + (v1 - v0) * 0.5 * x * x / span
    return v0 * x + (v1 - v0) * 0.5 * (x - span / math.pi * math.sin(math.pi * x / span))


@njit(cache=True)
def value(block: np.ndarray, start: int, t: float) -> float:
    """The schedule whose block begins at ``start``, at time t."""
    n = int(block[start + COUNT])
    times = start + TIMES
    values = times + n
    if block[start + CONSTANT] != 0.0:
        return block[values]
    if t < block[times]:
        return block[values]
    if t >= block[times + n - 1]:
        return block[values + n - 1]
    k = piece(block, start, t)
    t0, t1 = block[times + k], block[times + k + 1]
    v0, v1 = block[values + k], block[values + k + 1]
    w = (t - t0) / (t1 - t0)
    if block[start + INTERP] != 0.0:
        w = 0.5 * (1.0 - math.cos(math.pi * w))
    return v0 + (v1 - v0) * w


@njit(cache=True)
def from_first_breakpoint(block: np.ndarray, start: int, t: float) -> float:
    """The schedule's integral from its first breakpoint to t."""
    n = int(block[start + COUNT])
    times = start + TIMES
    values = times + n
    at_breaks = values + n
    if t < block[times]:
        return block[values] * (t - block[times])
    if t >= block[times + n - 1]:
        return block[at_breaks + n - 1] + block[values + n - 1] * (t - block[times + n - 1])
    k = piece(block, start, t)
    return block[at_breaks + k] + piece_integral(
        block[start + INTERP],
        block[times + k],
        block[times + k + 1],
        block[values + k],
        block[values + k + 1],
        t,
    )


@njit(cache=True)
def antiderivative(block: np.ndarray, start: int, t: float) -> float:
    """The schedule's exact integral from 0 to t (negative for t < 0)."""
    return from_first_breakpoint(block, start, t) - block[start + AT_ZERO]


@njit(cache=True)
def integral(block: np.ndarray, start: int, t0: float, t1: float) -> float:
    """The schedule's exact integral from t0 to t1: the difference of the antiderivatives."""
    return antiderivative(block, start, t1) - antiderivative(block, start, t0)


@njit(cache=True)
def _fill_breakpoint_integrals(block: np.ndarray) -> None:
    """The antiderivatives at the breakpoints (a jump adds nothing), then at t = 0."""
    n = int(block[COUNT])
    times, values = TIMES, TIMES + n
    at_breaks = values + n
    block[at_breaks] = 0.0
    for k in range(n - 1):
        t0, t1 = block[times + k], block[times + k + 1]
        step = 0.0
        if t1 != t0:
            step = piece_integral(
                block[INTERP], t0, t1, block[values + k], block[values + k + 1], t1
            )
        block[at_breaks + k + 1] = block[at_breaks + k] + step
    block[AT_ZERO] = from_first_breakpoint(block, 0, 0.0)


def pack(times: tuple[float, ...], values: tuple[float, ...], interp: str) -> np.ndarray:
    """A schedule's block (module doc) from its breakpoints and interpolation."""
    values = [float(v) for v in values]
    n = len(values)
    constant = len({v.hex() for v in values}) == 1
    block = np.zeros(TIMES + 3 * n)
    block[INTERP] = 1.0 if interp == "cosine" else 0.0
    block[CONSTANT] = 1.0 if constant else 0.0
    block[COUNT] = float(n)
    block[TIMES : TIMES + n] = [float(t) for t in times]
    block[TIMES + n : TIMES + 2 * n] = values
    _fill_breakpoint_integrals(block)
    return block
