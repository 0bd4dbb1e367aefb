"""The compiled Broyden iteration (numerics/broyden_kernel.py) driven by hand, action by action,
on problems with known roots; and the compiled step solve of a drogue against the Python one."""

import numpy as np
import pytest
from scipy.linalg import lapack

from towflight.numerics import broyden_kernel as bk
from towflight.numerics.banded import BandedPattern
from towflight.numerics.broyden import QuasiNewtonSolver, SolverOptions, start_iteration


def _start(x0, *, fresh=True, newton=False, options=None, chord=False):
    opts = options or SolverOptions()
    vectors, terms, counts, reals = bk.workspace(x0.size, opts.refresh_after)
    start_iteration(vectors, counts, reals, x0, opts, fresh, newton, chord)
    return vectors, terms, counts, reals


def _factors(dense):
    """dgbtrf's factors of a dense matrix stored as a full band."""
    n = dense.shape[0]
    kl = ku = n - 1
    ab = np.zeros((2 * kl + ku + 1, n))
    for i in range(n):
        for j in range(n):
            ab[kl + ku + i - j, j] = dense[i, j]
    lu, piv, info = lapack.dgbtrf(ab, kl, ku)
    assert info == 0
    return np.asfortranarray(lu), piv, kl, ku


def _drive(fun, jacobian, work, factors=None, row_scales=None):
    """The reverse-communication loop, written out; returns (final action, the actions
    seen, the points evaluated, SINCE_REFRESH at each REFRESH)."""
    vectors, terms, counts, reals = work
    n = vectors.shape[1]
    row_scales = np.ones(n) if row_scales is None else row_scales
    lu, piv, kl, ku = factors or _factors(np.eye(n))
    actions, points, since = [], [], []
    while True:
        action = bk.advance(vectors, terms, lu, piv, kl, ku, row_scales, counts, reals)
        actions.append(action)
        if action == bk.EVALUATE:
            points.append(vectors[bk.X_TRIAL].copy())
            vectors[bk.F_TRIAL] = fun(vectors[bk.X_TRIAL])
        elif action == bk.REFRESH:
            since.append(int(counts[bk.SINCE_REFRESH]))
            lu, piv, kl, ku = _factors(jacobian(vectors[bk.X]))
        else:
            return action, actions, points, since


def _coupled_atan(root):
    """F = atan(x - r) + 0.1 L (x - r), L the path Laplacian: the root is r exactly."""
    n = root.size
    lap = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)

    def fun(x):
        return np.arctan(x - root) + 0.1 * lap @ (x - root)

    def jacobian(x):
        return np.diag(1.0 / (1.0 + (x - root) ** 2)) + 0.1 * lap

    return fun, jacobian


def test_kernel_finds_a_known_root_asking_for_one_jacobian():
    root = np.linspace(-1.0, 1.0, 6)
    fun, jacobian = _coupled_atan(root)
    work = _start(root + 0.3)
    action, actions, _, _ = _drive(fun, jacobian, work)
    vectors, _, counts, reals = work
    assert action == bk.CONVERGED
    assert np.max(np.abs(vectors[bk.X] - root)) < 1e-9
    assert reals[bk.NORM] < 1e-10 and reals[bk.NORM] == np.max(np.abs(fun(vectors[bk.X])))
    # the start's residual, one Jacobian (fresh start), then Broyden iterations alone
    assert actions[:2] == [bk.EVALUATE, bk.REFRESH] and actions.count(bk.REFRESH) == 1
    assert counts[bk.JACOBIANS] == 1
    assert counts[bk.ITERATIONS] == actions.count(bk.EVALUATE) - 1  # the start is not one
    assert counts[bk.TERMS] == counts[bk.ITERATIONS] - 1  # an update after each but the last


def test_kernel_converged_start_asks_for_nothing():
    root = np.array([0.5, -0.5])
    fun, jacobian = _coupled_atan(root)
    action, actions, _, _ = _drive(fun, jacobian, _start(root.copy()))
    assert action == bk.CONVERGED and actions == [bk.EVALUATE, bk.CONVERGED]


def test_a_wrong_jacobian_fails_the_newton_line_search_at_the_start_point():
    """Given the LU of -J on a REFRESH, -H F is an ascent direction: every trial raises the
    merit, and after newton_trials evaluations the kernel fails with the start kept."""
    root = np.linspace(-1.0, 1.0, 4)
    fun, jacobian = _coupled_atan(root)
    x0 = root + 0.2
    work = _start(x0)
    action, actions, points, _ = _drive(fun, lambda x: -jacobian(x), work)
    vectors, _, counts, _ = work
    assert action == bk.FAILED and counts[bk.REASON] == bk.NEWTON_DIRECTION
    assert counts[bk.ITERATIONS] == SolverOptions().newton_trials
    assert counts[bk.BACKTRACKS] == counts[bk.ITERATIONS] - 1
    assert np.array_equal(vectors[bk.X], x0)  # never a rejected point
    # the trials shrink along one direction: each point is x0 + alpha d, alpha decreasing
    steps = [np.linalg.norm(p - x0) for p in points[1:]]
    assert all(b < a for a, b in zip(steps, steps[1:], strict=False))


def test_a_poor_broyden_direction_is_rejected_for_a_jacobian_at_the_current_point():
    """A kept LU of -J (not fresh): after quasi_newton_trials failed trials the kernel asks for
    a Jacobian at the same, unchanged point, counts a rejection, and then converges."""
    root = np.linspace(-1.0, 1.0, 4)
    fun, jacobian = _coupled_atan(root)
    x0 = root + 0.2
    work = _start(x0, fresh=False)
    action, actions, _, since = _drive(fun, jacobian, work, factors=_factors(-jacobian(x0)))
    vectors, _, counts, _ = work
    trials = SolverOptions().quasi_newton_trials
    assert actions[: 2 + trials] == [bk.EVALUATE] * (1 + trials) + [bk.REFRESH]
    assert counts[bk.REJECTED] == 1 and since[0] == 0
    assert action == bk.CONVERGED and np.max(np.abs(vectors[bk.X] - root)) < 1e-9


def test_an_update_whose_denominator_vanishes_is_skipped():
    """F = x - b (J = I) and a kept H = [[1, -3], [0.5, 1]] from F = (1, 0): the full step
    s = -H F = -(1, 0.5) lowers |F| from 1 to 0.5, and s^T H y = s^T H s = 0 (y = s), so the
    Sherman-Morrison term would divide by zero: the update is skipped, H kept."""
    b = np.array([2.0, -1.0])
    h = np.array([[1.0, -3.0], [0.5, 1.0]])
    work = _start(b + np.array([1.0, 0.0]), fresh=False)
    vectors, terms, counts, reals = work
    lu, piv, kl, ku = _factors(np.linalg.inv(h))
    ones = np.ones(2)
    assert bk.advance(vectors, terms, lu, piv, kl, ku, ones, counts, reals) == bk.EVALUATE
    vectors[bk.F_TRIAL] = vectors[bk.X_TRIAL] - b
    assert bk.advance(vectors, terms, lu, piv, kl, ku, ones, counts, reals) == bk.EVALUATE
    assert np.allclose(vectors[bk.X_TRIAL], b + np.array([0.0, -0.5]), atol=1e-15)
    vectors[bk.F_TRIAL] = vectors[bk.X_TRIAL] - b
    assert bk.advance(vectors, terms, lu, piv, kl, ku, ones, counts, reals) == bk.EVALUATE
    assert counts[bk.SKIPPED_UPDATES] == 1 and counts[bk.TERMS] == 0
    assert counts[bk.ITERATIONS] == 1 and counts[bk.BACKTRACKS] == 0
    # the next direction is H F_new with the unchanged H
    assert np.allclose(vectors[bk.Z], h @ np.array([0.0, -0.5]), rtol=1e-14)


def test_the_chord_iteration_takes_every_direction_from_the_kept_lu():
    """From a kept LU of J(x0) (not fresh), the chord iteration's every direction is
    -J(x0)^-1 F at the current point (the banded solve's bits: no rank-one term is ever
    kept, no update skipped), its steps are full ones, it converges linearly, more slowly
    than Broyden's from the same LU, and to the root."""
    from towflight.numerics.banded_kernels import band_solve

    root = np.linspace(-1.0, 1.0, 6)
    fun, jacobian = _coupled_atan(root)
    x0 = root + 0.05
    factors = _factors(jacobian(x0))
    work = _start(x0, fresh=False, chord=True)
    vectors, terms, counts, reals = work
    ones = np.ones(root.size)
    steps = []
    while True:
        action = bk.advance(vectors, terms, *factors, ones, counts, reals)
        if action != bk.EVALUATE:
            break
        if counts[bk.STATE] == bk.AWAIT_TRIAL and reals[bk.SEARCH + 1] == 0.0:
            # a new search: its direction from the kept factors alone
            expected = -band_solve(*factors, vectors[bk.F])
            assert np.array_equal(vectors[bk.DIRECTION], expected)
            steps.append(np.linalg.norm(expected))
        vectors[bk.F_TRIAL] = fun(vectors[bk.X_TRIAL])
    assert action == bk.CONVERGED and np.max(np.abs(vectors[bk.X] - root)) < 1e-9
    assert counts[bk.TERMS] == 0 and counts[bk.SKIPPED_UPDATES] == 0
    assert counts[bk.JACOBIANS] == 0 and counts[bk.BACKTRACKS] == 0
    ratios = [b / a for a, b in zip(steps, steps[1:], strict=False)]
    assert all(r < 0.5 for r in ratios) and max(ratios) > 1e-3  # linear, not quadratic
    broyden_work = _start(x0, fresh=False)
    _drive(fun, jacobian, broyden_work, factors=factors)
    assert broyden_work[2][bk.ITERATIONS] < counts[bk.ITERATIONS]


def test_the_jacobian_is_rebuilt_after_refresh_after_iterations():
    root = np.linspace(-1.0, 1.0, 5)
    fun, jacobian = _coupled_atan(root)
    options = SolverOptions(refresh_after=2, max_jacobians=10)
    work = _start(root + 1.0, options=options)
    action, actions, _, since = _drive(fun, jacobian, work)
    vectors, _, counts, _ = work
    assert action == bk.CONVERGED and np.max(np.abs(vectors[bk.X] - root)) < 1e-9
    assert counts[bk.REJECTED] == 0
    # the start's REFRESH, then one each time two iterations ran without one
    assert since[0] == 0 and len(since) >= 2 and all(s == 2 for s in since[1:])
    assert counts[bk.JACOBIANS] == len(since)


def test_a_non_finite_trial_is_a_failed_trial_and_the_step_shrinks_tenfold():
    """F = log x from x = 5: the Newton step lands at x < 0 (NaN); the next trial is at a tenth
    of the step (line_search.next_step), where the merit falls."""
    x0 = np.array([5.0])
    direction = -x0 * np.log(x0)  # -F / F'
    work = _start(x0)
    with np.errstate(invalid="ignore"):
        action, _, points, _ = _drive(np.log, lambda x: np.diag(1.0 / x), work)
    vectors, _, counts, _ = work
    assert x0[0] + direction[0] < 0.0
    assert points[2][0] == x0[0] + 0.1 * direction[0]  # the second trial of the first search
    assert counts[bk.BACKTRACKS] >= 1
    assert action == bk.CONVERGED and abs(vectors[bk.X][0] - 1.0) < 1e-10


def test_a_non_finite_start_fails_at_once():
    work = _start(np.array([-1.0]))
    with np.errstate(invalid="ignore"):
        action, actions, _, _ = _drive(np.log, lambda x: np.diag(1.0 / x), work)
    assert action == bk.FAILED and work[2][bk.REASON] == bk.NONFINITE_START
    assert actions == [bk.EVALUATE, bk.FAILED]


def test_iteration_limit_fails_with_the_last_accepted_point():
    root = np.linspace(-1.0, 1.0, 6)
    fun, jacobian = _coupled_atan(root)
    x0 = root + 2.0
    work = _start(x0, options=SolverOptions(max_iterations=3))
    action, _, _, _ = _drive(fun, jacobian, work)
    vectors, _, counts, _ = work
    assert action == bk.FAILED and counts[bk.REASON] == bk.MAX_ITERATIONS
    assert counts[bk.ITERATIONS] == 3
    assert np.linalg.norm(fun(vectors[bk.X])) < np.linalg.norm(fun(x0))


def test_the_solver_keeps_its_messages_and_counts_through_the_kernel():
    n = 4
    pattern = BandedPattern.from_columns(
        [np.arange(max(0, j - 1), min(n, j + 2)) for j in range(n)], np.arange(n) % 3
    )
    solver = QuasiNewtonSolver(pattern, np.ones(n), np.ones(n))
    from towflight.numerics.broyden import ConvergenceError

    with pytest.raises(ConvergenceError, match="not finite") as err, np.errstate(invalid="ignore"):
        solver.solve(np.log, -np.ones(n))
    assert err.value.iterate is None and err.value.stats.iterations == 0


# --- the compiled step solve against the Python one ---------------------------------------
def _drogue_step(nodes=11, seed=1, scale=1.0):
    from towflight.body.drogue import Drogue
    from towflight.cable.mesh import graded_arc_lengths
    from towflight.cable.properties import CableProperties
    from towflight.environment import Environment
    from towflight.simulation.step_system import StepSystem
    from towflight.steady.straight import discrete_equilibrium

    env = Environment()
    system = StepSystem(
        CableProperties(), graded_arc_lengths(500.0, nodes, 1.15), Drogue(31.0, 0.05, env), env
    )
    x_old = discrete_equilibrium(system, np.array([150.0, 0.0, 0.0]))
    body, y = system.split(x_old)
    rng = np.random.default_rng(seed)
    guess = y + scale * rng.normal(size=y.shape) * np.array(
        [[20.0], [0.01], [0.01], [0.5], [0.5], [0.5]]
    )
    fun = system.step_equations(x_old, np.array([149.0, 5.0, -0.5]), 0.2, 0.1, 500.02)
    return system, fun, system.join(body, guess)


@pytest.mark.parametrize("scale", [1.0, 8.0])
def test_the_compiled_drogue_step_takes_the_python_solves_decisions(scale):
    """The same step solved by the compiled driver (simulation/drogue_step.py) and by the
    Python driver on the Python residual: the same iterates, bit for bit, and the same counts
    (the larger perturbation makes the line search backtrack and reject)."""
    system, fun, guess = _drogue_step(scale=scale)
    assert fun.compiled_driver is not None
    unknown_scales, row_scales = system.scales(1000.0, 150.0)
    results = []
    for compiled in (True, False):
        solver = QuasiNewtonSolver(system.pattern, unknown_scales, row_scales)
        evaluations = []

        def python_fun(x, evaluations=evaluations):
            evaluations.append(x)
            return fun(x)

        python_fun.banded_jacobian = fun.banded_jacobian
        if compiled:
            python_fun.compiled_driver = fun.compiled_driver
        x, stats = solver.solve(python_fun, guess)
        results.append((x, stats, len(evaluations)))
    (x_c, stats_c, calls_c), (x_p, stats_p, calls_p) = results
    assert calls_c == 0 and calls_p == stats_p.iterations + 1  # who evaluated the residual
    assert stats_c == stats_p
    assert np.array_equal(x_c, x_p)
    assert np.max(np.abs(fun(x_c)) / row_scales) < 1e-10
    if scale > 1.0:
        assert stats_p.backtracks > 0 or stats_p.rejected > 0


def test_the_compiled_residual_is_the_python_one():
    from towflight.simulation import drogue_step

    _, fun, guess = _drogue_step()
    out = np.empty(guess.size)
    arrays = fun.compiled_driver.__closure__[0].cell_contents
    drogue_step.drogue_step_residual(guess, *arrays, out)
    assert np.array_equal(out, fun(guess))


def test_generalised_alpha_and_the_module_are_left_to_the_python_driver():
    """Only a drogue on the centred scheme has a compiled step (simulation/drogue_step.py)."""
    from towflight.body.module import ModuleBody
    from towflight.numerics.generalized_alpha import TimeLevels
    from towflight.simulation.step_system import StepSystem

    system, _, _ = _drogue_step()
    x = np.zeros(system.size)
    x[0::6] = 1000.0
    alpha = StepSystem(
        system.cable, system.arc_length, system.body, system.env,
        TimeLevels.generalized_alpha(0.5),
    )  # fmt: skip
    module = StepSystem(system.cable, system.arc_length, ModuleBody(), system.env)
    for other in (alpha, module):
        x = np.zeros(other.size)
        x[other.n_body :: 6] = 1000.0
        fun = other.step_equations(x, np.array([150.0, 0.0, 0.0]), 0.0, 0.1)
        assert getattr(fun, "compiled_driver", None) is None


def test_the_compiled_boundary_jacobian_is_the_column_by_column_difference():
    """The drogue's rows in node 0's unknowns and the aircraft rows in the last node's, from
    ``drogue_step.boundary_jacobian``: the same forward differences (same steps) of the Python
    residual, column by column, to the last bit."""
    system, fun, guess = _drogue_step()
    unknown_scales, _ = system.scales(1000.0, 150.0)
    f0 = fun(guess)
    ab = fun.banded_jacobian(guess, f0, unknown_scales)
    kl, ku, size = system.pattern.kl, system.pattern.ku, system.size
    steps = 1.49e-8 * np.maximum(np.abs(guess), unknown_scales)
    for column, rows in [(c, range(3)) for c in range(6)] + [
        (c, range(size - 3, size)) for c in range(size - 6, size)
    ]:
        xp = guess.copy()
        xp[column] += steps[column]
        difference = (fun(xp) - f0) / (xp[column] - guess[column])
        for row in rows:
            assert ab[kl + ku + row - column, column] == difference[row]
