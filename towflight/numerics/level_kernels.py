"""The generalised-alpha rate update, compiled (numerics/generalized_alpha.py).

    v_{n+1} = (y_{n+1} - y_n) / (gamma dt) - ((1 - gamma) / gamma) v_n

is what every accepted step carries to the next, for the cable's node states, its strain and
the body's rated quantities: on arrays of 3 to a few hundred entries, where numpy's four
operations cost several times the arithmetic. The expression is evaluated element by element
in numpy's order (the same floats); any shape, scalars included.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def new_rate(new, old, rate_old, gamma, dt):  # noqa: ANN001, ANN201
    """v_{n+1} from y_{n+1} (``new``), y_n (``old``) and v_n (``rate_old``), all one shape."""
    return (new - old) / (gamma * dt) - (1.0 - gamma) / gamma * rate_old
