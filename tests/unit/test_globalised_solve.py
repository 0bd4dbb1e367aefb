"""The globalised step solve (issue 9): line search, safeguarded update, never a worse point."""

import numpy as np
import pytest
import sympy as sp

from towflight.numerics.banded import BandedLU, BandedPattern
from towflight.numerics.broyden import ConvergenceError, QuasiNewtonSolver, SolverOptions
from towflight.numerics.line_search import backtrack, next_step


def test_backtracking_step_is_the_minimiser_of_the_quadratic_model():
    """phi(a) = |F(x + a d)|^2 modelled by the quadratic through phi(0), phi'(0) = -2 phi(0)
    (the Newton direction's slope) and phi(step): its minimiser, derived here, is what
    next_step returns inside the safeguard [step / 10, step / 2]."""
    a, step, m0, mt = sp.symbols("a step m0 mt", positive=True)
    phi0, slope = m0**2, -2 * m0**2
    c = sp.solve(sp.Eq(phi0 + slope * step + sp.Symbol("c") * step**2, mt**2), sp.Symbol("c"))[0]
    model = phi0 + slope * a + c * a**2
    minimiser = sp.solve(sp.diff(model, a), a)[0]
    for s_val, m0_val, mt_val in [(1.0, 1.0, 1.2), (0.5, 2.0, 2.05), (1.0, 1.0, 0.999)]:
        exact = float(minimiser.subs({step: s_val, m0: m0_val, mt: mt_val}))
        clipped = min(max(exact, 0.1 * s_val), 0.5 * s_val)
        assert next_step(s_val, m0_val, mt_val) == pytest.approx(clipped, rel=1e-12)
    # inside the safeguard the model is used as it is (no clipping): 0.1 < a* < 0.5
    assert 0.1 < next_step(1.0, 1.0, 1.2) < 0.5
    assert next_step(1.0, 1.0, float("nan")) == pytest.approx(0.1)


def test_backtrack_accepts_only_a_sufficient_decrease():
    # F(x) = atan(x): the full Newton step from x = 2 lands at -2 - (1 + 4) (atan 2 - ...)
    def fun(x):
        return np.arctan(x)

    def merit(f):
        return float(np.linalg.norm(f))

    x = np.array([2.0])
    direction = -(1.0 + x**2) * np.arctan(x)  # Newton: -F / F'
    result = backtrack(fun, merit, x, direction, merit(fun(x)), 20)
    assert merit(fun(x + direction)) > merit(fun(x))  # the full step is worse
    assert result.accepted and result.step < 1.0 and result.evaluations > 1
    assert result.merit <= (1.0 - 1e-4 * result.step) * merit(fun(x))


def _diagonal_pattern(n):
    return BandedPattern.from_columns([np.array([j]) for j in range(n)], np.zeros(n, int))


def _coupled_atan(n):
    """F_i = atan(x_i - c_i) + 0.1 (2 x_i - x_{i-1} - x_{i+1}): tridiagonal, with a Jacobian
    diag(atan') + 0.1 L (L the positive semi-definite Laplacian), never singular, so the
    merit |F|^2 has no stationary point but the root."""
    c = np.linspace(-1.0, 1.0, n)

    def fun(x):
        lap = np.zeros(n)
        lap[1:-1] = 2 * x[1:-1] - x[:-2] - x[2:]
        return np.arctan(x - c) + 0.1 * lap

    cols = [np.arange(max(0, j - 1), min(n, j + 2)) for j in range(n)]
    return fun, BandedPattern.from_columns(cols, np.arange(n) % 3)


@pytest.mark.parametrize("method", ["broyden", "newton"])
def test_solve_converges_where_plain_newton_diverges(method):
    n = 8
    fun, pattern = _coupled_atan(n)
    x0 = np.linspace(-1.0, 1.0, n) + 2.0  # atan(x - c) at 2 from its root everywhere
    # plain Newton (full steps, the dense Jacobian) diverges from here: atan's Newton map
    # overshoots once |x - c| > 1.39
    x = x0.copy()
    with pytest.raises(np.linalg.LinAlgError):  # |x| grows until atan' underflows
        for _ in range(20):
            jac = np.column_stack([(fun(x + 1e-7 * e) - fun(x)) / 1e-7 for e in np.eye(n)])
            x = x - np.linalg.solve(jac, fun(x))
    solver = QuasiNewtonSolver(
        pattern, np.ones(n), np.ones(n), SolverOptions(method=method, max_jacobians=20)
    )
    root, stats = solver.solve(fun, x0)
    assert np.max(np.abs(fun(root))) < 1e-10
    assert stats.backtracks > 0  # the line search did the work


def test_failed_solve_never_returns_a_worse_point_than_it_started_from():
    n = 8
    fun, pattern = _coupled_atan(n)
    x0 = np.linspace(-1.0, 1.0, n) + 2.0
    solver = QuasiNewtonSolver(
        pattern, np.ones(n), np.ones(n), SolverOptions(method="broyden", max_iterations=4)
    )
    with pytest.raises(ConvergenceError) as err:
        solver.solve(fun, x0)
    start = np.linalg.norm(fun(x0))
    assert err.value.iterate is not None
    assert np.linalg.norm(fun(err.value.iterate)) < start
    assert err.value.stats.iterations == 4


def _identity_solver(n, safeguard=1e-6):
    ab = np.zeros((1, n))
    ab[0] = 1.0
    solver = QuasiNewtonSolver(
        _diagonal_pattern(n), np.ones(n), np.ones(n), SolverOptions(update_safeguard=safeguard)
    )
    solver._lu = BandedLU(ab, 0, 0)
    return solver


def test_update_of_a_damped_step_is_broydens_good_update():
    """For any step s (a damped one is not -H F), H+ F_new must equal J+^-1 F_new with
    J+ = J + (y - J s) s^T / (s^T s), the dense good update."""
    rng = np.random.default_rng(3)
    n = 6
    solver = _identity_solver(n)
    jac = np.eye(n)
    p_list, q_list = [], []
    f_old = rng.normal(size=n)
    for _ in range(3):
        s = 0.3 * -solver._apply(f_old, p_list, q_list)  # a damped quasi-Newton step
        f_new = rng.normal(size=n)
        y = f_new - f_old
        z_new, skipped = solver._update(
            s, f_new, solver._apply(f_old, p_list, q_list), p_list, q_list
        )
        jac = jac + np.outer(y - jac @ s, s) / (s @ s)
        assert not skipped
        assert np.allclose(z_new, np.linalg.solve(jac, f_new), rtol=1e-9)
        f_old = f_new


def test_update_is_skipped_when_its_denominator_vanishes():
    """s^T H y = 0: the Sherman-Morrison term would divide by zero. A rotation by 90 degrees
    with H = I gives exactly that: H y = R s is orthogonal to s."""
    solver = _identity_solver(2)
    rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    s = np.array([1.0, 0.5])
    f_old = np.array([0.2, -0.3])
    f_new = f_old + rotation @ s
    p_list, q_list = [], []
    z_new, skipped = solver._update(s, f_new, f_old.copy(), p_list, q_list)
    assert skipped and p_list == [] and q_list == []
    assert np.allclose(z_new, f_new)  # H F_new with H = I, unchanged


# --- the equilibrium start's safeguards ---------------------------------------------------
def _tow_system(body="drogue"):
    from towflight.body.drogue import Drogue
    from towflight.cable.mesh import graded_arc_lengths
    from towflight.cable.properties import CableProperties
    from towflight.environment import Environment
    from towflight.simulation.step_system import StepSystem

    env = Environment()
    return StepSystem(
        CableProperties(), graded_arc_lengths(500.0, 21, 1.15), Drogue(31.0, 0.05, env), env
    )


def test_newton_homotopy_reaches_the_discrete_equilibrium_from_far_away():
    """From the steady profile of a 60 m/s tow (depression and tension far off) the homotopy
    F(x) - (1 - lam) F(x0) reaches the same discrete equilibrium Newton finds from the right
    profile, through more than one step in lam."""
    from towflight.numerics.continuation import newton_homotopy
    from towflight.steady.cable_ode import continuous_equilibrium
    from towflight.steady.straight import discrete_equilibrium

    system = _tow_system()
    velocity = np.array([150.0, 0.0, 0.0])
    expected = discrete_equilibrium(system, velocity)
    far = continuous_equilibrium(system, np.array([60.0, 0.0, 0.0]))
    unknown_scales, row_scales = system.scales(1000.0, 150.0)
    solver = QuasiNewtonSolver(
        system.pattern, unknown_scales, row_scales, SolverOptions(method="newton", tolerance=1e-12)
    )
    x = newton_homotopy(lambda z: system.steady_residual(z, velocity), far, solver)
    assert np.max(np.abs(x - expected) / unknown_scales) < 1e-10
    assert np.max(np.abs(far - expected) / unknown_scales) > 0.1  # it was far
    assert solver.total_jacobians >= 3  # lam = 1/2, 1 at least: a real continuation


def test_equilibrium_falls_back_to_the_homotopy_and_says_so_when_all_fails(monkeypatch):
    from towflight.errors import SolverError
    from towflight.steady.straight import discrete_equilibrium

    system = _tow_system()
    velocity = np.array([150.0, 0.0, 0.0])
    expected = discrete_equilibrium(system, velocity)
    solve = QuasiNewtonSolver.solve
    calls = []

    def first_call_fails(self, fun, x0, method=None):
        calls.append(1)
        if len(calls) == 1:
            raise ConvergenceError("forced failure", 1.0)
        return solve(self, fun, x0, method)

    monkeypatch.setattr(QuasiNewtonSolver, "solve", first_call_fails)
    x = discrete_equilibrium(system, velocity)
    assert len(calls) > 2  # the homotopy's steps
    assert np.allclose(x, expected, rtol=1e-10, atol=1e-12)

    def always_fails(self, fun, x0, method=None):
        raise ConvergenceError("forced failure", 1.0)

    monkeypatch.setattr(QuasiNewtonSolver, "solve", always_fails)
    with pytest.raises(SolverError) as err:
        discrete_equilibrium(system, velocity)
    message = str(err.value)
    assert message.startswith("the discrete equilibrium did not converge (Newton with line search")
    assert "homotopy" in message and "taut and far from vertical" in message
    assert "the failure is the solver's" in message


def test_an_unknown_method_is_refused_rather_than_run_as_broyden():
    with pytest.raises(ValueError, match="must be one of broyden, chord, newton"):
        SolverOptions(method="newtn")
