"""Banded Jacobians by coloured finite differences, and their LU factors (LAPACK gbtrf).

Nothing here knows about cables: a ``BandedPattern`` says which rows each unknown enters, the
columns are grouped into colours that share no row, and one residual evaluation per colour
gives every entry of those columns. For the box scheme that is 12 evaluations (6 unknowns per
node, nodes of alternate parity) plus one per body unknown, whatever the number of nodes, so a
Jacobian costs O(nodes) work. The LU of a band of half-widths (kl, ku) also costs O(n).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from towflight.numerics.banded_kernels import (
    all_finite,
    band_factor_reach,
    band_reach,
    band_solve,
    band_solve_transposed,
)


@dataclass(frozen=True)
class BandedPattern:
    """Sparsity of a banded Jacobian and a column colouring for finite differences.

    Attributes:
        size: number of unknowns (= number of equations).
        kl, ku: lower and upper half-bandwidths.
        colours: for each colour, the columns perturbed together.
        rows, cols: for each colour, the (row, column) pairs its evaluation determines.
    """

    size: int
    kl: int
    ku: int
    colours: tuple[np.ndarray, ...]
    rows: tuple[np.ndarray, ...]
    cols: tuple[np.ndarray, ...]

    @classmethod
    def from_columns(cls, column_rows: Sequence[np.ndarray], colour: np.ndarray) -> BandedPattern:
        """Build from the rows each column enters and a colour per column.

        Raises ValueError if two columns of one colour share a row (the colouring would mix
        their derivatives).
        """
        size = len(column_rows)
        colour = np.asarray(colour)
        # every (row, column) entry at once: no Python loop over the columns (a 1000-node
        # cable has 6000 of them, and this runs at every start and remesh)
        entry_rows = np.concatenate([np.asarray(r) for r in column_rows])
        entry_cols = np.repeat(np.arange(size), [len(r) for r in column_rows])
        kl = int(np.max(entry_rows - entry_cols))
        ku = int(np.max(entry_cols - entry_rows))
        entry_colour = colour[entry_cols]
        colours, rows, cols = [], [], []
        for c in np.unique(colour):
            members = np.flatnonzero(colour == c)
            # column order, and each column's rows in their given order (as concatenated)
            in_colour = entry_colour == c
            r = entry_rows[in_colour]
            if np.unique(r).size != r.size:
                raise ValueError(f"colour {c} has columns sharing a row")
            colours.append(members)
            rows.append(r)
            cols.append(entry_cols[in_colour])
        return cls(size, max(kl, 0), max(ku, 0), tuple(colours), tuple(rows), tuple(cols))

    def to_dense(self, ab: np.ndarray) -> np.ndarray:
        """The full matrix from LAPACK band storage (for tests and diagnostics only)."""
        dense = np.zeros((self.size, self.size))
        for r, c in zip(self.rows, self.cols, strict=True):
            dense[r, c] = ab[self.kl + self.ku + r - c, c]
        return dense


def finite_difference_jacobian(
    fun: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    f0: np.ndarray,
    pattern: BandedPattern,
    scales: np.ndarray,
) -> np.ndarray:
    """Forward-difference Jacobian of ``fun`` at ``x`` in LAPACK band storage for gbtrf.

    ``scales`` are typical magnitudes of the unknowns; the step is sqrt(eps) times the larger of
    |x| and the scale, which balances truncation and rounding to ~1e-8 relative.
    """
    kl, ku = pattern.kl, pattern.ku
    ab = np.zeros((2 * kl + ku + 1, pattern.size), order="F")  # BandedLU's layout
    step = 1.49e-8 * np.maximum(np.abs(x), scales)
    for members, rows, cols in zip(pattern.colours, pattern.rows, pattern.cols, strict=True):
        xp = x.copy()
        xp[members] += step[members]
        # the representable step, so the quotient uses the perturbation actually applied
        h = xp[members] - x[members]
        hcol = np.empty(pattern.size)
        hcol[members] = h
        df = fun(xp) - f0
        ab[kl + ku + rows - cols, cols] = df[rows] / hcol[cols]
    return ab


class BandedLU:
    """LU factors of a band matrix (LAPACK dgbtrf's algorithm, compiled:
    ``banded_kernels.band_factor``), reusable for many right-hand sides.

    ``ab`` is LAPACK's band storage for dgbtrf (2 kl + ku + 1 rows); it is left alone unless
    ``overwrite`` (then, if it is a Fortran-ordered float array, its storage becomes the
    factors': no copy); the ``narrow`` argument, an earlier factorisation's narrowed
    storage, takes the narrowed factors when it has their shape (no fresh pages to fault
    in). ``lu`` and ``piv`` are dgbtrf's factors and 0-based pivots (what a checkpoint
    keeps). The attribute ``narrow`` = (lu, piv, kl, ku) holds the same factors in the narrowest
    band storage that holds them, what the substitutions take: a step Jacobian's factors
    reach 7 of L's 8 subdiagonals and 10 of U's 16 superdiagonals (partial pivoting within
    the box scheme's blocks), so 18 of the 25 rows, and the loops of every column run over
    those alone (with the fixed-length loops, a third off a substitution at 6000 unknowns).
    """

    def __init__(
        self,
        ab: np.ndarray,
        kl: int,
        ku: int,
        overwrite: bool = False,
        narrow: np.ndarray | None = None,
    ) -> None:
        if not all_finite(ab):
            raise FloatingPointError("the Jacobian has non-finite entries")
        if ab.shape[0] != 2 * kl + ku + 1:
            raise ValueError(
                f"band storage of {ab.shape[0]} rows: kl = {kl}, ku = {ku} need {2 * kl + ku + 1}"
            )
        self.kl, self.ku = kl, ku
        if overwrite:
            self.lu = np.asfortranarray(ab, dtype=np.float64)
        else:
            self.lu = np.array(ab, dtype=np.float64, order="F")
        self.piv, info, lower, upper = band_factor_reach(self.lu, kl, ku)
        if info > 0:
            raise np.linalg.LinAlgError(f"singular Jacobian (zero pivot at unknown {info - 1})")
        self.narrow = _narrowed(self.lu, self.piv, kl, ku, narrow, (lower, upper))

    @classmethod
    def from_factors(cls, lu: np.ndarray, piv: np.ndarray, kl: int, ku: int) -> BandedLU:
        """The factors of an earlier factorisation (a checkpoint), without refactoring."""
        self = cls.__new__(cls)
        self.kl, self.ku, self.lu, self.piv = kl, ku, np.asfortranarray(lu), piv
        self.narrow = _narrowed(self.lu, piv, kl, ku)
        return self

    def solve(self, rhs: np.ndarray, transposed: bool = False) -> np.ndarray:
        """x with A x = rhs (or A^T x = rhs): dgbtrs's substitutions, compiled
        (numerics/banded_kernels.py; LAPACK's own makes a BLAS call per column)."""
        rhs = np.ascontiguousarray(rhs, dtype=float)
        if transposed:
            return band_solve_transposed(self.lu, self.piv, self.kl, self.ku, rhs)
        return band_solve(*self.narrow, rhs)


def _narrowed(
    lu: np.ndarray,
    piv: np.ndarray,
    kl: int,
    ku: int,
    out: np.ndarray | None = None,
    reach: tuple[int, int] | None = None,
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """(lu, piv, kl, ku) of the same factors in the fewest rows of dgbtrf's layout: kl the
    reach of L's multipliers, kl + ku that of U (``banded_kernels.band_reach``, or ``reach``
    when the factorisation took it); the rows left out hold exact zeros, so the
    substitutions give bitwise the same result. In ``out`` if it is a Fortran-ordered array
    of their shape, else in a new one."""
    lower, upper = band_reach(lu, kl, ku) if reach is None else reach
    narrow_kl, narrow_ku = lower, max(upper - lower, 0)
    diagonal = kl + ku
    rows = slice(diagonal - narrow_kl - narrow_ku, diagonal + narrow_kl + 1)
    shape = (2 * narrow_kl + narrow_ku + 1, lu.shape[1])
    if out is None or out.shape != shape or not out.flags.f_contiguous or out is lu:
        return np.asfortranarray(lu[rows]), piv, narrow_kl, narrow_ku
    out[...] = lu[rows]
    return out, piv, narrow_kl, narrow_ku
