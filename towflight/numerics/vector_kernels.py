"""Dot products and residual norms for the solver, compiled, on one thread.

numpy's ``a @ b`` on 1-d arrays is OpenBLAS's ddot, which splits vectors longer than about
10^4 entries across threads: on a shared 2-core machine each such call then waits for a
thread that is busy elsewhere (15 ms for a 12 000-entry merit at 2000 nodes, against ~10 us
here; docs/performance.md). These loops are what the Broyden iteration needs per step.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def dot(a, b):  # noqa: ANN001, ANN201
    """sum_i a_i b_i."""
    total = 0.0
    for i in range(a.shape[0]):
        total += a[i] * b[i]
    return total


@njit(cache=True)
def scaled_norms(f, row_scales):  # noqa: ANN001, ANN201
    """(max_i |f_i| / s_i, sqrt(sum_i (f_i / s_i)^2)): the convergence measure and the line
    search's merit of ``numerics/broyden.py``, in one pass (NaN propagates to both)."""
    largest = 0.0
    squares = 0.0
    for i in range(f.shape[0]):
        g = f[i] / row_scales[i]
        a = abs(g)
        if a > largest or a != a:
            largest = a
        squares += g * g
    return largest, math.sqrt(squares)


@njit(cache=True)
def add_scaled(out, p, factor):  # noqa: ANN001, ANN201
    """out += factor p, in place."""
    for i in range(out.shape[0]):
        out[i] += factor * p[i]


@njit(cache=True)
def copy_to(out, v):  # noqa: ANN001, ANN201
    """out[:] = v, as a loop (an array assignment compiles numba's broadcasting and its
    error messages: seconds of compile time for each kernel that does it)."""
    for i in range(out.shape[0]):
        out[i] = v[i]
