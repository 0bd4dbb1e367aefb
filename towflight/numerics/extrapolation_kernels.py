"""The predictor's arithmetic, compiled (simulation/predictor.py): one call and one pass over
the unknowns instead of numpy's two dozen operations on arrays of a few hundred entries (each
of which costs more than its arithmetic there).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def extrapolation(x_n, x_1, x_2, x_3, a, b, r, a_1, b_1, r_1, scales, judge):  # noqa: ANN001, ANN201, PLR0913
    """The quadratic guess x_n + a d_n + b (d_n - r d_{n-1}) (d_n = x_n - x_{n-1}) from x_n,
    x_{n-1} (``x_1``), x_{n-2} (``x_2``), or the linear x_n + a d_n.

    With ``judge`` the degree is chosen in hindsight: the largest scaled error,
    max |x_n - prediction| / scales, of the linear prediction of x_n from x_{n-1}, x_{n-2}
    (x_{n-1} + a' d_{n-1}) and of the quadratic one from x_{n-1}, x_{n-2}, x_{n-3} (that
    plus b' (d_{n-1} - r' d_{n-2}); (a', b', r') = (``a_1``, ``b_1``, ``r_1``)); the quadratic
    is taken unless its error is the larger. Without ``judge``, x_3, a_1, b_1, r_1 and scales
    are unused.
    """
    quadratic = True
    if judge:
        linear_error, quadratic_error = 0.0, 0.0
        for i in range(x_n.shape[0]):
            d_1 = x_1[i] - x_2[i]
            prediction = x_1[i] + a_1 * d_1
            linear_error = max(linear_error, abs(x_n[i] - prediction) / scales[i])
            prediction += b_1 * (d_1 - r_1 * (x_2[i] - x_3[i]))
            quadratic_error = max(quadratic_error, abs(x_n[i] - prediction) / scales[i])
        quadratic = quadratic_error <= linear_error
    out = np.empty_like(x_n)
    for i in range(x_n.shape[0]):
        d_n = x_n[i] - x_1[i]
        out[i] = x_n[i] + a * d_n
        if quadratic:
            out[i] += b * (d_n - r * (x_1[i] - x_2[i]))
    return out
