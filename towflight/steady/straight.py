"""The discrete straight-tow equilibrium (the run's start): body, then the steady cable, then
the scheme's own steady state.

1. The body's equilibrium at the tow velocity gives the cable force on it, hence the tension
   and the cable direction at s = 0.
2. The steady form of (1)-(6) is integrated from the body end (``steady.cable_ode``).
3. Newton on the box scheme with y_t = 0 (``StepSystem.steady_residual``), started from that
   profile, makes it the discrete steady state: a run started there in steady straight flight
   stays there to the solver's tolerance, instead of ringing with the O(ds^2) mismatch.
   Newton is globalised by a line search, and by a homotopy should that fail (issue 9).
4. In a layered atmosphere, density and shape are iterated to a fixed point, and likewise
   the wind of a wind field (a profile's shear) at the nodes and the body
   (``straight_equilibrium``, the entry point).

The interface is the step system and the tow velocity in, the unknown vector out (body state,
then the node states), like every steady solve beside it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from towflight.air import node_depths
from towflight.errors import SolverError
from towflight.node_wind import wind_points
from towflight.numerics.broyden import ConvergenceError, QuasiNewtonSolver, SolverOptions
from towflight.numerics.continuation import newton_homotopy
from towflight.steady.cable_ode import continuous_equilibrium

if TYPE_CHECKING:
    from towflight.simulation.step_system import StepSystem


def discrete_equilibrium(
    system: StepSystem,
    velocity: np.ndarray,
    tolerance: float = 1e-12,
    guess: np.ndarray | None = None,
) -> np.ndarray:
    """The steady state of the discrete scheme, by Newton from the continuous one (or from
    ``guess``, e.g. a nearby discrete one).

    Newton runs with the line search of every solve (``numerics.line_search``). Should it
    still fail, the start falls back to a Newton homotopy from the continuous profile
    (``numerics.continuation``), the equilibrium's counterpart of the time loop's step
    subdivision: the same safeguards for the start.
    """
    # the compiled RK4 profile is close enough for Newton and spares importing scipy.integrate
    x0 = continuous_equilibrium(system, velocity, "rk4") if guess is None else guess
    _, y0 = system.split(x0)
    speed = max(float(np.linalg.norm(velocity)), 1.0)
    unknown_scales, row_scales = system.scales(float(np.max(y0[0])), speed)
    solver = QuasiNewtonSolver(
        system.pattern,
        unknown_scales,
        row_scales,
        SolverOptions(method="newton", tolerance=tolerance, max_iterations=30),
    )

    def steady(x: np.ndarray) -> np.ndarray:
        return system.steady_residual(x, velocity)

    failures = []
    # non-finite trial values are caught by the solver's line search
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        try:
            return solver.solve(steady, x0)[0]
        except SOLVE_FAILURES as exc:
            failures.append(f"Newton with line search: {exc}")
        try:
            return newton_homotopy(steady, x0, solver)
        except SOLVE_FAILURES as exc:
            failures.append(f"then a Newton homotopy from the steady cable profile: {exc}")
    t_min = float(np.min(y0[0]))
    cos_min = float(np.min(np.abs(np.cos(y0[2]))))
    cause = (
        "nearly vertical, so the tow is probably too slow for this cable and body"
        if cos_min < 0.02
        else "taut and far from vertical, so the failure is the solver's: try more nodes or a "
        "smaller grading ratio, and please report it with the scenario file"
    )
    raise SolverError(
        f"the discrete equilibrium did not converge ({'; '.join(failures)}). The steady cable "
        f"profile it starts from (a converged integration of the steady equations) has "
        f"T >= {t_min:.4g} N and |cos phi| >= {cos_min:.3g}: {cause}"
    )


#: what the equilibrium's solves may fail with
SOLVE_FAILURES = (ConvergenceError, np.linalg.LinAlgError, FloatingPointError)


def straight_equilibrium(
    system: StepSystem,
    velocity: np.ndarray,
    aircraft_position: np.ndarray | None = None,
    tolerance: float = 1e-12,
    max_passes: int = 20,
) -> np.ndarray:
    """The discrete straight-tow equilibrium with each node (and the body) at its own density
    and in the wind where it is (a wind field at t = 0).

    Uniform atmosphere: ``discrete_equilibrium`` itself. Layered: density and shape are
    iterated to a fixed point (the shape depends on the density only through the drag, so a
    few passes reach 1e-12: the depth changes by metres at most between passes).
    """
    x = discrete_equilibrium(system, velocity, tolerance)
    field = system.env.wind_field
    if not system.env.layered and field is None:
        return x
    position = np.zeros(3) if aircraft_position is None else np.asarray(aircraft_position)
    for _ in range(max_passes):
        change = 0.0
        if system.env.layered:
            density = system.env.density_at(node_depths(system, x, position))
            previous = system.node_density
            system.node_density = density
            change = np.inf if previous is None else np.max(np.abs(density / previous - 1.0))
        if field is not None:
            # the wind at each node and the body where they are at t = 0 (a profile's shear;
            # turbulence and gusts as they are at t = 0, frozen)
            wind = field.velocity(wind_points(system, x, position), 0.0)
            previous = system.node_wind
            system.node_wind, system.body_wind = wind[:-1], wind[-1]
            scale = max(float(np.linalg.norm(velocity)), 1.0)
            change = max(
                change,
                np.inf if previous is None else np.max(np.abs(wind[:-1] - previous)) / scale,
            )
        if change < tolerance:
            return x
        x = discrete_equilibrium(system, velocity, tolerance, guess=x)
    return x
