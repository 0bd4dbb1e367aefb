"""The banded Jacobian, the Sherman-Morrison form of Broyden's update, and the step solve."""

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.banded import BandedLU, finite_difference_jacobian
from towflight.numerics.broyden import QuasiNewtonSolver, SolverOptions
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import discrete_equilibrium


@pytest.fixture
def system_and_state():
    env = Environment()
    system = StepSystem(
        CableProperties(), graded_arc_lengths(500.0, 11, 1.15), Drogue(31.0, 0.05, env), env
    )
    x = discrete_equilibrium(system, np.array([150.0, 0.0, 0.0]))
    rng = np.random.default_rng(1)
    _, y = system.split(x)
    perturbed = y + rng.normal(size=y.shape) * np.array(
        [[20.0], [0.01], [0.01], [0.5], [0.5], [0.5]]
    )
    return system, x, system.join(np.zeros(0), perturbed)


def dense_jacobian(fun, x, scales):
    f0 = fun(x)
    J = np.empty((f0.size, x.size))
    for j in range(x.size):
        h = 1.49e-8 * max(abs(x[j]), scales[j])
        xp = x.copy()
        xp[j] += h
        J[:, j] = (fun(xp) - f0) / (xp[j] - x[j])
    return J


def test_coloured_banded_jacobian_equals_column_by_column(system_and_state):
    system, x_old, x_new = system_and_state
    fun = system.step_equations(x_old, np.array([150.0, 3.0, -1.0]), 0.0, 0.1)
    unknown_scales, _ = system.scales(1000.0, 150.0)
    ab = finite_difference_jacobian(fun, x_new, fun(x_new), system.pattern, unknown_scales)
    banded = system.pattern.to_dense(ab)
    dense = dense_jacobian(fun, x_new, unknown_scales)
    # same forward differences, grouped differently: equal to rounding of the quotients
    assert np.allclose(banded, dense, rtol=1e-6, atol=1e-9 * np.abs(dense).max())
    # nothing outside the declared pattern: no equation depends on an unknown the pattern
    # leaves out (the colouring would otherwise mix columns)
    inside = np.zeros_like(dense, dtype=bool)
    for rows, cols in zip(system.pattern.rows, system.pattern.cols, strict=True):
        inside[rows, cols] = True
    assert np.all(dense[~inside] == 0.0)


def test_product_form_inverse_equals_dense_broyden_update():
    """After several updates for arbitrary (s, y), the kept inverse (I + w s^T) ... H_0 is the
    inverse of the Jacobian updated densely by Broyden's good formula."""
    rng = np.random.default_rng(5)
    n = 12
    J = (
        np.diag(rng.uniform(2, 4, n))
        + np.diag(rng.normal(size=n - 1), 1)
        + np.diag(rng.normal(size=n - 1), -1)
    )
    ab = np.zeros((4, n))
    for i in range(n):
        for j in range(max(0, i - 1), min(n, i + 2)):
            ab[1 + 1 + i - j, j] = J[i, j]
    solver = QuasiNewtonSolver.__new__(QuasiNewtonSolver)
    solver.options = SolverOptions()
    solver._lu = BandedLU(ab, 1, 1)
    w_list, s_list = [], []
    J_dense = J.copy()
    for _ in range(4):
        s = rng.normal(size=n)
        y = rng.normal(size=n)
        f_old = rng.normal(size=n)
        # Broyden's good update of the Jacobian itself
        J_dense = J_dense + np.outer(y - J_dense @ s, s) / (s @ s)
        z, skipped = solver._update(
            s, f_old + y, solver._apply(f_old, w_list, s_list), w_list, s_list
        )
        assert not skipped
        assert np.allclose(z, np.linalg.solve(J_dense, f_old + y), rtol=1e-9)
    v = rng.normal(size=n)
    assert len(w_list) == 4
    assert np.allclose(solver._apply(v, w_list, s_list), np.linalg.solve(J_dense, v), rtol=1e-9)


@pytest.mark.parametrize("method", ["broyden", "chord", "newton"])
def test_step_solve_reaches_the_tolerance(system_and_state, method):
    system, x_old, _ = system_and_state
    tow_velocity = np.array([149.0, 5.0, -0.5])
    fun = system.step_equations(x_old, tow_velocity, 0.0, 0.1)
    unknown_scales, row_scales = system.scales(1000.0, 150.0)
    solver = QuasiNewtonSolver(
        system.pattern, unknown_scales, row_scales, SolverOptions(method=method)
    )
    x, stats = solver.solve(fun, x_old)
    assert np.max(np.abs(fun(x)) / row_scales) < 1e-10
    assert stats.iterations >= 1
    # the aircraft-end rows hold: the top node moves with the tow point
    _, y = system.split(x)
    from towflight.cable.equations import from_triad

    assert np.allclose(from_triad(y[3:6, -1], y[1, -1], y[2, -1]), tow_velocity, atol=1e-8)


def test_broyden_chord_and_newton_agree(system_and_state):
    system, x_old, _ = system_and_state
    fun = system.step_equations(x_old, np.array([149.0, 5.0, -0.5]), 0.0, 0.1)
    unknown_scales, row_scales = system.scales(1000.0, 150.0)
    results = []
    for method in ("broyden", "chord", "newton"):
        solver = QuasiNewtonSolver(
            system.pattern,
            unknown_scales,
            row_scales,
            SolverOptions(method=method, tolerance=1e-12),
        )
        results.append(solver.solve(fun, x_old)[0])
    # both at 1e-12 scaled residual; the Jacobian's condition (~1e3) bounds the difference
    for other in results[1:]:
        assert np.allclose(
            results[0] / np.maximum(unknown_scales, 1e-300), other / unknown_scales, atol=1e-8
        )


def test_refresh_builds_in_the_retiring_factors_storage(system_and_state):
    """A rebuilt Jacobian goes into the kept LU's storage (and its narrowed factors into the
    kept narrowed storage when the shape is the same): the factors are then those of a fresh
    factorisation of the same Jacobian, bit for bit, the solves in a run the same as with
    new storage each time, and a saved state is a copy that the next rebuild leaves alone."""
    system, x_old, guess = system_and_state
    tow_velocity = np.array([149.0, 5.0, -0.5])
    unknown_scales, row_scales = system.scales(1000.0, 150.0)
    options = SolverOptions(method="newton")

    class Fresh(QuasiNewtonSolver):
        def _refresh(self, fun, x, f) -> None:  # noqa: ANN001
            self._lu = None  # new storage at every rebuild
            super()._refresh(fun, x, f)

    reusing = QuasiNewtonSolver(system.pattern, unknown_scales, row_scales, options)
    fresh = Fresh(system.pattern, unknown_scales, row_scales, options)
    for k in range(3):
        fun = system.step_equations(x_old, tow_velocity + [0.0, k, 0.0], 0.0, 0.1)
        kept = reusing._lu
        saved = reusing.save_state() if kept is not None else None
        x_reusing, stats = reusing.solve(fun, guess)
        x_fresh, _ = fresh.solve(fun, guess)
        assert stats.jacobians > 1
        assert np.array_equal(x_reusing, x_fresh)
        assert np.array_equal(reusing._lu.lu, fresh._lu.lu)
        assert np.array_equal(reusing._lu.narrow[0], fresh._lu.narrow[0])
        if kept is not None:
            assert np.shares_memory(reusing._lu.lu, kept.lu)  # the storage reused
            assert not np.shares_memory(saved["lu"], kept.lu)
            assert not np.array_equal(saved["lu"], reusing._lu.lu)  # the saved one unchanged
    # the Jacobian built into given storage (stale values there) is the one built anew
    f = fun(x_reusing)
    new = fun.banded_jacobian(x_reusing, f, unknown_scales)
    given = np.full_like(new, 7.0, order="F")
    assert fun.banded_jacobian(x_reusing, f, unknown_scales, given) is given
    assert np.array_equal(given, new)
