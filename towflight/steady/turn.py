"""The steady turn: the relative equilibrium of cable and body for a tow point in a helix.

A tow point at speed V, turn rate W and climb rate C (a circle for C = 0, a straight climb
for W = 0) flies v(t) = (V_h cos Wt, V_h sin Wt, -C), V_h = sqrt(V^2 - C^2), as the
prescribed path does (towpoint/prescribed.py). In the frame that turns about the vertical
with it and climbs with it the tow can be steady: each node's T, phi, u_t, u_n, u_b constant
and its azimuth theta_0 + W t (the triad (t, n, b) turns with the frame, so the velocity's
components on it stay constant); the module's body-axis velocities and rates constant and
its yaw psi_0 + W t (a turn about the fixed vertical prepends to the 3-2-1 sequence). Nothing
else in (1)-(15) depends on the azimuth or the heading: gravity is vertical, the air is still
(a uniform wind has a heading, so a turn in wind has no such state and is refused) and the
density depends on the depth only (in a climb through a layered atmosphere the density is
frozen at the depths of t = 0: quasi-steady).

Discretely: the time loop's step from x to x turned by W dt,

    G(x) = StepSystem.step_equations(x, v(dt), 0, dt)(turned(x, W dt)) = 0,

is the state the scheme maps onto itself, turned, every step: a run started there stays
there to the solver's tolerance, and a run that settles in the turn settles to it. It is a
boundary-value problem on the dynamic scheme's own mesh, cells, body rows and tow-point rows,
with the step's banded pattern (each cell couples nodes j and j+1 of both levels, which are
here the same unknowns). At W = 0 it is the straight discrete equilibrium. Generalised-alpha
carries rates; those of the relative equilibrium are the fixed point of its rate update
under the turn (``relative_history``). Solved by Broyden's method (then Newton) with the
solvers' line search on the coloured finite-difference banded Jacobian, continued in W from
the straight equilibrium (the step in W halved when a solve fails).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from towflight.air import prepare_node_density
from towflight.cable.history import CableHistory
from towflight.errors import CableStateError, SolverError
from towflight.numerics.broyden import QuasiNewtonSolver, SolverOptions, SolveStats
from towflight.steady.straight import SOLVE_FAILURES, discrete_equilibrium

if TYPE_CHECKING:
    # the step equations are only named here; importing them would close a cycle with the
    # time loop, which starts a turning run from this module's state
    from towflight.simulation.step_system import StepSystem

#: index of the yaw angle in the six-degree-of-freedom module's state (body/module.py)
MODULE_YAW = 6


@dataclass(frozen=True)
class Flight:
    """Steady flight of the tow point: speed (m/s, along the path), turn rate (rad/s,
    positive to the right) and climb rate (m/s, positive up)."""

    speed: float
    turn_rate: float = 0.0
    climb_rate: float = 0.0

    @property
    def horizontal_speed(self) -> float:
        return math.sqrt(self.speed * self.speed - self.climb_rate * self.climb_rate)

    def velocity(self, heading: float) -> np.ndarray:
        """The tow point's velocity at ``heading`` (rad from x), fixed frame (z down)."""
        vh = self.horizontal_speed
        return np.array([vh * math.cos(heading), vh * math.sin(heading), 0.0 - self.climb_rate])


@dataclass(frozen=True)
class TurnSolution:
    """The relative equilibrium and how it was reached.

    Attributes:
        x: the unknowns at t = 0 (aircraft at heading 0).
        iterations: residual evaluations of every solve (Jacobians aside).
        jacobians: Jacobians built.
        continuation_steps: solves in W after the straight equilibrium.
        residual: the largest scaled residual of G at x (the solver's convergence measure).
    """

    x: np.ndarray
    iterations: int
    jacobians: int
    continuation_steps: int
    residual: float


def turned(system: StepSystem, x: np.ndarray, angle: float) -> np.ndarray:
    """x turned by ``angle`` about the fixed vertical: every node's azimuth and the body's
    heading plus ``angle``; everything else is a component on a frame that turns too."""
    out = x.copy()
    nb = system.n_body
    out[nb + 1 :: 6] += angle  # node j's unknowns are nb + 6 j + (T, theta, phi, ...)
    if nb:
        _module_body(system)
        out[MODULE_YAW] += angle
    return out


def _module_body(system: StepSystem) -> None:
    from towflight.body.module import ModuleBody  # only a body with states needs it

    if not isinstance(system.body, ModuleBody):
        raise TypeError(f"the steady turn does not know how {type(system.body).__name__} turns")


def relative_history(
    system: StepSystem, x: np.ndarray, flight: Flight, dt: float
) -> tuple[CableHistory, np.ndarray]:
    """The history (strain, carried rates) of the relative equilibrium x, and the body's
    carried rates: the fixed point of the time levels' rate update under the turn.

    Node states change by (0, W dt, 0, 0, 0, 0) each step, so their rates are (0, W, 0, 0, 0,
    0), as are those of the module's state (W on the yaw); the strain is eT (T constant: no
    creep). The drogue carries the rate a of its fixed-frame velocity V, which turns: a_new =
    R a with R the turn by W dt, and a_new = (R V - V)/(gamma dt) - (1 - gamma)/gamma a
    (``TimeLevels.new_rate``) give (gamma R + (1 - gamma) I) a = (R - I) V / dt.
    (The centred scheme's equations do not use the rates; the time loop carries them on.)
    """
    body_state, y = system.split(x)
    w = flight.turn_rate
    node_rates = np.zeros_like(y)
    node_rates[1] = w
    history = CableHistory(system.cable.compliance * y[0], np.zeros(system.nodes), node_rates)
    if system.n_body:
        rates = np.zeros(system.n_body)
        rates[MODULE_YAW] = w
        return history, rates
    _, end_velocity = system.end_force_and_velocity(y)
    c, s = math.cos(w * dt), math.sin(w * dt)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    gamma = system.levels.gamma
    lhs = gamma * turn + (1.0 - gamma) * np.eye(3)
    return history, np.linalg.solve(lhs, (turn - np.eye(3)) @ end_velocity / dt)


def turn_residual(
    system: StepSystem, flight: Flight, dt: float
) -> Callable[[np.ndarray], np.ndarray]:
    """G(x): the dynamic step's equations from x to x turned by W dt (module doc)."""
    angle = flight.turn_rate * dt
    tow_new = flight.velocity(angle)

    def residual(x: np.ndarray) -> np.ndarray:
        system.history, system.body_rates = relative_history(system, x, flight, dt)
        return system.step_equations(x, tow_new, 0.0, dt)(turned(system, x, angle))

    return residual


def turn_equilibrium(
    system: StepSystem,
    flight: Flight,
    dt: float,
    tolerance: float = 1e-12,
    straight: np.ndarray | None = None,
    max_halvings: int = 6,
) -> TurnSolution:
    """The relative equilibrium of the discrete scheme (time step ``dt``) for ``flight``.

    ``straight``: the straight discrete equilibrium at the same speed and climb, if known.
    In a layered atmosphere the density is iterated with the shape to a fixed point (at the
    depths of t = 0), as the straight start does. Leaves ``system.history`` and
    ``body_rates`` at the solution's (what the time loop needs to start from it).
    Raises SolverError saying where the continuation stopped.
    """
    v0 = flight.velocity(0.0)
    if straight is None:
        straight = discrete_equilibrium(system, v0, tolerance)
    _, y0 = system.split(straight)
    unknown_scales, row_scales = system.scales(float(np.max(y0[0])), max(flight.speed, 1.0))
    solver = QuasiNewtonSolver(
        system.pattern,
        unknown_scales,
        row_scales,
        SolverOptions(method="broyden", tolerance=tolerance, max_iterations=60),
    )
    iterations = jacobians = steps = 0
    x = straight
    for _ in range(20):
        density_before = system.node_density
        prepare_node_density(system, x, np.zeros(3), dt)  # layered: at the depths of x
        density = system.node_density
        if density_before is not None and np.max(np.abs(density / density_before - 1)) < tolerance:
            break
        x, counts = _continued(system, flight, dt, solver, x, max_halvings)
        iterations, jacobians, steps = iterations + counts[0], jacobians + counts[1], counts[2]
        if density is None:  # uniform air: one solve
            break
    _check_taut(system, x, flight)
    g = turn_residual(system, flight, dt)(x)
    system.history, system.body_rates = relative_history(system, x, flight, dt)
    residual = float(np.max(np.abs(g) / row_scales))
    return TurnSolution(x, iterations, jacobians, steps, residual)


def _check_taut(system: StepSystem, x: np.ndarray, flight: Flight) -> None:
    """A converged steady turn outside the model's domain (slack or vertical somewhere, where
    (1)-(6) divide by T or cos phi) is no steady tow: say so, from the converged state."""
    _, y = system.split(x)
    slack = np.flatnonzero(y[0] <= 0.0)
    vertical = np.flatnonzero(np.abs(np.cos(y[2])) < 1e-3)
    where = "slack (T <= 0)" if slack.size else "vertical (cos phi ~ 0)" if vertical.size else ""
    if where:
        node = int((slack if slack.size else vertical)[0])
        raise CableStateError(
            f"the converged steady turn at W = {flight.turn_rate:g} rad/s is {where} at node "
            f"{node} (s = {system.arc_length[node]:.2f} m): this cable and body have no taut "
            "steady turn here; fly faster, turn less or give the body more drag"
        )


def _continued(
    system: StepSystem,
    flight: Flight,
    dt: float,
    solver: QuasiNewtonSolver,
    x: np.ndarray,
    max_halvings: int,
) -> tuple[np.ndarray, tuple[int, int, int]]:
    """From the root x at W = 0 (or the last root) to the root at flight.turn_rate: steps in
    W that halve where a Newton solve fails and double after one that passes."""
    target = flight.turn_rate
    units = 2**max_halvings
    position, size = 0, units
    iterations = jacobians = steps = 0
    while position < units:
        size = min(size, units - position)
        rate = target * (position + size) / units
        fun = turn_residual(system, Flight(flight.speed, rate, flight.climb_rate), dt)
        try:
            x, stats = _solved(solver, fun, x)
        except SOLVE_FAILURES as exc:
            stats = getattr(exc, "stats", None)
            if stats is not None:
                iterations, jacobians = iterations + stats.iterations, jacobians + stats.jacobians
            if size == 1:
                raise SolverError(
                    f"the steady turn did not converge: continued in the turn rate from the "
                    f"straight equilibrium, it stalled at W = {target * position / units:.6g} "
                    f"rad/s of {target:.6g} (a step of {target / units:.3g} rad/s failed: "
                    f"{exc}). Try a smaller turn rate, more speed or a shorter cable; a tow "
                    f"that cannot turn this tightly may have no steady state"
                ) from exc
            size //= 2
            continue
        iterations, jacobians, steps = (
            iterations + stats.iterations,
            jacobians + stats.jacobians,
            steps + 1,
        )
        position += size
        size *= 2
    return x, (iterations, jacobians, steps)


def _solved(
    solver: QuasiNewtonSolver, fun: Callable[[np.ndarray], np.ndarray], x: np.ndarray
) -> tuple[np.ndarray, SolveStats]:
    """Broyden (the cheaper: ~2 Jacobians against Newton's ~5), then Newton from a fresh
    Jacobian, as the time loop's first two rungs."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        try:
            return solver.solve(fun, x)
        except SOLVE_FAILURES:
            return solver.solve(fun, x, method="newton")


def turning_start(
    system: StepSystem, tow_point: object, x_straight: np.ndarray, dt: float
) -> np.ndarray:
    """The start of a run whose tow point is in a steady turn at t = 0 (issue 14): the
    relative equilibrium instead of the straight one (``x_straight``, returned as it is when
    the turn rate at t = 0 is zero or the tow point has no turn-rate schedule)."""
    turn_rate = getattr(tow_point, "turn_rate", None)
    speed, climb = getattr(tow_point, "speed", None), getattr(tow_point, "climb_rate", None)
    if turn_rate is None or speed is None or climb is None or turn_rate(0.0) == 0.0:
        return x_straight
    if np.any(np.asarray(system.env.wind) != 0.0):
        return x_straight  # a wind has a heading: a turn in it has no steady state
    flight = Flight(float(speed(0.0)), float(turn_rate(0.0)), float(climb(0.0)))
    return turn_equilibrium(system, flight, dt, straight=x_straight).x
