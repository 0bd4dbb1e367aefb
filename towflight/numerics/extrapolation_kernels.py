"""The predictor's arithmetic, compiled (simulation/predictor.py): one pass over the unknowns
instead of numpy's dozen operations on arrays of a few hundred entries (each of which costs
more than its arithmetic there).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def quadratic_extrapolation(x_n, x_1, x_2, a, b, r):  # noqa: ANN001, ANN201
    """x_n + a d_n + b (d_n - r d_{n-1}), d_n = x_n - x_{n-1}, from x_n, x_{n-1} (``x_1``)
    and x_{n-2} (``x_2``): the quadratic through the three levels in Newton's form."""
    out = np.empty_like(x_n)
    for i in range(x_n.shape[0]):
        d_n = x_n[i] - x_1[i]
        out[i] = x_n[i] + a * d_n + b * (d_n - r * (x_1[i] - x_2[i]))
    return out


@njit(cache=True)
def hindsight_errors(x_n, x_1, x_2, x_3, a, b, r, scales):  # noqa: ANN001, ANN201
    """(linear, quadratic): the largest scaled error, max |x_n - guess| / scales, of the
    linear guess of x_n from x_{n-1}, x_{n-2} (x_{n-1} + a d_{n-1}) and of the quadratic one
    from x_{n-1}, x_{n-2}, x_{n-3} (that plus b (d_{n-1} - r d_{n-2}))."""
    linear, quadratic = 0.0, 0.0
    for i in range(x_n.shape[0]):
        d_1 = x_1[i] - x_2[i]
        guess = x_1[i] + a * d_1
        linear = max(linear, abs(x_n[i] - guess) / scales[i])
        guess += b * (d_1 - r * (x_2[i] - x_3[i]))
        quadratic = max(quadratic, abs(x_n[i] - guess) / scales[i])
    return linear, quadratic
