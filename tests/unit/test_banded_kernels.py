"""The compiled banded substitutions against LAPACK's dgbtrs and a dense solve, and the
vectorised pattern builder against the definition of its fields."""

import numpy as np
import pytest
from scipy.linalg import lapack

from towflight.numerics.banded import BandedLU, BandedPattern
from towflight.numerics.banded_kernels import (
    WINDOW,
    _back_window,
    _forward_window,
    band_factor,
    band_solve,
    band_solve_in_place,
    band_solve_transposed,
)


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


@pytest.mark.parametrize(
    ("size", "kl", "ku"), [(1, 0, 0), (5, 0, 2), (6, 2, 0), (40, 3, 1), (195, 11, 11), (300, 8, 8)]
)
def test_band_factor_matches_dgbtrf(size: int, kl: int, ku: int) -> None:
    """The compiled factorisation against LAPACK's dgbtrf (scipy): the same pivots, the
    same factors to rounding (dgbtrf's BLAS may fuse multiply-adds), and P L U = A."""
    ab, dense = _band_matrix(size, kl, ku, seed=size + kl)
    reference, reference_piv, info = lapack.dgbtrf(ab, kl, ku)
    assert info == 0
    factors = np.array(ab, order="F")
    piv, info = band_factor(factors, kl, ku)
    assert info == 0
    if size > 7 and kl > 0:
        assert np.any(piv != np.arange(size)), "the test should exercise row interchanges"
    assert np.array_equal(piv, reference_piv)
    assert np.max(np.abs(factors - reference)) <= 1e-12 * np.max(np.abs(reference))
    # P L U = A from the factors themselves (dense, dgbtrs's order of interchanges)
    kv = kl + ku
    upper = np.zeros((size, size))
    for j in range(size):
        for i in range(max(0, j - kv), j + 1):
            upper[i, j] = factors[kv + i - j, j]
    product = upper.copy()
    for j in range(size - 2, -1, -1):  # apply L_j's multipliers then P_j, last first
        lm = min(kl, size - 1 - j)
        product[j + 1 : j + 1 + lm] += np.outer(factors[kv + 1 : kv + 1 + lm, j], product[j])
        p = piv[j]
        product[[j, p]] = product[[p, j]]
    assert np.allclose(product, dense, rtol=0.0, atol=1e-10 * np.max(np.abs(dense)))


def _dgbtf2_loops(ab: np.ndarray, kl: int, ku: int) -> tuple[np.ndarray, np.ndarray]:
    """dgbtf2's reference loops (LAPACK 3), plainly in Python floats, with the exact zeros
    ``band_factor`` leaves out (they change nothing): the arithmetic the compiled
    factorisation must repeat operation for operation. Returns (factors, pivots)."""
    a = [[float(v) for v in row] for row in ab]
    n, kv = ab.shape[1], kl + ku
    for j in range(ku + 1, min(kv, n)):
        for i in range(kv - j, kl):
            a[i][j] = 0.0
    piv = np.arange(n)
    ju = 0
    for j in range(n):
        if j + kv < n:
            for i in range(kl):
                a[i][j + kv] = 0.0
        km = min(kl, n - 1 - j)
        column = [abs(a[kv + i][j]) for i in range(km + 1)]
        jp = column.index(max(column))
        piv[j] = j + jp
        if a[kv + jp][j] == 0.0:
            continue
        ju = max(ju, min(j + ku + jp, n - 1))
        for t in range(ju - j + 1):
            a[kv + jp - t][j + t], a[kv - t][j + t] = a[kv - t][j + t], a[kv + jp - t][j + t]
        inverse = 1.0 / a[kv][j]
        for i in range(kv + 1, kv + km + 1):
            a[i][j] *= inverse
        reach = km  # the multipliers up to the last nonzero one
        while reach > 0 and a[kv + reach][j] == 0.0:
            reach -= 1
        for t in range(ju - j):
            u = a[kv - 1 - t][j + 1 + t]
            if u != 0.0:
                for i in range(reach):
                    a[kv + i - t][j + 1 + t] -= a[kv + 1 + i][j] * u
    return np.array(a), piv


@pytest.mark.parametrize(("size", "kl", "ku"), [(40, 3, 1), (120, 8, 8), (90, 11, 11)])
def test_band_factor_repeats_dgbtf2_operation_for_operation(size: int, kl: int, ku: int):
    """Bit for bit dgbtf2's loops: kl = 8 takes the multipliers in registers
    (``banded_kernels.WINDOW``) in every column but the last eight, kl = 11 in those eight,
    kl = 3 never."""
    ab, _ = _band_matrix(size, kl, ku, seed=3 * size)
    factors = np.array(ab, order="F")
    piv, info = band_factor(factors, kl, ku)
    reference, reference_piv = _dgbtf2_loops(ab, kl, ku)
    assert info == 0
    assert np.array_equal(piv, reference_piv)
    assert np.array_equal(factors, reference)


def test_banded_lu_reports_a_zero_pivot_as_dgbtrf() -> None:
    """A column of zeros (it stays zero through the elimination, so its pivot is exactly
    zero): the same info as dgbtrf, reported as a singular Jacobian naming the unknown; a
    non-finite entry is refused before factoring."""
    size, kl, ku = 30, 2, 3
    ab, _ = _band_matrix(size, kl, ku, seed=7)
    column = 17
    ab[:, column] = 0.0
    *_, reference_info = lapack.dgbtrf(ab, kl, ku)
    _, info = band_factor(np.array(ab, order="F"), kl, ku)
    assert info == reference_info > 0
    with pytest.raises(np.linalg.LinAlgError, match=f"unknown {reference_info - 1}"):
        BandedLU(ab, kl, ku)
    ab[0, 0] = np.nan
    with pytest.raises(FloatingPointError):
        BandedLU(ab, kl, ku)


def test_banded_lu_leaves_its_input_unless_told() -> None:
    ab, _ = _band_matrix(50, 3, 2, seed=5)
    kept = ab.copy()
    lu = BandedLU(ab, 3, 2)
    assert np.array_equal(ab, kept)
    fortran = np.array(ab, order="F")
    again = BandedLU(fortran, 3, 2, overwrite=True)
    assert np.shares_memory(again.lu, fortran)
    assert np.array_equal(again.lu, lu.lu) and np.array_equal(again.piv, lu.piv)


def test_band_factor_matches_dgbtrf_on_a_step_jacobian() -> None:
    """A real step's Jacobian (100 nodes, a drogue, the tow point turning): the same pivots
    as dgbtrf (there are interchanges), factors equal to rounding, and the solve through
    them matches dgbtrs."""
    from towflight.body.drogue import Drogue
    from towflight.cable.mesh import graded_arc_lengths
    from towflight.cable.properties import CableProperties
    from towflight.environment import Environment
    from towflight.simulation.step_system import StepSystem
    from towflight.steady.straight import discrete_equilibrium

    env = Environment()
    nodes = 100
    arc = graded_arc_lengths(500.0, nodes, 1.15 ** (30.0 / (nodes - 1)))
    system = StepSystem(CableProperties(), arc, Drogue(31.0, 0.05, env), env)
    x = discrete_equilibrium(system, np.array([150.0, 0.0, 0.0]))
    fun = system.step_equations(x, np.array([150.0, 1.0, 0.0]), 0.0, 0.1)
    f0 = fun(x)
    scales, _ = system.scales(1000.0, 150.0)
    ab = fun.banded_jacobian(x, f0, scales)
    kl, ku = system.pattern.kl, system.pattern.ku
    reference, reference_piv, info = lapack.dgbtrf(ab, kl, ku)
    assert info == 0
    lu = BandedLU(ab, kl, ku)
    assert np.any(lu.piv != np.arange(x.size))
    assert np.array_equal(lu.piv, reference_piv)
    assert np.max(np.abs(lu.lu - reference)) <= 1e-13 * np.max(np.abs(reference))
    loops, loops_piv = _dgbtf2_loops(ab, kl, ku)  # and dgbtf2's loops bit for bit
    assert np.array_equal(lu.lu, loops) and np.array_equal(lu.piv, loops_piv)
    solution, _ = lapack.dgbtrs(reference, kl, ku, f0, reference_piv)
    assert np.allclose(lu.solve(f0), solution, rtol=1e-10, atol=1e-12 * np.abs(solution).max())
    # the narrowed storage: fewer rows here, and the same solve as over the whole band
    assert lu.narrow[0].shape[0] < lu.lu.shape[0]
    assert np.array_equal(lu.solve(f0), band_solve(lu.lu, lu.piv, kl, ku, f0))


def _dgbtrs_loops(lu: np.ndarray, piv: np.ndarray, kl: int, ku: int, rhs: np.ndarray) -> list:
    """dgbtrs's reference loops (no transpose), plainly in Python floats: the arithmetic the
    compiled substitutions must repeat operation for operation."""
    n = rhs.size
    b = [float(v) for v in rhs]
    kd = kl + ku
    for j in range(n - 1):
        p = int(piv[j])
        b[p], b[j] = b[j], b[p]
        for i in range(1, min(kl, n - j - 1) + 1):
            b[j + i] -= float(lu[kd + i, j]) * b[j]
    for j in range(n - 1, -1, -1):
        if b[j] != 0.0:
            b[j] /= float(lu[kd, j])
            for i in range(max(0, j - kd), j):
                b[i] -= b[j] * float(lu[kd + i - j, j])
    return b


#: bands on both sides of the substitutions' register windows (``banded_kernels.WINDOW``:
#: kl <= 8, kl + ku <= 16 and more than 17 unknowns run in registers) and at their edges
SOLVE_CASES = [
    (3, 2, 2),
    (17, 3, 2),
    (18, 8, 8),
    (40, 3, 1),
    (60, 1, 0),
    (61, 8, 0),
    (70, 5, 11),
    (80, 9, 2),
    (90, 4, 13),
    (195, 8, 8),
]


@pytest.mark.parametrize(("size", "kl", "ku"), SOLVE_CASES)
def test_band_solve_in_place_repeats_dgbtrs_operation_for_operation(size, kl, ku) -> None:
    ab, _ = _band_matrix(size, kl, ku, seed=11 * size)
    lu = BandedLU(ab, kl, ku)
    rng = np.random.default_rng(4)
    for rhs in (rng.standard_normal(size), np.where(rng.random(size) < 0.3, 0.0, 1.0)):
        # the second with runs of exact zeros: the columns the substitutions skip
        b = rhs.copy()
        assert band_solve_in_place(lu.lu, lu.piv, kl, ku, b) is b
        assert np.array_equal(b, _dgbtrs_loops(lu.lu, lu.piv, kl, ku, rhs))
        assert np.array_equal(band_solve(lu.lu, lu.piv, kl, ku, rhs), b)
        reference, info = lapack.dgbtrs(lu.lu, kl, ku, rhs, lu.piv)
        assert info == 0
        assert np.max(np.abs(b - reference)) <= 1e-12 * np.max(np.abs(reference))
        if 1 <= kl <= WINDOW and kl + ku <= 2 * WINDOW and size > 2 * WINDOW + 1:
            # the register windows themselves, called directly
            windowed = rhs.copy()
            _forward_window(lu.lu, lu.piv, kl, ku, windowed)
            _back_window(lu.lu, kl, ku, windowed)
            assert np.array_equal(windowed, b)


def test_narrowed_factors_follow_their_definition_and_leave_the_solve_unchanged() -> None:
    """The factors' reach against a search of the whole band storage, the narrowed storage
    holding every nonzero of the factors, and the substitutions through it bitwise those
    over the whole band."""
    from towflight.numerics.banded_kernels import band_reach

    size, kl, ku = 120, 4, 3
    ab, _ = _band_matrix(size, kl, ku, seed=9)
    kd = kl + ku
    # the outermost diagonals empty, as a step Jacobian's blocks leave them
    ab[kd + kl, :] = 0.0
    ab[kl, :] = 0.0
    ab[kl + 1, :] = 0.0
    lu = BandedLU(ab, kl, ku)
    rows = np.flatnonzero(np.any(lu.lu != 0.0, axis=1))
    lower, upper = band_reach(lu.lu, kl, ku)
    assert (lower, upper) == (rows.max() - kd, kd - rows.min())
    assert lower < kl and upper < kd, "the test should narrow the band"
    narrow, piv, narrow_kl, narrow_ku = lu.narrow
    assert np.array_equal(piv, lu.piv)
    assert narrow.shape[0] == 2 * narrow_kl + narrow_ku + 1 < lu.lu.shape[0]
    assert narrow_kl == lower and narrow_kl + narrow_ku == max(upper, lower)
    # the same entries in the same diagonals: (i, j) at narrow[narrow_kd + i - j, j]
    offset = kd - (narrow_kl + narrow_ku)
    assert np.array_equal(narrow, lu.lu[offset : offset + narrow.shape[0]])
    assert not np.any(np.delete(lu.lu, range(offset, offset + narrow.shape[0]), axis=0))
    rhs = np.random.default_rng(8).standard_normal(size)
    whole = band_solve(lu.lu, lu.piv, kl, ku, rhs)
    assert np.array_equal(band_solve(*lu.narrow, rhs), whole)
    assert np.array_equal(lu.solve(rhs), whole)
    restored = BandedLU.from_factors(lu.lu, lu.piv, kl, ku)
    assert np.array_equal(restored.narrow[0], narrow) and restored.narrow[2:] == lu.narrow[2:]


@pytest.mark.parametrize(
    ("size", "kl", "ku", "emptied"),
    [
        (1, 0, 0, ()),
        (40, 3, 1, ()),
        (120, 4, 3, (0, 1, -1)),
        (300, 8, 8, (0, -1)),
        (60, 11, 2, (-1, -2)),
    ],
)
def test_the_factorisation_takes_the_reach_that_a_search_of_its_factors_finds(
    size: int, kl: int, ku: int, emptied: tuple[int, ...]
) -> None:
    """``band_factor_reach`` takes the factors' reach column by column as it finishes them:
    the same (lower, upper) as ``band_reach``'s search of the finished factors and as the
    nonzero rows of the band storage, and the same factors and pivots as ``band_factor``;
    with outer diagonals of the matrix emptied (as a step Jacobian's blocks leave them)
    and without."""
    from towflight.numerics.banded_kernels import band_factor_reach, band_reach

    ab, _ = _band_matrix(size, kl, ku, seed=size + kl)
    for row in emptied:  # a diagonal of the matrix: rows kl ... 2 kl + ku of the storage
        ab[kl + row if row >= 0 else ab.shape[0] + row, :] = 0.0
    factors = np.array(ab, order="F")
    piv, info, lower, upper = band_factor_reach(factors, kl, ku)
    plain = np.array(ab, order="F")
    plain_piv, plain_info = band_factor(plain, kl, ku)
    assert np.array_equal(factors, plain) and np.array_equal(piv, plain_piv)
    assert info == plain_info == 0
    assert (lower, upper) == band_reach(factors, kl, ku)
    kd = kl + ku
    rows = np.flatnonzero(np.any(factors != 0.0, axis=1))
    assert (lower, upper) == (max(rows.max() - kd, 0), max(kd - rows.min(), 0))
    if emptied:
        assert lower < kl or upper < kd, "the test should narrow the band"


def test_all_finite_finds_every_kind_of_non_finite_entry_anywhere() -> None:
    """The branch-free test: NaN, +inf, -inf in the first, a middle and the last entry of a
    Fortran-ordered band; finite extremes (the largest double, subnormals, -0.0) pass."""
    from towflight.numerics.banded_kernels import all_finite

    ab = np.asfortranarray(np.random.default_rng(4).standard_normal((25, 300)))
    ab[3, 7], ab[4, 8], ab[5, 9] = np.finfo(float).max, 5e-324, -0.0
    assert all_finite(ab)
    for bad in (np.nan, np.inf, -np.inf):
        for place in ((0, 0), (12, 150), (24, 299)):
            spoilt = ab.copy(order="F")
            spoilt[place] = bad
            assert not all_finite(spoilt), (bad, place)
