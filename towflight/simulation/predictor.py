"""The step solve's starting guess: the unknowns extrapolated in time from the last levels.

The new level x(t_n + dt) is predicted by a polynomial through x_n and the levels before it
(Lagrange extrapolation): through x_n alone it is x_n (the first step, or right after a
remesh), through x_n and x_{n-1} the linear predictor (round 4's), through x_n, x_{n-1} and
x_{n-2} the quadratic. Where the solution is smooth the error of a polynomial through k levels
is O(dt^k) (tests/unit/test_predictor.py measures the order): the quadratic starts the solve
an order closer, so fewer Broyden iterations and a kept Jacobian that lasts longer.

Where the levels are not smooth on the scale of dt (a cable's fast axial oscillation, the
6-DOF module's quick modes, a winch's step) a higher degree amplifies what it cannot follow: a
component that alternates from step to step is predicted four times its size off by the linear
guess and eight times by the quadratic. So the degree is chosen in hindsight, each step: the
quadratic when it would have predicted x_n (from x_{n-1}, x_{n-2}, x_{n-3}) at least as well as
the linear one (from x_{n-1}, x_{n-2}), measured as the solver measures the unknowns (the
largest error divided by the unknown's scale); otherwise the linear. With equal steps those
two errors are the third and the second differences of the levels at x_n. Measured over the
benchmark's cases and scenarios (benchmarks/iterations.py, docs/performance.md): the chosen
degree never needs more iterations than the linear predictor and keeps the quadratic's gains
where the motion is smooth; the quadratic alone needed up to 10 % more Jacobians with the
module and the winch.

With h_1 = t_n - t_{n-1}, h_2 = t_{n-1} - t_{n-2} and d_n = x_n - x_{n-1}, Newton's form of
the quadratic at t_n + dt is

    x_n + (dt / h_1) d_n + dt (dt + h_1) / (h_1 (h_1 + h_2)) (d_n - (h_1 / h_2) d_{n-1}),

built from differences of levels (not from large weighted levels that cancel); for equal steps
it is x_n + d_n + (d_n - d_{n-1}) = 3 x_n - 3 x_{n-1} + x_{n-2}. Only levels on the current
mesh (the shape of x_n) are used: after the winch inserts or removes a node the history starts
again.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: the levels before x_n the loop keeps for the predictor: two for the quadratic, a third to
#: judge it in hindsight
LEVELS = 3

_kernel = None  # numerics.extrapolation_kernels.extrapolation, imported at the first use


def newton_coefficients(dt: float, h_1: float, h_2: float) -> tuple[float, float, float]:
    """(a, b, r) of the quadratic x_n + a d_n + b (d_n - r d_{n-1}) at t_n + dt, for the steps
    h_1 = t_n - t_{n-1} and h_2 = t_{n-1} - t_{n-2} (module docstring)."""
    return dt / h_1, dt * (dt + h_1) / (h_1 * (h_1 + h_2)), h_1 / h_2


def extrapolate(
    x_old: np.ndarray,
    past: Sequence[tuple[np.ndarray, float]],
    dt: float,
    scales: np.ndarray | None = None,
) -> np.ndarray:
    """The guess for the level dt after ``x_old``.

    ``past`` = ((x_{n-1}, t_n - t_{n-1}), (x_{n-2}, t_{n-1} - t_{n-2}), ...), newest first;
    it is cut at the first level of another shape (another mesh) and to ``LEVELS`` levels.
    ``scales``: the unknowns' typical sizes, for the hindsight choice of the degree (module
    docstring); None (or no third level) takes the quadratic without it.
    """
    usable = 0
    for x, _ in past[:LEVELS]:
        if x.shape != x_old.shape:
            break
        usable += 1
    if usable == 0:
        return x_old
    x_1, h_1 = past[0]
    if usable == 1:  # the linear predictor in its round-4 form (bit for bit)
        return x_old + (dt / h_1) * (x_old - x_1)
    global _kernel
    if _kernel is None:
        from towflight.numerics.extrapolation_kernels import extrapolation

        _kernel = extrapolation
    x_2, h_2 = past[1]
    guess = newton_coefficients(dt, h_1, h_2)
    if usable >= 3 and scales is not None:
        x_3, h_3 = past[2]
        hindsight = newton_coefficients(h_1, h_2, h_3)
        return _kernel(x_old, x_1, x_2, x_3, *guess, *hindsight, scales, True)
    return _kernel(x_old, x_1, x_2, x_2, *guess, *guess, x_old, False)
