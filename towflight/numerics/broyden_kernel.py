"""The globalised Broyden iteration of numerics/broyden.py as a compiled state machine.

Reverse communication (as MINPACK's and ARPACK's drivers do): ``advance`` does everything the
iteration does between two residual evaluations (the Armijo test of the line search, the
Broyden update, the banded substitutions, the counts and the decisions) on plain arrays, and
returns what it needs next:

    EVALUATE   the residual at vectors[X_TRIAL] into vectors[F_TRIAL], then call again;
    REFRESH    the LU of a Jacobian at vectors[X] (its residual is vectors[F]), then call
               again with those factors;
    CONVERGED  vectors[X] is the solution (counts[MARK_STALE]: rebuild at the next solve);
    FAILED     counts[REASON] says why (NONFINITE_START, MAX_ITERATIONS, NEWTON_DIRECTION,
               MAX_JACOBIANS); vectors[X] is the last accepted iterate.

``QuasiNewtonSolver.solve`` is the driver for a residual in Python; a compiled residual comes
with a compiled driver (the same loop, calling ``advance`` and the residual without returning
to Python: simulation/drogue_step.py), so one implementation of the algorithm serves both.
The algorithm, its safeguards and the meaning of every count are numerics/broyden.py's.

The approximate inverse is kept in product form (Kelley, Iterative Methods for Linear and
Nonlinear Equations, SIAM 1995, section 8.3): Broyden's good update of the inverse,
H+ = H + (s - H y)(s^T H) / (s^T H y), is (I + w s^T) H with w = (s - H y) / (s^T H y), so

    H_k = (I + w_{k-1} s_{k-1}^T) ... (I + w_0 s_0^T) H_0,

H_0 the banded LU (dgbtrf's factors, numerics/banded_kernels.py), the steps s_i and the
w_i in ``terms`` (2, capacity, n): s_i = terms[STEPS, i], w_i = terms[DIRECTIONS, i],
counts[TERMS] of them (at most refresh_after - 1: the Jacobian is rebuilt after
refresh_after iterations). Applying H costs one banded solve and O(k n); an update needs
H F_new only (the Sherman-Morrison form H_0 + sum p_i q_i^T needs H^T s too, a second,
transposed solve per iteration).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from towflight.numerics.banded_kernels import band_solve_in_place
from towflight.numerics.line_search import (
    EVALUATIONS,
    EXHAUSTED,
    SHORTER,
    STEP,
    judge_trial,
    trial_point,
)
from towflight.numerics.vector_kernels import add_scaled, copy_to, dot, scaled_norms

# actions returned by ``advance``
EVALUATE, REFRESH, CONVERGED, FAILED = 0, 1, 2, 3
# reasons of a failure, counts[REASON]
NONFINITE_START, MAX_ITERATIONS, NEWTON_DIRECTION, MAX_JACOBIANS = 1, 2, 3, 4
# states between calls, counts[STATE]
START, AWAIT_START, AWAIT_JACOBIAN, AWAIT_TRIAL, DONE = 0, 1, 2, 3, 4

# rows of ``vectors`` (VECTORS, n): the iterate, its residual, H F there, the search
# direction -H F, the trial point and its residual, the step just taken, the update's
# scratch (H F at the new point before the new term)
X, F, Z, DIRECTION, X_TRIAL, F_TRIAL, STEP_TAKEN, H_F_NEW = range(8)
VECTORS = 8
# rows of ``terms``: the steps s_i and the w_i of H's factors
STEPS, DIRECTIONS = 0, 1

# ``counts`` (int64): the state, SolveStats' counts, the iteration's own, then the options
(
    STATE,
    ITERATIONS,
    JACOBIANS,
    BACKTRACKS,
    REJECTED,
    SKIPPED_UPDATES,
    SINCE_REFRESH,
    FRESH,
    TERMS,
    TRIALS,
    REASON,
    MARK_STALE,
    NEWTON,
    MAX_ITERATION_COUNT,
    MAX_JACOBIAN_COUNT,
    REFRESH_AFTER,
    QUASI_NEWTON_TRIALS,
    NEWTON_TRIALS,
    CHORD,
) = range(19)
COUNTS = 19

# ``reals`` (float64): the options, the accepted point's norm and merit, the line search's
# alpha and evaluations (judge_trial's ``search``: SEARCH + STEP, SEARCH + EVALUATIONS)
TOLERANCE, SAFEGUARD_SQUARED, NORM, MERIT, SEARCH = 0, 1, 2, 3, 4
REALS = 6


@njit(cache=True)
def apply_inverse_into(lu, piv, kl, ku, terms, count, v, out):  # noqa: ANN001, ANN201
    """out <- H v = (I + w_{k-1} s_{k-1}^T) ... (I + w_0 s_0^T) H_0 v over the first
    k = ``count`` terms: one banded solve in out's storage, then two dot-sized passes per
    term (each term needs the dot of the last one's result). Returns out."""
    copy_to(out, v)
    band_solve_in_place(lu, piv, kl, ku, out)
    for i in range(count):
        add_scaled(out, terms[DIRECTIONS, i], dot(terms[STEPS, i], out))
    return out


@njit(cache=True)
def apply_inverse(lu, piv, kl, ku, terms, count, v):  # noqa: ANN001, ANN201
    """H v (``apply_inverse_into``) in a new array."""
    return apply_inverse_into(lu, piv, kl, ku, terms, count, v, np.empty(v.shape[0]))


@njit(cache=True)
def broyden_update(lu, piv, kl, ku, terms, count, s, f_new, z, safeguard_squared, z_new):  # noqa: ANN001, ANN201, PLR0913
    """Broyden's good update of H for the step s just taken (any length, so damped steps
    too): H+ = H + (s - H y)(s^T H) / (s^T H y) = (I + w s^T) H with
    w = (s - H y) / (s^T H y), and H y = H F_new - H F_old.

    ``z`` holds H F_old on entry and H+ F_new = H F_new + w (s^T H F_new) on return: one
    banded solve per update (no transposed solve: the product form keeps the steps s, not
    H^T s); ``z_new`` is scratch (H F_new). The new term (s, w) goes to terms[:, count];
    returns True (and z = H F_new, no term) when the safeguard skips the update:
    |s^T H y|^2 <= ``safeguard_squared`` |s|^2 |H y|^2, where the term would blow up the
    inverse (its denominator).

    Two passes over the vectors after the solve: the four dot products (s^T H y, |s|^2,
    |H y|^2, s^T H F_new) together, each summed in index order as ``dot`` sums, then w, the
    term and z together.
    """
    apply_inverse_into(lu, piv, kl, ku, terms, count, f_new, z_new)  # H F_new
    n = z.shape[0]
    denom, ss, yy, factor = 0.0, 0.0, 0.0, 0.0
    for i in range(n):
        hy = z_new[i] - z[i]
        denom += s[i] * hy
        ss += s[i] * s[i]
        yy += hy * hy
        factor += s[i] * z_new[i]
    limit = safeguard_squared * ss * yy
    if not (math.isfinite(denom) and denom * denom > limit):
        copy_to(z, z_new)
        return True
    steps, w = terms[STEPS, count], terms[DIRECTIONS, count]
    for i in range(n):
        hy = z_new[i] - z[i]
        steps[i] = s[i]
        w[i] = (s[i] - hy) / denom
        z[i] = z_new[i] + w[i] * factor
    return False


@njit(cache=True)
def _start_search(vectors, counts, reals):  # noqa: ANN001, ANN202
    """Along -H F from the current point: the full step first."""
    trials = counts[NEWTON_TRIALS] if counts[FRESH] else counts[QUASI_NEWTON_TRIALS]
    counts[TRIALS] = min(trials, counts[MAX_ITERATION_COUNT] - counts[ITERATIONS])
    direction, z, x, x_trial = vectors[DIRECTION], vectors[Z], vectors[X], vectors[X_TRIAL]
    for i in range(z.shape[0]):  # and the full step's trial point, x + direction exactly
        direction[i] = -z[i]
        x_trial[i] = x[i] + direction[i]
    reals[SEARCH + STEP] = 1.0
    reals[SEARCH + EVALUATIONS] = 0.0
    counts[STATE] = AWAIT_TRIAL
    return EVALUATE


@njit(cache=True)
def _fresh_direction(vectors, lu, piv, kl, ku, counts, reals):  # noqa: ANN001, ANN202
    """The LU is the Jacobian at x itself: no rank-one terms, z = H_0 F."""
    counts[SINCE_REFRESH] = 0
    counts[TERMS] = 0
    z = vectors[Z]
    copy_to(z, vectors[F])
    band_solve_in_place(lu, piv, kl, ku, z)
    return _start_search(vectors, counts, reals)


@njit(cache=True)
def advance(vectors, terms, lu, piv, kl, ku, row_scales, counts, reals):  # noqa: ANN001, ANN201, PLR0911, PLR0912
    """One leg of the iteration, up to the next thing it needs (module docstring).

    Before the first call: vectors[X] the initial guess, counts zero but for the options,
    FRESH (1: the kept LU is stale or absent, or the method is Newton) and CHORD (1: the
    chord iteration, every direction from the kept LU alone, no update), reals[TOLERANCE]
    and reals[SAFEGUARD_SQUARED]. ``lu``, ``piv`` are dgbtrf's factors (unused until after
    the first REFRESH when FRESH is 1).
    """
    x, f = vectors[X], vectors[F]
    state = counts[STATE]
    if state == START:
        copy_to(vectors[X_TRIAL], x)
        counts[STATE] = AWAIT_START
        return EVALUATE
    if state == AWAIT_JACOBIAN:
        counts[JACOBIANS] += 1
        counts[FRESH] = 1
        return _fresh_direction(vectors, lu, piv, kl, ku, counts, reals)
    # the small exits (a failure's reason, a Jacobian asked for) are written out: a helper
    # kernel each would cost compile time for three lines
    counts[STATE] = DONE
    if state == AWAIT_START:
        copy_to(f, vectors[F_TRIAL])
        norm, merit = scaled_norms(f, row_scales)
        reals[NORM], reals[MERIT] = norm, merit
        if not math.isfinite(norm):
            counts[REASON] = NONFINITE_START
            return FAILED
        if norm < reals[TOLERANCE]:
            return CONVERGED
        if counts[FRESH]:
            counts[STATE] = AWAIT_JACOBIAN
            return REFRESH
        return _fresh_direction(vectors, lu, piv, kl, ku, counts, reals)
    # AWAIT_TRIAL: the residual at the trial point is in vectors[F_TRIAL]
    search = reals[SEARCH : SEARCH + 2]
    f_trial = vectors[F_TRIAL]
    norm_trial, merit_trial = scaled_norms(f_trial, row_scales)
    verdict = judge_trial(search, reals[MERIT], merit_trial, counts[TRIALS])
    if verdict == SHORTER:
        trial_point(x, vectors[DIRECTION], search[STEP], vectors[X_TRIAL])
        counts[STATE] = AWAIT_TRIAL
        return EVALUATE
    evaluations = int(search[EVALUATIONS])
    counts[ITERATIONS] += evaluations
    counts[BACKTRACKS] += evaluations - 1
    newton = counts[NEWTON] != 0
    if verdict == EXHAUSTED:  # no step along this direction lowers the merit enough
        if counts[ITERATIONS] >= counts[MAX_ITERATION_COUNT]:
            counts[REASON] = MAX_ITERATIONS
            return FAILED
        if counts[FRESH]:
            counts[REASON] = NEWTON_DIRECTION
            return FAILED
        if counts[JACOBIANS] >= counts[MAX_JACOBIAN_COUNT]:
            counts[REASON] = MAX_JACOBIANS
            return FAILED
        # the quasi-Newton direction is poor: rebuild at the current, good point
        counts[REJECTED] += 1
        counts[STATE] = AWAIT_JACOBIAN
        return REFRESH
    x_trial, s = vectors[X_TRIAL], vectors[STEP_TAKEN]
    for i in range(x.shape[0]):  # one pass: the step, the new point and its residual
        s[i] = x_trial[i] - x[i]
        x[i] = x_trial[i]
        f[i] = f_trial[i]
    reals[MERIT] = merit_trial
    norm = norm_trial  # f's, computed with the merit above
    reals[NORM] = norm
    counts[SINCE_REFRESH] += 1
    if norm < reals[TOLERANCE]:
        # converging slowly: start the next solve afresh
        counts[MARK_STALE] = 1 if counts[SINCE_REFRESH] > counts[REFRESH_AFTER] // 2 else 0
        return CONVERGED
    if counts[ITERATIONS] >= counts[MAX_ITERATION_COUNT]:
        counts[REASON] = MAX_ITERATIONS
        return FAILED
    if newton or counts[SINCE_REFRESH] >= counts[REFRESH_AFTER]:
        if counts[JACOBIANS] >= counts[MAX_JACOBIAN_COUNT] and not newton:
            counts[REASON] = MAX_JACOBIANS
            return FAILED
        counts[STATE] = AWAIT_JACOBIAN
        return REFRESH
    counts[FRESH] = 0
    if counts[CHORD]:
        # the chord iteration: the kept LU's direction, no rank-one term (z = H_0 F)
        z = vectors[Z]
        copy_to(z, f)
        band_solve_in_place(lu, piv, kl, ku, z)
        return _start_search(vectors, counts, reals)
    skipped = broyden_update(
        lu,
        piv,
        kl,
        ku,
        terms,
        counts[TERMS],
        s,
        f,
        vectors[Z],
        reals[SAFEGUARD_SQUARED],
        vectors[H_F_NEW],
    )
    if skipped:
        counts[SKIPPED_UPDATES] += 1
    else:
        counts[TERMS] += 1
    return _start_search(vectors, counts, reals)


def workspace(
    size: int, refresh_after: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(vectors, terms, counts, reals) for a system of ``size`` unknowns."""
    return (
        np.zeros((VECTORS, size)),
        np.zeros((2, max(refresh_after, 1), size)),
        np.zeros(COUNTS, dtype=np.int64),
        np.zeros(REALS),
    )
