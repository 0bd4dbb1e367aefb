"""LAPACK's banded LU (dgbtf2) and substitutions (dgbtrs), compiled: one call each, no
per-column BLAS call, and no scipy.linalg import (~0.4 s of every process's start).

The factors are dgbtrf's, in its band storage (``ab`` of 2 kl + ku + 1 rows, the diagonal of
U in row kl + ku, U's ku + kl superdiagonals above it, L's multipliers below it) with its
pivots (0-based, as scipy returns them). The algorithm is dgbtrs's (LAPACK 3, the reference
implementation): for A x = b, the row interchanges and unit-lower eliminations column by
column, then the upper-triangular band back substitution (dtbsv); for A^T x = b, U^T first,
then L^T with the interchanges in reverse. Same operations in the same order as the
reference code, so the results agree with dgbtrs to rounding (tests/unit/test_banded_kernels.py).

Why compiled: OpenBLAS's dgbtrs calls a level-2 BLAS routine per column; on this band (a few
tens of entries per column) the call overhead dominates: 4-8 ms for 6000 unknowns against
a few hundred microseconds here (docs/performance.md).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def band_factor(ab, kl, ku):  # noqa: ANN001, ANN201
    """(LU factors in band storage, 0-based pivots, info) of the band matrix ``ab`` (LAPACK
    storage for dgbtrf: 2 kl + ku + 1 rows, A[i, j] at ab[kl + ku + i - j, j]).

    dgbtf2's algorithm (Gaussian elimination with partial pivoting, the row interchanges
    applied to U's columns only as far as the fill reaches); info = k + 1 > 0 if U[k, k] is
    exactly zero (the factorisation is then completed, as LAPACK does).
    """
    n = ab.shape[1]
    lu = np.asfortranarray(ab.copy())
    piv = np.empty(n, dtype=np.int32)
    kv = ku + kl
    info = 0
    # the fill-in rows above the original band of the first columns start at zero
    for j in range(ku + 1, min(kv, n)):
        for i in range(kv - j, kl):
            lu[i, j] = 0.0
    ju = 0  # the last column the interchanges and updates so far have reached
    for j in range(n):
        if j + kv < n:
            for i in range(kl):
                lu[i, j + kv] = 0.0
        km = min(kl, n - 1 - j)
        p = 0
        largest = abs(lu[kv, j])
        for i in range(1, km + 1):
            if abs(lu[kv + i, j]) > largest:
                largest = abs(lu[kv + i, j])
                p = i
        piv[j] = j + p
        if lu[kv + p, j] != 0.0:
            ju = max(ju, min(j + ku + p, n - 1))
            if p != 0:
                for c in range(j, ju + 1):
                    a, b = kv + j + p - c, kv + j - c
                    lu[a, c], lu[b, c] = lu[b, c], lu[a, c]
            if km > 0:
                reciprocal = 1.0 / lu[kv, j]
                for i in range(1, km + 1):
                    lu[kv + i, j] *= reciprocal
                for c in range(j + 1, ju + 1):
                    pivot_row = lu[kv + j - c, c]
                    if pivot_row != 0.0:
                        for i in range(1, km + 1):
                            lu[kv + j + i - c, c] -= lu[kv + i, j] * pivot_row
        elif info == 0:
            info = j + 1
    return lu, piv, info


@njit(cache=True)
def band_solve(lu, piv, kl, ku, rhs):  # noqa: ANN001, ANN201
    """x with A x = rhs, A = P L U from dgbtrf (rhs is not modified)."""
    n = rhs.shape[0]
    b = rhs.copy()
    kd = kl + ku  # row of U's diagonal in the band storage
    if kl > 0:
        for j in range(n - 1):
            lm = min(kl, n - j - 1)
            p = piv[j]
            if p != j:
                b[p], b[j] = b[j], b[p]
            bj = b[j]
            if bj != 0.0:
                for i in range(1, lm + 1):
                    b[j + i] -= lu[kd + i, j] * bj
    width = kl + ku  # U's superdiagonals
    for j in range(n - 1, -1, -1):
        if b[j] != 0.0:
            b[j] /= lu[kd, j]
            temp = b[j]
            for i in range(max(0, j - width), j):
                b[i] -= temp * lu[kd + i - j, j]
    return b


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
