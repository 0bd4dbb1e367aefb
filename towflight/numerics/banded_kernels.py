"""LAPACK's banded LU (dgbtrf) and its substitutions (dgbtrs), compiled: no per-column BLAS call.

``band_factor`` is the unblocked algorithm of dgbtf2 (LAPACK 3, the reference
implementation), which is what dgbtrf itself runs when kl is below its block size (32; the
cable's band has kl = 8): column by column, partial pivoting on the largest |entry| (the first
of equal ones, as idamax), the interchange applied across U's columns reached so far, the
multipliers scaled by the reciprocal pivot, the rank-one update of the trailing band (the
exact zeros among the last multipliers and in U's row left out, as dger leaves out a zero
u: they would change nothing). Its
output (factors, 0-based pivots, info) is dgbtrf's as scipy returns it, so the substitutions
below and a checkpoint's factors work with either.

The factors are dgbtrf's, in its band storage (``ab`` of 2 kl + ku + 1 rows, the diagonal of
U in row kl + ku, U's ku + kl superdiagonals above it, L's multipliers below it) with its
pivots (0-based, as scipy returns them). The algorithm is dgbtrs's (LAPACK 3, the reference
implementation): for A x = b, the row interchanges and unit-lower eliminations column by
column, then the upper-triangular band back substitution (dtbsv); for A^T x = b, U^T first,
then L^T with the interchanges in reverse. Same operations in the same order as the
reference code, so the results agree with dgbtrs to rounding (tests/unit/test_banded_kernels.py).

Why compiled: OpenBLAS's dgbtrs and dgbtrf call level-1/2 BLAS routines per column; on this
band (a few tens of entries per column) the call overhead dominates: dgbtrs took 4-8 ms for
6000 unknowns against a few hundred microseconds here, dgbtrf ~3 ms (docs/performance.md).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def all_finite(ab):  # noqa: ANN001, ANN201
    """Whether every entry of the 2-d array is finite (np.isfinite's test without its
    boolean temporary: 6000 x 25 entries a Jacobian). v - v is 0 for a finite v and NaN for
    an infinite or NaN one; the flags are or-ed without a branch an entry, so the loop is
    vectorised (a quarter to a half off the early-exit loop's time)."""
    bad = False
    for j in range(ab.shape[1]):
        for i in range(ab.shape[0]):
            v = ab[i, j]
            bad |= (v - v) != 0.0
    return not bad


#: the widest band the substitutions keep in registers (``_forward_window``,
#: ``_back_window``): L's multipliers at most this many rows below the diagonal, U at most
#: twice this many above it (a cable's band: kl = ku = 8, narrowed to kl <= 8, kl + ku <= 16);
#: the factorisation keeps this many multipliers (``_eliminate_window``)
WINDOW = 8


@njit(cache=True, inline="always")
def _eliminate_window(ab, j, ju, kv, reach):  # noqa: ANN001, ANN202
    """``band_factor``'s rank-one update of column j's trailing block when it has WINDOW
    multipliers (``reach`` of them up to the last nonzero): the same updates in the same
    order, with the multipliers held in variables rather than loaded again for each of U's
    columns (a quarter off the factorisation at 6000 unknowns, docs/performance.md round 6)."""
    l1, l2, l3, l4 = ab[kv + 1, j], ab[kv + 2, j], ab[kv + 3, j], ab[kv + 4, j]
    l5, l6, l7, l8 = ab[kv + 5, j], ab[kv + 6, j], ab[kv + 7, j], ab[kv + 8, j]
    for t in range(ju - j):
        c = j + 1 + t
        u = ab[kv - 1 - t, c]
        if u != 0.0:
            r = kv - t  # row j + 1's entry in column c
            if reach >= 1:
                ab[r, c] -= l1 * u
            if reach >= 2:
                ab[r + 1, c] -= l2 * u
            if reach >= 3:
                ab[r + 2, c] -= l3 * u
            if reach >= 4:
                ab[r + 3, c] -= l4 * u
            if reach >= 5:
                ab[r + 4, c] -= l5 * u
            if reach >= 6:
                ab[r + 5, c] -= l6 * u
            if reach >= 7:
                ab[r + 6, c] -= l7 * u
            if reach >= 8:
                ab[r + 7, c] -= l8 * u


@njit(cache=True)
def band_factor(ab, kl, ku):  # noqa: ANN001, ANN201
    """P L U of the band matrix in ``ab`` (2 kl + ku + 1 rows, Fortran order: the matrix in
    rows kl ... 2 kl + ku, entry (i, j) at ab[kl + ku + i - j, j]; the top kl rows are U's
    fill-in), overwritten with the factors in dgbtf2's layout. Returns (pivots, info):
    pivots 0-based (row j was interchanged with row pivots[j]), info 0, or k + 1 when U's
    k-th diagonal is exactly zero (the first such k; the factorisation still completes, as
    LAPACK's)."""
    piv, info, _, _ = band_factor_reach(ab, kl, ku)
    return piv, info


@njit(cache=True)
def band_factor_reach(ab, kl, ku):  # noqa: ANN001, ANN201
    """``band_factor`` that also returns the factors' reach, (pivots, info, lower, upper):
    ``band_reach``'s answer, taken column by column as each column is finished (its
    multipliers scaled, its part of U interchanged into place: later columns change
    neither), while the column is in the cache, instead of by a pass of its own over the
    factors afterwards (~0.1 ms at 6000 unknowns, docs/performance.md round 7)."""
    n = ab.shape[1]
    kv = ku + kl  # the row of the diagonal
    piv = np.empty(n, dtype=np.int32)
    info = 0
    # fill-in rows of the first kv columns that lie inside the matrix: zero (later columns
    # are zeroed as the elimination reaches them)
    for j in range(ku + 1, min(kv, n)):
        for i in range(kv - j, kl):
            ab[i, j] = 0.0
    ju = 0  # the last column of U that the interchanges so far reach
    lower, upper = 0, 0  # the reach of the finished columns' nonzeros below and above
    for j in range(n):
        if j + kv < n:
            for i in range(kl):
                ab[i, j + kv] = 0.0
        km = min(kl, n - 1 - j)  # multipliers below the diagonal
        # the pivot: the first of the largest |entries| on and below the diagonal
        jp = 0
        largest = abs(ab[kv, j])
        for i in range(1, km + 1):
            a = abs(ab[kv + i, j])
            if a > largest:
                largest = a
                jp = i
        piv[j] = j + jp
        if ab[kv + jp, j] != 0.0:
            ju = max(ju, min(j + ku + jp, n - 1))
            if jp != 0:
                # rows j and j + jp of the matrix, columns j ... ju (one band row up per
                # column to the right)
                for t in range(ju - j + 1):
                    a = ab[kv + jp - t, j + t]
                    ab[kv + jp - t, j + t] = ab[kv - t, j + t]
                    ab[kv - t, j + t] = a
            if km > 0:
                inverse = 1.0 / ab[kv, j]
                for i in range(kv + 1, kv + km + 1):
                    ab[i, j] *= inverse
                # the multipliers up to the last nonzero one: the exact zeros beyond it
                # (the box scheme's blocks leave some) would change nothing below
                reach = km
                while reach > 0 and ab[kv + reach, j] == 0.0:
                    reach -= 1
                # the trailing block: row j + 1 + i, column j + 1 + t less l_i u_t
                if km == WINDOW:
                    _eliminate_window(ab, j, ju, kv, reach)
                else:
                    for t in range(ju - j):
                        c = j + 1 + t
                        u = ab[kv - 1 - t, c]
                        if u != 0.0:
                            for i in range(reach):
                                ab[kv + i - t, c] -= ab[kv + 1 + i, j] * u
        elif info == 0:
            info = j + 1
        # column j is final: how far its nonzeros reach (``band_reach``'s loops)
        for i in range(min(kl, n - 1 - j), lower, -1):
            if ab[kv + i, j] != 0.0:
                lower = i
                break
        for i in range(min(kv, j), upper, -1):
            if ab[kv - i, j] != 0.0:
                upper = i
                break
    return piv, info, lower, upper


@njit(cache=True)
def band_reach(lu, kl, ku):  # noqa: ANN001, ANN201
    """(lower, upper): how far the factors reach below and above the diagonal, the largest
    row offsets of a nonzero multiplier of L (<= kl) and of a nonzero entry of U (<= kl + ku)
    over all columns. Outside them the band storage holds exact zeros."""
    n = lu.shape[1]
    kd = kl + ku
    lower, upper = 0, 0
    for j in range(n):
        for i in range(min(kl, n - 1 - j), lower, -1):
            if lu[kd + i, j] != 0.0:
                lower = i
                break
        for i in range(min(kd, j), upper, -1):
            if lu[kd - i, j] != 0.0:
                upper = i
                break
    return lower, upper


@njit(cache=True)
def _forward_window(lu, piv, kl, ku, b):  # noqa: ANN001, ANN202, C901, PLR0912, PLR0915
    """L's half of ``band_solve_in_place`` (kl <= WINDOW, b longer than WINDOW + 1): the
    same interchanges and eliminations in the same order, with the WINDOW + 1 entries
    b[j] ... b[j + WINDOW] that column j's interchange and elimination touch held in
    variables (registers) and slid down one entry a column, so that an entry updated by one
    column is not stored and loaded again by the next: each column waits on the last's
    multiply-subtract alone, not on a store to memory and its load (twice the speed at 6000
    unknowns, docs/performance.md round 6). The tail of kl columns is the plain loop's."""
    n = b.shape[0]
    kd = kl + ku
    w0, w1, w2, w3, w4, w5, w6, w7, w8 = b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8]
    last = n - WINDOW - 1  # columns 0 ... last - 1 in the window
    for j in range(last):
        d = piv[j] - j  # the interchange: b[j] with b[j + d], d <= kl
        if d == 0:
            pass
        elif d == 3:  # the box scheme's commonest (numerics/banded.py)
            w0, w3 = w3, w0
        elif d == 1:
            w0, w1 = w1, w0
        elif d == 2:
            w0, w2 = w2, w0
        elif d == 4:
            w0, w4 = w4, w0
        elif d == 5:
            w0, w5 = w5, w0
        elif d == 6:
            w0, w6 = w6, w0
        elif d == 7:
            w0, w7 = w7, w0
        else:
            w0, w8 = w8, w0
        if w0 != 0.0:
            w1 -= lu[kd + 1, j] * w0
            if kl >= 2:
                w2 -= lu[kd + 2, j] * w0
            if kl >= 3:
                w3 -= lu[kd + 3, j] * w0
            if kl >= 4:
                w4 -= lu[kd + 4, j] * w0
            if kl >= 5:
                w5 -= lu[kd + 5, j] * w0
            if kl >= 6:
                w6 -= lu[kd + 6, j] * w0
            if kl >= 7:
                w7 -= lu[kd + 7, j] * w0
            if kl >= 8:
                w8 -= lu[kd + 8, j] * w0
        b[j] = w0
        w0, w1, w2, w3, w4, w5, w6, w7 = w1, w2, w3, w4, w5, w6, w7, w8
        w8 = b[j + WINDOW + 1]
    b[last], b[last + 1], b[last + 2], b[last + 3] = w0, w1, w2, w3
    b[last + 4], b[last + 5], b[last + 6], b[last + 7], b[last + 8] = w4, w5, w6, w7, w8
    for j in range(last, n - 1):
        p = piv[j]
        if p != j:
            b[p], b[j] = b[j], b[p]
        bj = b[j]
        if bj != 0.0:
            for i in range(1, min(kl, n - 1 - j) + 1):
                b[j + i] -= lu[kd + i, j] * bj


@njit(cache=True)
def _back_window(lu, kl, ku, b):  # noqa: ANN001, ANN202, C901, PLR0912, PLR0915
    """U's half of ``band_solve_in_place`` (kl + ku <= 2 WINDOW, b longer than 2 WINDOW + 1):
    the same divisions and updates in the same order, with b[j - 2 WINDOW] ... b[j] in
    variables slid up one entry a column (``_forward_window``). The first 2 WINDOW + 1
    columns are the plain loop's."""
    n = b.shape[0]
    kd = kl + ku
    width = kd  # U's superdiagonals
    j = n - 1
    v0, v1, v2, v3, v4, v5 = b[j], b[j - 1], b[j - 2], b[j - 3], b[j - 4], b[j - 5]
    v6, v7, v8, v9, v10, v11 = b[j - 6], b[j - 7], b[j - 8], b[j - 9], b[j - 10], b[j - 11]
    v12, v13, v14, v15, v16 = b[j - 12], b[j - 13], b[j - 14], b[j - 15], b[j - 16]
    while j > 2 * WINDOW:
        if v0 != 0.0:
            v0 /= lu[kd, j]
            x = v0
            v1 -= x * lu[kd - 1, j]
            if width >= 2:
                v2 -= x * lu[kd - 2, j]
            if width >= 3:
                v3 -= x * lu[kd - 3, j]
            if width >= 4:
                v4 -= x * lu[kd - 4, j]
            if width >= 5:
                v5 -= x * lu[kd - 5, j]
            if width >= 6:
                v6 -= x * lu[kd - 6, j]
            if width >= 7:
                v7 -= x * lu[kd - 7, j]
            if width >= 8:
                v8 -= x * lu[kd - 8, j]
            if width >= 9:
                v9 -= x * lu[kd - 9, j]
            if width >= 10:
                v10 -= x * lu[kd - 10, j]
            if width >= 11:
                v11 -= x * lu[kd - 11, j]
            if width >= 12:
                v12 -= x * lu[kd - 12, j]
            if width >= 13:
                v13 -= x * lu[kd - 13, j]
            if width >= 14:
                v14 -= x * lu[kd - 14, j]
            if width >= 15:
                v15 -= x * lu[kd - 15, j]
            if width >= 16:
                v16 -= x * lu[kd - 16, j]
        b[j] = v0
        v0, v1, v2, v3, v4, v5, v6, v7 = v1, v2, v3, v4, v5, v6, v7, v8
        v8, v9, v10, v11, v12, v13, v14, v15 = v9, v10, v11, v12, v13, v14, v15, v16
        j -= 1
        v16 = b[j - 2 * WINDOW]
    b[j], b[j - 1], b[j - 2], b[j - 3], b[j - 4], b[j - 5] = v0, v1, v2, v3, v4, v5
    b[j - 6], b[j - 7], b[j - 8], b[j - 9], b[j - 10], b[j - 11] = v6, v7, v8, v9, v10, v11
    b[j - 12], b[j - 13], b[j - 14], b[j - 15], b[j - 16] = v12, v13, v14, v15, v16
    for j in range(2 * WINDOW, -1, -1):
        if b[j] != 0.0:
            b[j] /= lu[kd, j]
            temp = b[j]
            for i in range(max(0, j - width), j):
                b[i] -= temp * lu[kd + i - j, j]


@njit(cache=True)
def band_solve_in_place(lu, piv, kl, ku, b):  # noqa: ANN001, ANN201
    """b <- x with A x = rhs, A = P L U from dgbtrf: dgbtrs's operations in its order (the
    interchange and the multipliers of each column, then U's columns from the last, each
    element updated in the same order). A band of kl <= WINDOW and kl + ku <= 2 WINDOW (the
    cable's) runs ``_forward_window`` and ``_back_window``, the same operations with the
    entries in flight kept in registers; others the loops below, where the columns whose
    band lies wholly inside the matrix (all but the last kl of L's, the first kl + ku of
    U's) run loops of fixed length, without the bounds of the band's ends."""
    n = b.shape[0]
    kd = kl + ku  # row of U's diagonal in the band storage
    if 1 <= kl <= WINDOW and 1 <= kd <= 2 * WINDOW and n > 2 * WINDOW + 1:
        _forward_window(lu, piv, kl, ku, b)
        _back_window(lu, kl, ku, b)
        return b
    if kl > 0:
        for j in range(n - 1):
            p = piv[j]
            if p != j:
                b[p], b[j] = b[j], b[p]
            bj = b[j]
            if bj != 0.0:
                if j + kl < n:
                    for i in range(1, kl + 1):
                        b[j + i] -= lu[kd + i, j] * bj
                else:
                    for i in range(1, n - j):
                        b[j + i] -= lu[kd + i, j] * bj
    width = kl + ku  # U's superdiagonals
    for j in range(n - 1, -1, -1):
        if b[j] != 0.0:
            b[j] /= lu[kd, j]
            temp = b[j]
            if j >= width:
                first = j - width
                for i in range(width):
                    b[first + i] -= temp * lu[i, j]
            else:
                for i in range(j):
                    b[i] -= temp * lu[kd + i - j, j]
    return b


@njit(cache=True)
def band_solve(lu, piv, kl, ku, rhs):  # noqa: ANN001, ANN201
    """x with A x = rhs, A = P L U from dgbtrf (rhs is not modified)."""
    return band_solve_in_place(lu, piv, kl, ku, rhs.copy())


@njit(cache=True)
def band_solve_transposed(lu, piv, kl, ku, rhs):  # noqa: ANN001, ANN201
    """x with A^T x = rhs, A = P L U from dgbtrf (rhs is not modified)."""
    n = rhs.shape[0]
    b = rhs.copy()
    kd = kl + ku
    width = kl + ku
    for j in range(n):
        temp = b[j]
        for i in range(max(0, j - width), j):
            temp -= lu[kd + i - j, j] * b[i]
        b[j] = temp / lu[kd, j]
    if kl > 0:
        for j in range(n - 2, -1, -1):
            lm = min(kl, n - j - 1)
            temp = b[j]
            for i in range(1, lm + 1):
                temp -= lu[kd + i, j] * b[j + i]
            b[j] = temp
            p = piv[j]
            if p != j:
                b[p], b[j] = b[j], b[p]
    return b


def warm_up() -> None:
    """Load (or compile) the kernels on a tiny system."""
    lu = np.asfortranarray(np.ones((4, 2)))
    all_finite(lu)
    all_finite(np.ones((4, 2)))
    piv, _ = band_factor(lu, 1, 1)
    band_solve(lu, piv, 1, 1, np.ones(2))
    band_reach(lu, 1, 1)
    band_solve_transposed(lu, piv, 1, 1, np.ones(2))
