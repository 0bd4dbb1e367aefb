"""The banded substitutions of LAPACK's dgbtrs, compiled: one call, no per-column BLAS call.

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


def warm_up() -> None:
    """Load (or compile) both kernels on a tiny system."""
    lu = np.ones((4, 2))
    piv = np.zeros(2, dtype=np.int32)
    band_solve(lu, piv, 1, 1, np.ones(2))
    band_solve_transposed(lu, piv, 1, 1, np.ones(2))
