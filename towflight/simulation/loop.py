"""The time loop: tow point and winch, then one nonlinear solve of cable and body per step.

The simulation knows its parts through small interfaces: a ``TowedBody`` (body/base.py), a
``TowPoint`` (towpoint/base.py), a ``Winch`` (winch/base.py) and the ``StepSystem`` of the
cable's box scheme. It starts at the discrete equilibrium, advances the tow point with the
cable force of the last step and the winch with its magnitude, the tension at the aircraft end
(staggered co-simulation: exact for a prescribed path and a payout schedule), solves the
step, checks the cable is still in the model's domain and hands a ``StepRecord`` to every
observer. A failure part-way keeps the records computed so far and says why.

A step that the plain solve cannot solve climbs the fallback ladder of ``ladder.py``; a
failure's message comes from ``diagnosis.py``.

The loop keeps no records itself (memory does not grow with the run's length): the results
writer streams the output levels to disk. At each output level the loop calls ``on_output``,
which takes the loop's state (``Run.loop_state()``, a copy) when it checkpoints; a checkpoint
of that state and of the solver's
(``QuasiNewtonSolver.save_state``) lets ``Run.run(resume=...)`` continue bit for bit
(towflight/checkpoint.py).
"""

from __future__ import annotations

import math
import time as wallclock
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from towflight.body.base import TowedBody
from towflight.cable.history import CableHistory
from towflight.cable.mesh import GradedMesh
from towflight.cable.node_tables import CableTables
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import RunInterrupted, SolverError, TowflightError
from towflight.node_wind import wind_outputs
from towflight.numerics.broyden import QuasiNewtonSolver, SolverOptions
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.results import StepObserver, StepRecord
from towflight.results.deferred import DeferredRecord, RunContext
from towflight.simulation import predictor
from towflight.simulation.diagnosis import check_cable_state
from towflight.simulation.ladder import FallbackCounts, StepLadder
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import straight_equilibrium
from towflight.steady.turn import turning_start
from towflight.towpoint.base import TowPoint, TowPointState
from towflight.winch.base import Winch, WinchState
from towflight.winch.schedule import ScheduleWinch

#: the cable's length (``CableProperties.length``) and the mesh's end may differ by this
#: fraction of the length at most (rounding); the mesh's end is the length the run uses
LENGTH_TOLERANCE = 1e-9


@dataclass
class Simulation:
    """Everything a run needs.

    Attributes:
        cable: cable properties; its ``length`` must be the mesh's, ``arc_length[-1]``.
        arc_length: initial node positions along the unstretched cable, body end first;
            the last is the initial unstretched length (the one quantity the run uses).
        body: the towed body.
        tow_point: the aircraft end's driver.
        env: the air, gravity and wind of cable and body (the body is put in it).
        dt: time step, s.
        duration: simulated time, s.
        solver: per-step nonlinear solver settings.
        mesh: where nodes go when the cable is paid out or reeled in; by default the
            geometric mesh of the first two elements of ``arc_length``.
        winch: what sets the payout speed u_c and the length paid out (winch/); by default
            a winch holding the cable.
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
    winch: Winch = field(default_factory=ScheduleWinch)

    def __post_init__(self) -> None:
        check_initial_length(self.cable, self.arc_length)
        self.body = self.body.with_environment(self.env)  # one air for cable and body

    @property
    def initial_length(self) -> float:
        """The unstretched length at t = 0, m: the mesh's end."""
        return float(np.asarray(self.arc_length, float)[-1])


def check_initial_length(cable: CableProperties, arc_length: np.ndarray) -> None:
    """Refuse a cable whose length is not the mesh's: the cable length is one quantity.

    Raises ValueError naming both (a mismatch would otherwise surface at the first step as a
    payout the winch never made).
    """
    s = np.asarray(arc_length, dtype=float)
    if s.ndim != 1 or s.size < 3:
        raise ValueError(
            f"arc_length has shape {s.shape}: it must be the 1-D arc lengths of 3 or more nodes"
        )
    if not s[0] == 0.0 or not np.all(np.diff(s) > 0.0):
        raise ValueError(
            "arc_length must start at 0 (the body end) and increase strictly along the cable"
        )
    if abs(cable.length - s[-1]) > LENGTH_TOLERANCE * max(abs(s[-1]), 1.0):
        raise ValueError(
            f"the cable's length (CableProperties.length = {cable.length:g} m) differs from "
            f"the mesh's (arc_length[-1] = {s[-1]:g} m): the cable length is one quantity; "
            "build both from the same length (e.g. cable.mesh.graded_arc_lengths(cable.length, "
            "nodes, ratio))"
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

    step: steps done; x: unknowns at the current level; past_levels: the levels before it,
    newest first, one step apart (the predictor's, simulation/predictor.py; up to
    ``predictor.LEVELS`` of them on the current mesh, none right after a remesh); arc_length:
    the mesh; history, body_rates: the cable's and the body's history at the current level
    (strain and carried rates; None at the start); solver_dt: the step the solver's LU was
    built for; tension_scale, speed: the solver's scales; iterations_*, fallbacks: running
    statistics; winch: the winch's own state (``Winch.save_state``).
    """

    step: int
    x: np.ndarray
    past_levels: tuple[np.ndarray, ...]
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
    winch: dict = field(default_factory=dict)


class Run(StepLadder):
    """One simulation in progress; ``run()`` drives it to the end or to a failure.

    The loop's state between output steps is explicit and small: ``system`` (the mesh and
    the cable's history), ``x`` (the unknowns at the last level), ``past_levels`` (the levels
    before, for the predictor; none after a remesh), ``tow`` (the tow point at the last level)
    and ``solver`` (whose LU is reused by the next step); ``loop_state`` collects it for a
    checkpoint. Solving one step, by the fallback ladder if need be, is ``StepLadder``'s.
    """

    def __init__(
        self,
        sim: Simulation,
        observers: Sequence[StepObserver] = (),
        disturbance: Callable[[StepSystem, np.ndarray], np.ndarray] | None = None,
        on_output: Callable[[Run], None] | None = None,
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
        #: what the records share: their node tables' maker (the cable's, whatever the
        #: mesh) and the body
        self._context = RunContext(
            CableTables(sim.cable.compliance), self.system.body, self.system.n_body
        )
        #: the strain a record keeps is the history's (StepSystem.damped_strain), else eT
        self._damped = sim.cable.axial_damping > 0.0
        #: the length the winch's payout is counted from (the mesh's end at t = 0)
        self.initial_length = sim.initial_length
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
        #: the levels before ``x``, newest first, for the predictor (simulation/predictor.py)
        self.past_levels: tuple[np.ndarray, ...] = ()
        self.tow: TowPointState | None = None
        self.winch: WinchState | None = None  # the winch at the last level
        self.tension_scale = 1.0
        self.speed = 1.0
        self._solver_dt = sim.dt  # the step size the solver's LU was built for
        #: set (to the signal's name) to stop after the step in progress
        self.stop_requested: str | None = None
        #: a tow point that can fly the next step while this one is recorded (its own
        #: process: towpoint/process.py), and the force it was sent
        self._prefetch = getattr(sim.tow_point, "prefetch", None)
        self._next_force: np.ndarray | None = None

    def _record(
        self, x: np.ndarray, tow: TowPointState, winch: WinchState, iterations: int
    ) -> StepRecord:
        system, history = self.system, self.system.history
        # deferred: the level's state kept by reference (x, the mesh, the strain, the tow
        # point's and the winch's states are never changed once made), every value derived
        # where it is read (the writer derives a whole flush's node tables in one call)
        strain = history.strain if self._damped and history is not None else None
        record = DeferredRecord(self._context, tow, winch, x, system.arc_length, strain, iterations)
        field = system.env.wind_field
        if field is not None:  # the wind where the body is: its table at once
            record.air_outputs = wind_outputs(field, tow.position, record.body_position, tow.time)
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
        x = straight_equilibrium(system, velocity)
        tow = tow_point.start(system.tension_on_aircraft(x))
        if not np.allclose(tow.velocity, velocity, rtol=1e-12, atol=1e-12):
            # a flown aircraft trims to a slightly different velocity: re-balance the cable
            x = straight_equilibrium(system, np.asarray(tow.velocity, float))
        # a tow point already turning at t = 0 starts in the steady turn (issue 14)
        x = turning_start(system, tow_point, x, self.sim.dt)
        # the winch starts holding the tension of the start the cable has
        self.winch = self.sim.winch.start(float(np.linalg.norm(system.tension_on_aircraft(x))))
        if self.disturbance is not None:
            x = self.disturbance(system, x.copy())
        check_cable_state(system.split(x)[1], system.arc_length, 0.0)
        return x, tow

    def _step(self, n: int) -> None:
        """Advance from the last level to level n (t = n dt), by the ladder if need be."""
        sim = self.sim
        started = wallclock.perf_counter()
        t_new = round(n * sim.dt, 10)  # 0.3, not 0.30000000000000004
        tow_old = self.tow
        force, self._next_force = self._next_force, None
        if force is None:
            force = np.asarray(self.system.tension_on_aircraft(self.x), float).copy()
        self.tow_forces.append(force)  # a resumed run re-flies the tow point with these
        tow_new = sim.tow_point.advance(t_new, force)
        winch_old = self.winch
        # |force| as np.linalg.norm takes it (sqrt of the dot product), on floats
        self.winch = sim.winch.advance(t_new, math.sqrt(force.dot(force)), sim.dt)
        past = tuple((level, sim.dt) for level in self.past_levels)
        system_before = self.system
        x_new, iterations, fell_back = self._ladder_step(
            n, tow_old, tow_new, past, (winch_old, self.winch)
        )
        # the predictor's levels only on an unchanged mesh
        same_mesh = self.system is system_before
        self.past_levels = (self.x, *self.past_levels)[: predictor.LEVELS] if same_mesh else ()
        self.x, self.tow = x_new, tow_new
        steps = int(round(sim.duration / sim.dt))
        if self._prefetch is not None and n < steps:  # fly ahead while this step is recorded
            self._next_force = np.asarray(self.system.tension_on_aircraft(x_new), float).copy()
            self._prefetch(round((n + 1) * sim.dt, 10), self._next_force)
        self.steps_done = n
        self.iterations_sum += iterations
        self.iterations_max = max(self.iterations_max, iterations)
        if fell_back:
            self.fallbacks.wall_time += wallclock.perf_counter() - started
        if n % max(int(sim.output_every), 1) == 0 or n == steps:
            self._record(x_new, tow_new, self.winch, iterations)
            if self.on_output is not None:
                self.on_output(self)

    # --- checkpoints and resume ------------------------------------------------------------
    def loop_state(self) -> LoopState:
        """The loop's state after the last step (what a checkpoint saves)."""
        system = self.system
        return LoopState(
            step=self.steps_done,
            x=self.x.copy(),
            past_levels=tuple(level.copy() for level in self.past_levels),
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
            winch=self.sim.winch.save_state(),
        )

    def _resume_from(self, state: LoopState, tow_forces: np.ndarray, solver_state: dict) -> None:
        """Put the run back where ``state`` was taken. The tow point is re-flown from t = 0
        with the recorded force of every step (exact: the drivers are deterministic); the
        winch is put back from its saved state."""
        sim = self.sim
        _, tow = self._start()  # the same start, so the tow point starts the same way
        if tow_forces.shape != (state.step, 3):
            raise TowflightError(
                f"the checkpoint holds {tow_forces.shape[0]} tow forces for {state.step} steps"
            )
        for n in range(1, state.step + 1):
            tow = sim.tow_point.advance(round(n * sim.dt, 10), tow_forces[n - 1])
        self.tow = tow
        self.winch = sim.winch.restore_state(state.winch)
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
        self.past_levels = tuple(level.copy() for level in state.past_levels)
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
                self._record(self.x, self.tow, self.winch, 0)
                self.tension_scale = float(np.max(self.system.split(self.x)[1][0]))
                self.speed = max(float(np.linalg.norm(self.tow.velocity)), 1.0)
                self._new_solver()
                if self.on_output is not None:
                    self.on_output(self)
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
            close = getattr(sim.tow_point, "close", None)
            if close is not None:  # a tow point in its own process: end it (it keeps its outputs)
                close()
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
