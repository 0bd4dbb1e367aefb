"""The step solve's starting guess: the unknowns extrapolated in time from the last levels.

The new level x(t_n + dt) is predicted by the polynomial through x_n and the levels before it
(Lagrange extrapolation): through x_n alone it is x_n (no history: the first step, right after
a remesh), through x_n and x_{n-1} the linear predictor, through three levels the quadratic.
The error of a polynomial through k levels is O(dt^k) where the solution is smooth, so the
solve starts k orders closer; only levels on the current mesh (the same shape as x_n) can be
used, so after the winch inserts or removes a node the history starts again.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: levels used by the predictor: x_n and up to this many before it
ORDER = 2


def extrapolate(
    x_old: np.ndarray, past: Sequence[tuple[np.ndarray, float]], dt: float
) -> np.ndarray:
    """The guess for the level dt after ``x_old``.

    ``past`` = ((x_{n-1}, t_n - t_{n-1}), (x_{n-2}, t_{n-1} - t_{n-2}), ...), newest first;
    it is cut at the first level of another shape (another mesh) and to ``ORDER`` levels.
    Newton's form of the polynomial (divided differences, the newest level first), so the
    guess is x_n plus corrections built from differences of levels, not a sum of large
    weighted levels that cancel: for equal steps, x_n + d_n + (d_n - d_{n-1}) with
    d_n = x_n - x_{n-1}, which is 3 x_n - 3 x_{n-1} + x_{n-2}.
    """
    levels: list[np.ndarray] = [x_old]
    times = [0.0]  # relative to t_n
    for x, step in past[:ORDER]:
        if x.shape != x_old.shape:
            break
        levels.append(x)
        times.append(times[-1] - step)
    if len(levels) == 1:
        return x_old
    if len(levels) == 2:  # the linear predictor in its round-4 form (bit for bit)
        return x_old + (dt / -times[1]) * (x_old - levels[1])
    # divided differences [x_n], [x_n, x_{n-1}], ... built in place, newest first
    table = list(levels)
    guess = x_old.copy()
    product = 1.0
    for k in range(1, len(levels)):
        for i in range(len(levels) - 1, k - 1, -1):
            table[i] = (table[i - 1] - table[i]) / (times[i - k] - times[i])
        product *= dt - times[k - 1]
        guess += product * table[k]
    return guess
