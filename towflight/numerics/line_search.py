"""Backtracking line search on the scaled residual norm (globalises Newton and Broyden).

A step x + alpha d is accepted when the merit m(x) = ||D F(x)||_2 (D: the inverse row scales)
falls by Armijo's sufficient decrease,

    m(x + alpha d) <= (1 - c alpha) m(x),      c = 1e-4.

For the Newton direction d = -J^-1 F the directional derivative of m is exactly -m(x) (for
any diagonal D: grad(m^2 / 2) . d = (D F)^T D J d = -m^2), so a small enough alpha always
passes unless the Jacobian is wrong: a failure then means the iteration is not in the basin
of a root. Between trials alpha shrinks to the minimiser of the quadratic through
phi(0) = m^2, phi'(0) = -2 m^2 and phi(alpha), kept within [alpha / 10, alpha / 2]
(Dennis and Schnabel, Numerical Methods for Unconstrained Optimization, section 6.3).

The search is written as compiled steps on plain arrays (``trial_point``, ``judge_trial``),
so that the compiled Broyden iteration (numerics/broyden_kernel.py) and ``backtrack`` below,
for a residual in Python, take the same decisions with one implementation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

#: Armijo's constant: almost any decrease is enough, but it must be a decrease
SUFFICIENT_DECREASE = 1e-4

#: what ``judge_trial`` makes of a trial
ACCEPTED, EXHAUSTED, SHORTER = 0, 1, 2
#: the search's state in ``judge_trial``'s ``search`` array: alpha, evaluations so far
STEP, EVALUATIONS = 0, 1


@dataclass
class LineSearchResult:
    """The outcome of a backtracking search along one direction.

    Attributes:
        accepted: whether a step passed the sufficient-decrease test.
        step: the last alpha tried (the accepted one if ``accepted``).
        x, f, merit: the point at that alpha, its residual and merit (the best trial seen if
            nothing was accepted is not kept: the caller keeps its own point).
        evaluations: residual evaluations spent.
    """

    accepted: bool
    step: float
    x: np.ndarray
    f: np.ndarray
    merit: float
    evaluations: int


@njit(cache=True)
def next_step(step, merit0, merit_trial):  # noqa: ANN001, ANN201
    """The next, smaller alpha: the quadratic model's minimiser, safeguarded.

    phi(a) = merit(a)^2 with phi(0) = merit0^2, phi'(0) = -2 merit0^2 (the Newton direction's
    slope) and phi(step) = merit_trial^2 gives a* = merit0^2 step^2 /
    (merit_trial^2 - merit0^2 + 2 merit0^2 step).
    """
    if not math.isfinite(merit_trial):
        return 0.1 * step
    phi0, phi = merit0 * merit0, merit_trial * merit_trial
    curvature = phi - phi0 + 2.0 * phi0 * step
    if curvature <= 0.0:
        return 0.5 * step
    return min(max(phi0 * step * step / curvature, 0.1 * step), 0.5 * step)


@njit(cache=True)
def trial_point(x, direction, step, out):  # noqa: ANN001, ANN201
    """out = x + step direction (x + direction exactly at the full step)."""
    if step == 1.0:
        for i in range(x.shape[0]):
            out[i] = x[i] + direction[i]
    else:
        for i in range(x.shape[0]):
            out[i] = x[i] + step * direction[i]


@njit(cache=True)
def judge_trial(search, merit0, merit_trial, max_trials):  # noqa: ANN001, ANN201
    """Count the trial just evaluated at alpha = search[STEP] and decide: ACCEPTED (Armijo's
    decrease, a finite merit), EXHAUSTED (``max_trials`` evaluations spent) or SHORTER (alpha
    replaced by ``next_step``'s, to be tried next)."""
    search[EVALUATIONS] += 1.0
    step = search[STEP]
    if math.isfinite(merit_trial) and merit_trial <= (1.0 - SUFFICIENT_DECREASE * step) * merit0:
        return ACCEPTED
    if search[EVALUATIONS] >= max_trials:
        return EXHAUSTED
    search[STEP] = next_step(step, merit0, merit_trial)
    return SHORTER


def backtrack(
    fun: Callable[[np.ndarray], np.ndarray],
    merit: Callable[[np.ndarray], float],
    x: np.ndarray,
    direction: np.ndarray,
    merit0: float,
    max_trials: int,
) -> LineSearchResult:
    """Try alpha = 1, then smaller steps, at most ``max_trials`` residual evaluations in all.

    Returns the first step passing the sufficient-decrease test, or ``accepted = False`` with
    the last trial when none did (non-finite residuals count as failures).
    """
    x = np.ascontiguousarray(x, dtype=float)
    direction = np.ascontiguousarray(direction, dtype=float)
    search = np.array([1.0, 0.0])
    while True:
        step = float(search[STEP])
        x_trial = np.empty_like(x)
        trial_point(x, direction, step, x_trial)
        f_trial = fun(x_trial)
        merit_trial = float(merit(f_trial))
        verdict = judge_trial(search, merit0, merit_trial, max_trials)
        if verdict != SHORTER:
            accepted = verdict == ACCEPTED
            evaluations = int(search[EVALUATIONS])
            return LineSearchResult(accepted, step, x_trial, f_trial, merit_trial, evaluations)
