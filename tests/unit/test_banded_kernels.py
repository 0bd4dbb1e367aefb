"""The compiled banded substitutions against LAPACK's dgbtrs and a dense solve, and the
vectorised pattern builder against the definition of its fields."""

import numpy as np
import pytest
from scipy.linalg import lapack

from towflight.numerics.banded import BandedLU, BandedPattern
from towflight.numerics.banded_kernels import band_solve, band_solve_transposed


def _band_matrix(size: int, kl: int, ku: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(LAPACK band storage for dgbtrf, the same matrix dense): random, weak diagonal, so
    that partial pivoting interchanges rows and U fills to kl + ku superdiagonals."""
    rng = np.random.default_rng(seed)
    ab = np.zeros((2 * kl + ku + 1, size))
    dense = np.zeros((size, size))
    for j in range(size):
        for i in range(max(0, j - ku), min(size, j + kl + 1)):
            value = rng.standard_normal() + (0.5 if i == j else 0.0)
            ab[kl + ku + i - j, j] = value
            dense[i, j] = value
    return ab, dense


@pytest.mark.parametrize(("size", "kl", "ku"), [(1, 0, 0), (7, 0, 2), (40, 3, 1), (195, 11, 11)])
def test_band_solves_match_dgbtrs_and_dense(size: int, kl: int, ku: int) -> None:
    ab, dense = _band_matrix(size, kl, ku, seed=size)
    lu = BandedLU(ab, kl, ku)
    if size > 7:
        assert np.any(lu.piv != np.arange(size)), "the test should exercise row interchanges"
    rhs = np.random.default_rng(1).standard_normal(size)
    for transposed, kernel in ((0, band_solve), (1, band_solve_transposed)):
        reference, info = lapack.dgbtrs(lu.lu, kl, ku, rhs, lu.piv, trans=transposed)
        assert info == 0
        x = kernel(lu.lu, lu.piv, kl, ku, rhs)
        scale = np.max(np.abs(reference))
        assert np.max(np.abs(x - reference)) <= 1e-12 * scale
        matrix = dense.T if transposed else dense
        assert np.allclose(matrix @ x, rhs, rtol=0.0, atol=1e-9 * np.max(np.abs(rhs)))
        assert np.array_equal(lu.solve(rhs, transposed=bool(transposed)), x)
    assert np.all(rhs == np.random.default_rng(1).standard_normal(size)), "rhs left alone"


def test_pattern_fields_follow_their_definition() -> None:
    """kl, ku and each colour's (row, column) pairs as the docstring defines them, built
    column by column here."""
    rng = np.random.default_rng(3)
    size = 30
    column_rows = [
        np.unique(np.clip(j + rng.integers(-3, 4, size=3), 0, size - 1)) for j in range(size)
    ]
    colour = np.arange(size) % 7
    pattern = BandedPattern.from_columns(column_rows, colour)
    assert pattern.kl == max(int(r.max()) - j for j, r in enumerate(column_rows))
    assert pattern.ku == max(j - int(r.min()) for j, r in enumerate(column_rows))
    for c in range(7):
        members = [j for j in range(size) if colour[j] == c]
        assert np.array_equal(pattern.colours[c], members)
        assert np.array_equal(pattern.rows[c], np.concatenate([column_rows[j] for j in members]))
        assert np.array_equal(
            pattern.cols[c], np.concatenate([np.full(len(column_rows[j]), j) for j in members])
        )
    clash = [np.array([0, 1]), np.array([1, 2])]
    with pytest.raises(ValueError, match="sharing a row"):
        BandedPattern.from_columns(clash, np.array([0, 0]))
