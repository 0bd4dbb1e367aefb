"""The step fallback ladder (issue 9): what the loop does with a step the plain solve fails.

A step that the (globalised) Broyden solve cannot solve climbs a ladder of fallbacks: the
step restarted from its start with a fresh Jacobian and Newton with a line search, then the
step subdivided into substeps (dt/2, dt/4, ... dt/2^max_halvings, halving where a substep
fails and growing again after two that pass), the tow point, its schedules and the body
evaluated at the sub-times (the winch too: ``winch.base.winch_within_step``); output
levels stay every dt. Only then does the step fail, and the message blames the cable only
from a converged state (``diagnosis``).

``StepLadder`` is the part of the run (``loop.Run``) that solves one step: it owns the
per-step solver (rebuilt after a remesh, invalidated when the step size changes), the mesh's
following of the winch (``cable.mesh.remesh_end``) and the rungs. It works on the run's
state (the attributes listed on the class: ``sim``, ``initial_length``, ``system``, ``mesh``,
``solver``, ``x``, ``tension_scale``, ``speed``, ``jacobians``, ``fallbacks``, ``_solver_dt``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from towflight.air import prepare_node_density
from towflight.cable.mesh import GradedMesh, PayoutTooFastError, remesh_end
from towflight.errors import SolverError
from towflight.node_wind import prepare_node_wind
from towflight.numerics.broyden import ConvergenceError, QuasiNewtonSolver, SolveStats
from towflight.simulation import predictor
from towflight.simulation.diagnosis import (
    Attempt,
    ConvergedState,
    check_cable_state,
    step_failure_message,
)
from towflight.simulation.step_system import StepSystem
from towflight.towpoint.base import TowPointState, state_within_step
from towflight.winch.base import WinchState, winch_within_step

if TYPE_CHECKING:
    from towflight.simulation.loop import Simulation


@dataclass
class FallbackCounts:
    """The output steps the plain Broyden solve could not do, and what solved them.

    Attributes:
        backtracked_steps: steps solved by the first rung whose line search shortened a step
            (or rejected one and rebuilt the Jacobian): the safeguard, not yet a fallback.
        newton_restarts: steps solved by the restart with a fresh Jacobian and Newton.
        subdivided_steps: steps that needed substeps.
        substeps: substeps solved within those steps.
        smallest_substep: the smallest substep used, s (0 when none was).
        wall_time: wall time spent on the steps that needed a fallback, s.
    """

    backtracked_steps: int = 0
    newton_restarts: int = 0
    subdivided_steps: int = 0
    substeps: int = 0
    smallest_substep: float = 0.0
    wall_time: float = 0.0

    @property
    def steps(self) -> int:
        return self.newton_restarts + self.subdivided_steps

    def summary(self) -> dict[str, float | int]:
        """The keys of summary.json (docs/results-format.md)."""
        return {
            "solver_backtracked_steps": self.backtracked_steps,
            "fallback_steps_newton": self.newton_restarts,
            "fallback_steps_subdivided": self.subdivided_steps,
            "fallback_substeps": self.substeps,
            "fallback_smallest_substep_s": self.smallest_substep,
            "fallback_wall_time_s": round(self.wall_time, 4),
        }

    def describe(self, steps: int) -> str:
        """One line for the terminal: how many of ``steps`` needed a fallback, and which."""
        parts = []
        if self.newton_restarts:
            parts.append(f"{self.newton_restarts} solved by a Newton restart")
        if self.subdivided_steps:
            parts.append(
                f"{self.subdivided_steps} subdivided into {self.substeps} substeps "
                f"(the smallest {self.smallest_substep:.3g} s)"
            )
        return (
            f"{self.steps} of {steps} steps needed a fallback ({', '.join(parts)}; "
            f"{self.wall_time:.2f} s of the wall time)"
        )


class StepUnsolvedError(Exception):
    """A step (or substep) that every rung tried failed; carries what was tried."""

    def __init__(self, attempts: list[Attempt], iterations: int) -> None:
        super().__init__("; ".join(f"{a.name}: {a.reason}" for a in attempts))
        self.attempts = attempts
        self.iterations = iterations


#: what a rung of the ladder may fail with (a cable state error is not among them: it comes
#: from a converged state and ends the run)
RUNG_FAILURES = (ConvergenceError, np.linalg.LinAlgError, FloatingPointError, SolverError)

#: the levels before a (sub)step's start with the steps between them, newest first:
#: ((x_{n-1}, t_n - t_{n-1}), (x_{n-2}, t_{n-1} - t_{n-2}), ...) (simulation/predictor.py)
Past = tuple[tuple[np.ndarray, float], ...]


class StepLadder:
    """One step by the ladder; mixed into ``loop.Run``, whose state it reads and updates."""

    sim: Simulation
    initial_length: float
    system: StepSystem
    mesh: GradedMesh
    solver: QuasiNewtonSolver | None
    x: np.ndarray | None
    tension_scale: float
    speed: float
    jacobians: int
    fallbacks: FallbackCounts
    _solver_dt: float

    def _new_solver(self) -> QuasiNewtonSolver:
        if self.solver is not None:
            self.jacobians += self.solver.total_jacobians
        unknown_scales, row_scales = self.system.scales(self.tension_scale, self.speed)
        self.solver = QuasiNewtonSolver(
            self.system.pattern, unknown_scales, row_scales, self.sim.solver
        )
        return self.solver

    def _adapt_mesh(self, x: np.ndarray, new_length: float, time: float) -> tuple[np.ndarray, bool]:
        """Insert or remove aircraft-end nodes (at the old level) before the end moves to
        ``new_length`` (``cable.mesh.remesh_end``: the new node states are interpolated along
        the last element, so the shape and motion of the cable are unchanged); returns
        (x, changed)."""
        system = self.system
        body_state, y = system.split(x)
        try:
            arc, y, history, changed = remesh_end(
                self.mesh, system.arc_length, y, new_length, system.history
            )
        except PayoutTooFastError as exc:
            raise SolverError(
                f"at t = {time:.3f} s the winch pays out more than an element per step "
                f"(the end moves from {exc.end:.2f} m to {exc.new_length:.2f} m past the "
                f"new node at {exc.new_node:.2f} m): reduce dt_s or the payout speed"
            ) from exc
        if not changed:
            return x, False
        self.system = system.remeshed(arc, history)
        return self.system.join(body_state, y), True

    def _solve(
        self,
        x_old: np.ndarray,
        tow_start: TowPointState,
        tow_new: TowPointState,
        winch_new: WinchState,
        dt: float,
        past: Past,
        method: str | None,
    ) -> tuple[np.ndarray, SolveStats]:
        """Solve one (sub)step from x_old (the tow point at ``tow_start``) to
        ``tow_new.time`` (the winch at ``winch_new``: u_c and the length paid out); returns
        (x_new, its stats).

        ``past`` = the levels before x_old with their steps, newest first (``Past``), for the
        predictor (simulation/predictor.py); empty starts from x_old. Adapts the mesh first.
        Raises what a rung may fail with, or CableStateError if the converged state is slack
        or vertical.
        """
        new_length = self.initial_length + winch_new.paid_out
        x_old, remeshed = self._adapt_mesh(x_old, new_length, tow_new.time)
        if remeshed:
            self._new_solver()
            past = ()  # the predictor's levels have the old node count
        elif dt != self._solver_dt:
            self.solver.invalidate()  # the Jacobian depends on dt through the time differences
        self._solver_dt = dt
        guess = predictor.extrapolate(x_old, past, dt, self.solver.unknown_scales)
        system = self.system
        prepare_node_density(system, x_old, tow_start.position, dt)  # layered atmosphere
        prepare_node_wind(system, x_old, tow_start.position, tow_start.time, dt)  # wind field
        residual = system.step_equations(
            x_old, tow_new.velocity, winch_new.payout_speed, dt, new_length
        )
        # non-finite values are detected and reported by the solver itself
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            x_new, stats = self.solver.solve(residual, guess, method)
        # the cable's history (strain, generalised-alpha rates) advances with every accepted
        # (sub)step, over that (sub)step's dt
        system.accept(x_old, x_new, dt, new_length)
        check_cable_state(system.split(x_new)[1], system.arc_length, tow_new.time)
        return x_new, stats

    def _save_mesh(self) -> tuple[StepSystem, float]:
        return self.system, float(self.system.arc_length[-1])

    def _restore_mesh(self, saved: tuple[StepSystem, float]) -> None:
        """Back to the mesh of a (sub)step's start, with a fresh solver (stale LU)."""
        system, length = saved
        system.set_length(length)
        self.system = system
        self._new_solver()

    def _solve_with_restart(
        self,
        x_old: np.ndarray,
        tow_start: TowPointState,
        tow_new: TowPointState,
        winch_new: WinchState,
        dt: float,
        past: Past,
    ) -> tuple[np.ndarray, int, int]:
        """The first two rungs: the options' method from the predictor, then (unless it was
        Newton already) Newton from a fresh Jacobian at the step's start. Returns (x_new,
        iterations, rung): rung 0 plain, 1 with backtracking, 2 the Newton restart; raises
        StepUnsolvedError when both fail."""
        opts = self.sim.solver
        rungs: list[tuple[str | None, Past]] = [(None, past)]
        if opts.newton_restart and opts.method != "newton":
            rungs.append(("newton", ()))
        saved = self._save_mesh()
        attempts: list[Attempt] = []
        iterations = 0
        for k, (method, levels) in enumerate(rungs):
            try:
                x_new, stats = self._solve(x_old, tow_start, tow_new, winch_new, dt, levels, method)
                rung = 2 if k > 0 else int(stats.backtracks > 0 or stats.rejected > 0)
                return x_new, iterations + stats.iterations, rung
            except RUNG_FAILURES as exc:
                name = (
                    "Newton restart from a fresh Jacobian"
                    if k > 0
                    else f"{opts.method.capitalize()} with line search"
                )
                stats = getattr(exc, "stats", None)
                iterations += stats.iterations if stats is not None else 0
                residual = getattr(exc, "residual", None)
                reason = f"{exc}" + (f" (scaled residual {residual:.3g})" if residual else "")
                attempts.append(Attempt(name, reason))
                self._restore_mesh(saved)
        raise StepUnsolvedError(attempts, iterations)

    def _converged(self, x: np.ndarray, time: float) -> ConvergedState:
        _, y = self.system.split(x)
        return ConvergedState(time, y[0].copy(), y[2].copy(), self.system.arc_length.copy())

    def _subdivide(
        self,
        n: int,
        tow_old: TowPointState,
        tow_new: TowPointState,
        winch: tuple[WinchState, WinchState],
        failed: StepUnsolvedError,
    ) -> tuple[np.ndarray, int, int, float]:
        """Solve the step by substeps; returns (x_new, iterations, substeps, smallest dt).

        Positions within the step are counted in units of dt / 2^max_halvings, so the
        substeps land exactly on t_new. A failed substep is halved; after two that pass the
        substep doubles again (where it is aligned), so only the hard part stays fine.
        """
        sim, opts = self.sim, self.sim.solver
        deepest = opts.max_halvings
        units = 2**deepest
        depth, position, passed = 1, 0, 0
        x, past, tow_start = self.x, (), tow_old
        iterations, substeps, smallest = failed.iterations, 0, sim.dt
        last_converged = self._converged(x, tow_old.time)
        while position < units:
            size = 2 ** (deepest - depth)
            h = sim.dt * size / units
            end = position + size
            t_start = tow_old.time + sim.dt * position / units
            t_end = tow_new.time if end == units else tow_old.time + sim.dt * end / units
            tow_sub = state_within_step(sim.tow_point, tow_old, tow_new, t_end)
            winch_sub = winch_within_step(sim.winch, *winch, t_end)
            saved = self._save_mesh()
            try:
                x_new, its, _ = self._solve_with_restart(x, tow_start, tow_sub, winch_sub, h, past)
            except StepUnsolvedError as exc:
                iterations += exc.iterations
                self._restore_mesh(saved)
                depth, passed = depth + 1, 0
                if depth <= deepest:
                    continue
                attempts = [
                    *failed.attempts,
                    Attempt(
                        f"subdivided down to dt/{units} = {h:.3g} s",
                        f"the substep from t = {t_start:.4f} s to {t_end:.4f} s failed ({exc})",
                    ),
                ]
                raise SolverError(
                    step_failure_message(
                        n, tow_old.time, tow_new.time, attempts, last_converged, self.tension_scale
                    )
                ) from exc
            iterations += its
            # the predictor's levels only on an unchanged mesh
            past = ((x, h), *past)[: predictor.LEVELS] if self.system is saved[0] else ()
            tow_start = tow_sub
            x, position, substeps, passed = x_new, end, substeps + 1, passed + 1
            smallest = min(smallest, h)
            last_converged = self._converged(x, t_end)
            if passed >= 2 and depth > 1 and position % (2 * size) == 0:
                depth, passed = depth - 1, 0
        return x, iterations, substeps, smallest

    def _ladder_step(
        self,
        n: int,
        tow_old: TowPointState,
        tow_new: TowPointState,
        past: Past,
        winch: tuple[WinchState, WinchState],
    ) -> tuple[np.ndarray, int, bool]:
        """Step n from ``self.x`` (the tow point at ``tow_old``, the winch at ``winch[0]``) to
        ``tow_new`` (the winch at ``winch[1]``), climbing the
        ladder as far as needed and counting the fallbacks; returns (x_new, iterations,
        whether a fallback was needed). Raises SolverError when every rung fails."""
        sim = self.sim
        fallbacks = self.fallbacks
        try:
            x_new, iterations, rung = self._solve_with_restart(
                self.x, tow_old, tow_new, winch[1], sim.dt, past
            )
            fallbacks.backtracked_steps += rung == 1
            fallbacks.newton_restarts += rung == 2
            return x_new, iterations, rung == 2
        except StepUnsolvedError as failed:
            if sim.solver.max_halvings < 1:
                raise SolverError(
                    step_failure_message(
                        n,
                        tow_old.time,
                        tow_new.time,
                        failed.attempts,
                        self._converged(self.x, tow_old.time),
                        self.tension_scale,
                    )
                ) from failed
            x_new, iterations, substeps, smallest = self._subdivide(
                n, tow_old, tow_new, winch, failed
            )
            fallbacks.subdivided_steps += 1
            fallbacks.substeps += substeps
            fallbacks.smallest_substep = min(fallbacks.smallest_substep or smallest, smallest)
            return x_new, iterations, True
