"""The time step of a cable towing a point drogue, compiled: its residual and its whole solve.

The residual is the one ``StepSystem.step_equations`` builds in Python (simulation/
step_system.py), the same compiled kernels called in the same order on the same arrays:

    body rows (3)      the drogue's trapezoidal momentum balance (``body.kernels.
                       drogue_residual``) with the cable's force and velocity at s = 0
                       (``cable.kernels.body_end``);
    cell rows (6 each) the box scheme (``cable.kernels.cell_residuals``) on the arrays of
                       ``box_scheme.CellEquations``;
    aircraft rows (3)  ``cable.kernels.aircraft_end_rows`` with the release
                       (1 + strain) u_c, the end strain slope T + intercept
                       (``cable.damping.strain_coefficients``; e T without damping).

``solve_drogue_step`` is the compiled driver of the Broyden iteration (numerics/
broyden_kernel.py): it calls ``advance`` and this residual in a loop and returns to Python
only when a Jacobian is needed or the solve ends. ``compiled_driver`` offers it to
``QuasiNewtonSolver.solve`` for a ``Drogue`` on the centred scheme; the other steps (the
6-DOF module, whose residual is Python; a drogue on generalised-alpha levels, whose rows
``Drogue.residual`` forms from the carried rates in Python) are driven from Python.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit

from towflight.body.drogue import Drogue
from towflight.body.kernels import drogue_residual
from towflight.cable.box_scheme import CellEquations
from towflight.cable.kernels import aircraft_end_rows, body_end, cell_residuals
from towflight.numerics.broyden_kernel import EVALUATE, F_TRIAL, X_TRIAL, advance

# ``boundary`` (float64): the drogue, the step and the aircraft end
DT, MASS, DRAG_AREA, DENSITY, GRAVITY, PAYOUT, END_SLOPE, END_INTERCEPT = range(8)
FORCE_OLD, VELOCITY_OLD, BODY_WIND, TOW_VELOCITY = 8, 11, 14, 17
BOUNDARY = 20


@njit(cache=True)
def _body_rows(x, boundary, out):  # noqa: ANN001, ANN202
    """The drogue's 3 rows from node 0's states x[0:6] into out[0:3]."""
    force_new, velocity_new = body_end(x[0:6])
    body = drogue_residual(
        force_new,
        boundary[FORCE_OLD : FORCE_OLD + 3],
        velocity_new,
        boundary[VELOCITY_OLD : VELOCITY_OLD + 3],
        boundary[DT],
        boundary[MASS],
        boundary[DRAG_AREA],
        boundary[DENSITY],
        boundary[BODY_WIND : BODY_WIND + 3],
        boundary[GRAVITY],
    )
    out[0], out[1], out[2] = body[0], body[1], body[2]


@njit(cache=True)
def _aircraft_rows(x, boundary, out):  # noqa: ANN001, ANN202
    """The aircraft end's 3 rows from the last node's states into out[0:3]."""
    top = x[x.shape[0] - 6 :]
    release = (1.0 + (boundary[END_SLOPE] * top[0] + boundary[END_INTERCEPT])) * boundary[PAYOUT]
    aircraft_end_rows(top, boundary[TOW_VELOCITY : TOW_VELOCITY + 3], release, out)


@njit(cache=True)
def drogue_step_residual(  # noqa: ANN201, PLR0913
    x,  # noqa: ANN001
    old,  # noqa: ANN001
    levels,  # noqa: ANN001
    strain_old,  # noqa: ANN001
    strain_intercept,  # noqa: ANN001
    ds,  # noqa: ANN001
    density,  # noqa: ANN001
    wind,  # noqa: ANN001
    params,  # noqa: ANN001
    boundary,  # noqa: ANN001
    out,  # noqa: ANN001
):
    """The step's residual at the new level x (6 N: the drogue has no unknowns) into out:
    the drogue's 3 rows, the cells' 6 (N - 1), the aircraft end's 3 (module docstring).
    ``old`` ... ``params`` are ``CellEquations``' fields, ``boundary`` the drogue and end
    constants (DT ... TOW_VELOCITY)."""
    size = x.shape[0]
    _body_rows(x, boundary, out[0:3])
    nodes = x.reshape((size // 6, 6))
    cell_residuals(
        nodes, old, levels, strain_old, strain_intercept, ds, density, wind, params, out[3:-3]
    )
    _aircraft_rows(x, boundary, out[size - 3 :])


@njit(cache=True)
def boundary_jacobian(x, f0, steps, ab, diagonal, boundary):  # noqa: ANN001, ANN201, PLR0913
    """Forward differences of the drogue's rows in node 0's unknowns and of the aircraft rows
    in the last node's, into the band storage ``ab`` (entry (r, c) at ab[diagonal + r - c,
    c]); ``f0`` the residual at x, ``steps`` the difference steps (the cells' columns are
    ``CellEquations.jacobian``'s)."""
    size = x.shape[0]
    xp = x.copy()
    rows = np.empty(3)
    for column in range(6):
        xp[column] = x[column] + steps[column]
        h = xp[column] - x[column]  # the representable step
        _body_rows(xp, boundary, rows)
        xp[column] = x[column]
        for r in range(3):
            ab[diagonal + r - column, column] = (rows[r] - f0[r]) / h
    for column in range(size - 6, size):
        xp[column] = x[column] + steps[column]
        h = xp[column] - x[column]
        _aircraft_rows(xp, boundary, rows)
        xp[column] = x[column]
        for r in range(3):
            row = size - 3 + r
            ab[diagonal + row - column, column] = (rows[r] - f0[row]) / h


@njit(cache=True)
def solve_drogue_step(  # noqa: ANN201, PLR0913
    vectors,  # noqa: ANN001
    terms,  # noqa: ANN001
    lu,  # noqa: ANN001
    piv,  # noqa: ANN001
    kl,  # noqa: ANN001
    ku,  # noqa: ANN001
    row_scales,  # noqa: ANN001
    counts,  # noqa: ANN001
    reals,  # noqa: ANN001
    old,  # noqa: ANN001
    levels,  # noqa: ANN001
    strain_old,  # noqa: ANN001
    strain_intercept,  # noqa: ANN001
    ds,  # noqa: ANN001
    density,  # noqa: ANN001
    wind,  # noqa: ANN001
    params,  # noqa: ANN001
    boundary,  # noqa: ANN001
):
    """``advance`` with every residual it asks for evaluated here; returns its first other
    action (REFRESH, CONVERGED or FAILED)."""
    while True:
        action = advance(vectors, terms, lu, piv, kl, ku, row_scales, counts, reals)
        if action != EVALUATE:
            return action
        drogue_step_residual(
            vectors[X_TRIAL],
            old,
            levels,
            strain_old,
            strain_intercept,
            ds,
            density,
            wind,
            params,
            boundary,
            vectors[F_TRIAL],
        )


def boundary_constants(
    drogue: Drogue,
    dt: float,
    force_old: np.ndarray,
    velocity_old: np.ndarray,
    tow_velocity: np.ndarray,
    payout_speed: float,
    end_strain: tuple[float, float],
) -> np.ndarray:
    """The ``boundary`` array: the drogue (in the air it meets this step), the old level's
    force and velocity at s = 0, the tow point's velocity, u_c and the end strain's (slope,
    intercept) in the new tension."""
    env = drogue.env
    boundary = np.empty(BOUNDARY)
    boundary[:FORCE_OLD] = (
        dt,
        drogue.mass,
        drogue.drag_area,
        env.air_density,
        env.gravity,
        payout_speed,
        end_strain[0],
        end_strain[1],
    )
    boundary[FORCE_OLD : FORCE_OLD + 3] = force_old
    boundary[VELOCITY_OLD : VELOCITY_OLD + 3] = velocity_old
    boundary[BODY_WIND : BODY_WIND + 3] = env.wind
    boundary[TOW_VELOCITY : TOW_VELOCITY + 3] = tow_velocity
    return boundary


def compiled_driver(cells: CellEquations, boundary: np.ndarray) -> Callable[..., int]:
    """The driver ``QuasiNewtonSolver.solve`` calls with the iteration's arrays
    (numerics/broyden_kernel.py) for this step."""
    arrays = (
        cells.old,
        cells.levels,
        cells.strain_old,
        cells.strain_intercept,
        cells.ds,
        cells.density,
        cells.wind,
        cells.params,
        boundary,
    )

    def drive(vectors, terms, lu, piv, kl, ku, row_scales, counts, reals) -> int:  # noqa: ANN001
        return solve_drogue_step(
            vectors, terms, lu, piv, kl, ku, row_scales, counts, reals, *arrays
        )

    return drive
