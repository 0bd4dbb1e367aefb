"""The time loop: tow point, then one nonlinear solve of cable and body per step.

The simulation knows its parts through small interfaces: a ``TowedBody`` (body/base.py), a
``TowPoint`` (towpoint/base.py) and the ``StepSystem`` of the cable's box scheme. It starts at
the discrete equilibrium, advances the tow point with the cable force of the last step
(staggered co-simulation: exact for a prescribed path), solves the step, checks the cable is
still in the model's domain and hands a ``StepRecord`` to every observer. A failure part-way
keeps the records computed so far and says why.

A step that the (globalised) Broyden solve cannot solve climbs a ladder of fallbacks (issue
9): the step restarted from its start with a fresh Jacobian and Newton with a line search,
then the step subdivided into substeps (dt/2, dt/4, ... dt/2^max_halvings, halving where a
substep fails and growing again after two that pass), the tow point, its schedules and the
body evaluated at the sub-times; output levels stay every dt. Only then does the step fail,
and the message blames the cable only from a converged state (``step_diagnosis``).

The loop keeps no records itself (memory does not grow with the run's length): the results
writer streams the output levels to disk. At each output level the loop offers its state
(``LoopState``) to ``on_output``; a checkpoint of that state and of the solver's
(``QuasiNewtonSolver.save_state``) lets ``Run.run(resume=...)`` continue bit for bit
(towflight/checkpoint.py).
"""

from __future__ import annotations

import time as wallclock
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from towflight.air import equilibrium as discrete_equilibrium
from towflight.air import prepare_node_density
from towflight.body.base import TowedBody
from towflight.cable.box_scheme import node_velocities
from towflight.cable.history import CableHistory
from towflight.cable.mesh import GradedMesh
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import CableStateError, RunInterrupted, SolverError, TowflightError
from towflight.numerics.broyden import (
    ConvergenceError,
    QuasiNewtonSolver,
    SolverOptions,
    SolveStats,
)
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.results import StepObserver, StepRecord
from towflight.solver import StepSystem
from towflight.step_diagnosis import Attempt, ConvergedState, step_failure_message
from towflight.towpoint.base import TowPoint, TowPointState, state_within_step

#: below this |cos(phi)| the cable counts as vertical: (2), (5), (6) divide by cos(phi)
VERTICAL_COS_LIMIT = 1e-3


@dataclass
class Simulation:
    """Everything a run needs.

    Attributes:
        cable: cable properties (its ``length`` is the initial unstretched length).
        arc_length: initial node positions along the unstretched cable, body end first.
        body: the towed body.
        tow_point: the aircraft end's driver.
        env: the air, gravity and wind of cable and body (the body is put in it).
        dt: time step, s.
        duration: simulated time, s.
        solver: per-step nonlinear solver settings.
        mesh: where nodes go when the cable is paid out or reeled in; by default the
            geometric mesh of the first two elements of ``arc_length``.
    """

    cable: CableProperties
    arc_length: np.ndarray
    body: TowedBody
    tow_point: TowPoint
    env: Environment
    dt: float
    duration: float
    solver: SolverOptions = field(default_factory=SolverOptions)
    mesh: GradedMesh | None = None
    levels: TimeLevels = field(default_factory=TimeLevels.centred)
    output_every: int = 1

    def __post_init__(self) -> None:
        self.body = self.body.with_environment(self.env)  # one air for cable and body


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


@dataclass
class RunOutcome:
    """How a run ended: the steps done, the last output level, the solver's statistics.

    ``records`` holds every output level only when the caller asked to keep them
    (``simulate(..., keep_records=True)``, for short in-memory studies); otherwise None.
    """

    status: str  # "completed" or "failed"
    message: str
    wall_time: float
    steps: int  # time steps completed
    simulated_time: float  # time reached, s
    iterations_mean: float
    iterations_max: int
    jacobians: int
    last: StepRecord | None = None  # the last output level
    records: list[StepRecord] | None = None
    traceback: str = ""  # of an internal error, for a bug report
    fallbacks: FallbackCounts = field(default_factory=lambda: FallbackCounts())


@dataclass
class LoopState:
    """Everything the next step depends on, besides the solver's kept Jacobian.

    step: steps done; x: unknowns at the current level; x_previous: at the level before
    (the predictor's history; None right after a remesh); arc_length: the mesh; history,
    body_rates: the cable's and the body's history at the current level (strain and carried
    rates; None at the start); solver_dt: the step the solver's LU was built for;
    tension_scale, speed: the solver's scales; iterations_*, fallbacks: running statistics.
    """

    step: int
    x: np.ndarray
    x_previous: np.ndarray | None
    arc_length: np.ndarray
    history: CableHistory | None
    body_rates: np.ndarray | None
    solver_dt: float
    tension_scale: float
    speed: float
    iterations_sum: int
    iterations_max: int
    jacobians: int
    fallbacks: FallbackCounts


def check_cable_state(y: np.ndarray, arc_length: np.ndarray, time: float) -> None:
    """Raise CableStateError if the cable is slack or vertical anywhere."""
    tension, depression = y[0], y[2]
    if np.min(tension) <= 0.0:
        j = int(np.argmin(tension))
        raise CableStateError(
            f"the cable went slack at t = {time:.3f} s, node {j} (s = {arc_length[j]:.1f} m, "
            f"T = {tension[j]:.3g} N): equations (1)-(6) divide by the tension, so a slack cable "
            "is outside the model; a gentler manoeuvre, a slower retrieval or a draggier body "
            "keeps it taut"
        )
    cos_phi = np.abs(np.cos(depression))
    if np.min(cos_phi) < VERTICAL_COS_LIMIT:
        j = int(np.argmin(cos_phi))
        raise CableStateError(
            f"the cable became vertical at t = {time:.3f} s, node {j} (s = {arc_length[j]:.1f} m, "
            f"phi = {np.degrees(depression[j]):.2f} deg): equations (2), (5), (6) divide by "
            "cos(phi); the tow is too slow for this cable and body"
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


class Run:
    """One simulation in progress; ``run()`` drives it to the end or to a failure.

    The loop's state between output steps is explicit and small: ``system`` (the mesh and
    the cable's history), ``x`` (the unknowns at the last level), ``x_previous`` (the level
    before, for the predictor; None after a remesh), ``tow`` (the tow point at the last level)
    and ``solver`` (whose LU is reused by the next step); ``loop_state`` collects it for a
    checkpoint.
    """

    def __init__(
        self,
        sim: Simulation,
        observers: Sequence[StepObserver] = (),
        disturbance: Callable[[StepSystem, np.ndarray], np.ndarray] | None = None,
        on_output: Callable[[Run, LoopState], None] | None = None,
        keep_records: bool = True,
    ) -> None:
        """``disturbance`` maps the equilibrium unknowns to a disturbed start (for stability
        studies); the run then starts from it instead of the equilibrium. ``on_output`` is
        called after the observers at every output level (the results writer's flush and
        checkpoint hook). ``keep_records`` keeps every output level in the outcome (for studies in
        memory; the results writer passes False, so a long run's memory stays bounded)."""
        self.sim = sim
        self.disturbance = disturbance
        self.observers = list(observers)
        self.on_output = on_output
        self.records: list[StepRecord] | None = [] if keep_records else None
        self.system = StepSystem(
            sim.cable, np.asarray(sim.arc_length, float), sim.body, sim.env, sim.levels
        )
        self.mesh = sim.mesh or GradedMesh.from_arc_lengths(self.system.arc_length)
        self.last: StepRecord | None = None
        self.steps_done = 0
        self.iterations_sum = 0
        self.iterations_max = 0
        self.jacobians = 0
        #: the force on the tow point at each step not yet taken by a checkpoint
        self.tow_forces: list[np.ndarray] = []
        self.solver: QuasiNewtonSolver | None = None
        self.traceback = ""
        self.fallbacks = FallbackCounts()
        self.x: np.ndarray | None = None
        self.x_previous: np.ndarray | None = None
        self.tow: TowPointState | None = None
        self.tension_scale = 1.0
        self.speed = 1.0
        self._solver_dt = sim.dt  # the step size the solver's LU was built for
        #: set (to the signal's name) to stop after the step in progress
        self.stop_requested: str | None = None

    def _record(self, x: np.ndarray, tow: TowPointState, iterations: int) -> StepRecord:
        system = self.system
        body_state, y = system.split(x)
        positions = system.node_positions(x, tow.position)
        record = StepRecord(
            time=tow.time,
            arc_length=system.arc_length.copy(),
            position=positions,
            tension=y[0].copy(),
            azimuth=y[1].copy(),
            depression=y[2].copy(),
            velocity_tnb=y[3:6].T.copy(),
            velocity=node_velocities(y),
            cable_length=float(system.arc_length[-1]),
            body_position=np.asarray(system.body.position(body_state, positions[0]), float),
            aircraft_position=np.asarray(tow.position, float),
            aircraft_velocity=np.asarray(tow.velocity, float),
            payout_speed=float(tow.payout_speed),
            iterations=iterations,
            body_outputs=dict(system.body.outputs(body_state)),
            aircraft_outputs=dict(tow.outputs),
        )
        self.last = record
        if self.records is not None:
            self.records.append(record)
        for observer in self.observers:
            observer(record)
        return record

    def _start(self) -> tuple[np.ndarray, TowPointState]:
        try:
            # non-finite values are reported below, as the failure of the start
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                return self._equilibrium_start()
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            raise SolverError(
                f"the equilibrium at t = 0 could not be computed ({type(exc).__name__}: {exc}): "
                "the scenario's values may leave no finite steady tow (check extreme speeds, "
                "densities, masses or cable properties)"
            ) from exc

    def _equilibrium_start(self) -> tuple[np.ndarray, TowPointState]:
        system, tow_point = self.system, self.sim.tow_point
        velocity = np.asarray(tow_point.initial_velocity(), float)
        x = discrete_equilibrium(system, velocity)
        tow = tow_point.start(system.tension_on_aircraft(x))
        if not np.allclose(tow.velocity, velocity, rtol=1e-12, atol=1e-12):
            # a flown aircraft trims to a slightly different velocity: re-balance the cable
            x = discrete_equilibrium(system, np.asarray(tow.velocity, float))
        if self.disturbance is not None:
            x = self.disturbance(system, x.copy())
        check_cable_state(system.split(x)[1], system.arc_length, 0.0)
        return x, tow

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
        ``new_length``. New node states are interpolated along the last element, so the
        shape and motion of the cable are unchanged; returns (x, changed)."""
        changed = False
        while True:
            system = self.system
            action, j = self.mesh.adapt(system.arc_length, new_length)
            if action == "keep":
                return x, changed
            body_state, y = system.split(x)
            arc = system.arc_length
            history = system.history
            if action == "insert":
                s_new = self.mesh.ideal(j)
                if not arc[-2] < s_new < arc[-1]:
                    raise SolverError(
                        f"at t = {time:.3f} s the winch pays out more than an element per step "
                        f"(the end moves from {arc[-1]:.2f} m to {new_length:.2f} m past the "
                        f"new node at {s_new:.2f} m): reduce dt_s or the payout speed"
                    )
                w = (s_new - arc[-2]) / (arc[-1] - arc[-2])
                inserted = (1.0 - w) * y[:, -2] + w * y[:, -1]
                history = history and history.inserted(y, arc, s_new)
                y = np.column_stack([y[:, :-1], inserted, y[:, -1]])
                arc = np.concatenate([arc[:-1], [s_new], arc[-1:]])
            else:
                y = np.delete(y, j, axis=1)
                arc = np.delete(arc, j)
                history = history and history.removed(j)
            self.system = system.remeshed(arc, history)
            x = self.system.join(body_state, y)
            changed = True

    # --- one (sub)step and the ladder ------------------------------------------------------
    def _solve(
        self,
        x_old: np.ndarray,
        tow_start: TowPointState,
        tow_new: TowPointState,
        dt: float,
        history: tuple[np.ndarray, float] | None,
        method: str | None,
    ) -> tuple[np.ndarray, SolveStats]:
        """Solve one (sub)step from x_old (the tow point at ``tow_start``) to
        ``tow_new.time``; returns (x_new, its stats).

        ``history`` = (the level before x_old, its step) gives the linear predictor; None
        starts from x_old. Adapts the mesh first. Raises what a rung may fail with, or
        CableStateError if the converged state is slack or vertical.
        """
        sim = self.sim
        new_length = sim.cable.length + tow_new.paid_out
        x_old, remeshed = self._adapt_mesh(x_old, new_length, tow_new.time)
        if remeshed:
            self._new_solver()
            history = None  # the predictor's history has the old node count
        elif dt != self._solver_dt:
            self.solver.invalidate()  # the Jacobian depends on dt through the time differences
        self._solver_dt = dt
        guess = x_old
        if history is not None and history[0].shape == x_old.shape:
            guess = x_old + (dt / history[1]) * (x_old - history[0])
        system = self.system
        prepare_node_density(system, x_old, tow_start.position, dt)  # layered atmosphere
        residual = system.step_equations(
            x_old, tow_new.velocity, tow_new.payout_speed, dt, new_length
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
        dt: float,
        history: tuple[np.ndarray, float] | None,
    ) -> tuple[np.ndarray, int, int]:
        """The first two rungs: the options' method from the predictor, then (unless it was
        Newton already) Newton from a fresh Jacobian at the step's start. Returns (x_new,
        iterations, rung): rung 0 plain, 1 with backtracking, 2 the Newton restart; raises
        StepUnsolvedError when both fail."""
        opts = self.sim.solver
        rungs = [(None, history)]
        if opts.newton_restart and opts.method != "newton":
            rungs.append(("newton", None))
        saved = self._save_mesh()
        attempts: list[Attempt] = []
        iterations = 0
        for k, (method, hist) in enumerate(rungs):
            try:
                x_new, stats = self._solve(x_old, tow_start, tow_new, dt, hist, method)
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
        self, n: int, tow_old: TowPointState, tow_new: TowPointState, failed: StepUnsolvedError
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
        x, history, tow_start = self.x, None, tow_old
        iterations, substeps, smallest = failed.iterations, 0, sim.dt
        last_converged = self._converged(x, tow_old.time)
        while position < units:
            size = 2 ** (deepest - depth)
            h = sim.dt * size / units
            end = position + size
            t_start = tow_old.time + sim.dt * position / units
            t_end = tow_new.time if end == units else tow_old.time + sim.dt * end / units
            tow_sub = state_within_step(sim.tow_point, tow_old, tow_new, t_end)
            saved = self._save_mesh()
            try:
                x_new, its, _ = self._solve_with_restart(x, tow_start, tow_sub, h, history)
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
            history, tow_start = (x, h), tow_sub
            x, position, substeps, passed = x_new, end, substeps + 1, passed + 1
            smallest = min(smallest, h)
            last_converged = self._converged(x, t_end)
            if passed >= 2 and depth > 1 and position % (2 * size) == 0:
                depth, passed = depth - 1, 0
        return x, iterations, substeps, smallest

    def _step(self, n: int) -> None:
        """Advance from the last level to level n (t = n dt), by the ladder if need be."""
        sim = self.sim
        started = wallclock.perf_counter()
        t_new = round(n * sim.dt, 10)  # 0.3, not 0.30000000000000004
        tow_old = self.tow
        force = np.asarray(self.system.tension_on_aircraft(self.x), float).copy()
        self.tow_forces.append(force)  # a resumed run re-flies the tow point with these
        tow_new = sim.tow_point.advance(t_new, force)
        history = None if self.x_previous is None else (self.x_previous, sim.dt)
        system_before = self.system
        fallbacks = self.fallbacks
        try:
            x_new, iterations, rung = self._solve_with_restart(
                self.x, tow_old, tow_new, sim.dt, history
            )
            fallbacks.backtracked_steps += rung == 1
            fallbacks.newton_restarts += rung == 2
            fell_back = rung == 2
        except StepUnsolvedError as failed:
            if sim.solver.max_halvings < 1:
                raise SolverError(
                    step_failure_message(
                        n,
                        tow_old.time,
                        t_new,
                        failed.attempts,
                        self._converged(self.x, tow_old.time),
                        self.tension_scale,
                    )
                ) from failed
            x_new, iterations, substeps, smallest = self._subdivide(n, tow_old, tow_new, failed)
            fallbacks.subdivided_steps += 1
            fallbacks.substeps += substeps
            fallbacks.smallest_substep = min(fallbacks.smallest_substep or smallest, smallest)
            fell_back = True
        # the predictor's history only on an unchanged mesh
        self.x_previous = self.x if self.system is system_before else None
        self.x, self.tow = x_new, tow_new
        self.steps_done = n
        self.iterations_sum += iterations
        self.iterations_max = max(self.iterations_max, iterations)
        if fell_back:
            fallbacks.wall_time += wallclock.perf_counter() - started
        steps = int(round(sim.duration / sim.dt))
        if n % max(int(sim.output_every), 1) == 0 or n == steps:
            self._record(x_new, tow_new, iterations)
            if self.on_output is not None:
                self.on_output(self, self.loop_state())

    # --- checkpoints and resume ------------------------------------------------------------
    def loop_state(self) -> LoopState:
        """The loop's state after the last step (what a checkpoint saves)."""
        system = self.system
        return LoopState(
            step=self.steps_done,
            x=self.x.copy(),
            x_previous=None if self.x_previous is None else self.x_previous.copy(),
            arc_length=system.arc_length.copy(),
            history=system.history,
            body_rates=None if system.body_rates is None else system.body_rates.copy(),
            solver_dt=self._solver_dt,
            tension_scale=self.tension_scale,
            speed=self.speed,
            iterations_sum=self.iterations_sum,
            iterations_max=self.iterations_max,
            jacobians=self.jacobians,
            fallbacks=FallbackCounts(**vars(self.fallbacks)),
        )

    def _resume_from(self, state: LoopState, tow_forces: np.ndarray, solver_state: dict) -> None:
        """Put the run back where ``state`` was taken. The tow point is re-flown from t = 0
        with the recorded force of every step (exact: the drivers are deterministic)."""
        sim = self.sim
        _, tow = self._start()  # the same start, so the tow point starts the same way
        if tow_forces.shape != (state.step, 3):
            raise TowflightError(
                f"the checkpoint holds {tow_forces.shape[0]} tow forces for {state.step} steps"
            )
        for n in range(1, state.step + 1):
            tow = sim.tow_point.advance(round(n * sim.dt, 10), tow_forces[n - 1])
        self.tow = tow
        self.system = StepSystem(
            sim.cable,
            state.arc_length.copy(),
            sim.body,
            sim.env,
            sim.levels,
            state.history,
            None if state.body_rates is None else state.body_rates.copy(),
        )
        self.x = state.x.copy()
        self.x_previous = None if state.x_previous is None else state.x_previous.copy()
        self._solver_dt = state.solver_dt
        self.tension_scale, self.speed = state.tension_scale, state.speed
        self.iterations_sum, self.iterations_max = state.iterations_sum, state.iterations_max
        self.fallbacks = FallbackCounts(**vars(state.fallbacks))
        self.steps_done = state.step
        self._new_solver()
        assert self.solver is not None
        self.solver.restore_state(solver_state)
        self.jacobians = state.jacobians

    def run(self, resume: tuple[LoopState, np.ndarray, dict] | None = None) -> RunOutcome:
        """Run to the end or to the first failure. ``resume`` = (loop state, tow forces of
        every step so far, solver state), from a checkpoint: continue from there."""
        sim = self.sim
        started = wallclock.perf_counter()
        status, message = "completed", ""
        try:
            steps = int(round(sim.duration / sim.dt))
            if resume is None:
                self.x, self.tow = self._start()
                self._record(self.x, self.tow, 0)
                self.tension_scale = float(np.max(self.system.split(self.x)[1][0]))
                self.speed = max(float(np.linalg.norm(self.tow.velocity)), 1.0)
                self._new_solver()
                if self.on_output is not None:
                    self.on_output(self, self.loop_state())
            else:
                self._resume_from(*resume)
            for n in range(self.steps_done + 1, steps + 1):
                if self.stop_requested:
                    raise RunInterrupted(self.stop_requested)
                self._step(n)
        except TowflightError as exc:
            status, message = "failed", str(exc)
        except (KeyboardInterrupt, RunInterrupted) as exc:
            reached = round(self.steps_done * sim.dt, 10)
            cause = exc.cause if isinstance(exc, RunInterrupted) else "the user (Ctrl-C)"
            cause = "the user (Ctrl-C)" if cause == "SIGINT" else cause
            status, message = "failed", f"interrupted by {cause} at t = {reached:g} s"
        except Exception as exc:  # a bug: keep what was computed, and say so
            status = "failed"
            message = (
                f"internal error ({type(exc).__name__}: {exc}); please report it with the "
                "scenario file and summary.json"
            )
            self.traceback = traceback.format_exc()
        finally:
            if self.solver is not None:
                self.jacobians += self.solver.total_jacobians
                self.solver = None
        done = self.steps_done
        return RunOutcome(
            status=status,
            message=message,
            wall_time=wallclock.perf_counter() - started,
            steps=done,
            simulated_time=round(done * sim.dt, 10),
            iterations_mean=self.iterations_sum / done if done else 0.0,
            iterations_max=self.iterations_max,
            jacobians=self.jacobians,
            last=self.last,
            records=self.records,
            traceback=self.traceback,
            fallbacks=self.fallbacks,
        )


def simulate(
    sim: Simulation, observers: Sequence[StepObserver] = (), keep_records: bool = True
) -> RunOutcome:
    """Run the simulation to the end (or to the first failure), in memory: the outcome's
    ``records`` hold every output level (for short studies; ``runner.run_scenario`` streams
    them to a results folder instead)."""
    return Run(sim, observers, keep_records=keep_records).run()
