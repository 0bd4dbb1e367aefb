"""The implicit box scheme for (1)-(6) and the cable's shape.

On the cell between nodes j and j+1 and the step from level r to r+1, each of the six
equations y_s = A(y) y_t + b(y) is centred in the middle of the cell in s and t:

    (y_{j+1} - y_j)^{r+1/2} = ds_j [A(ybar) (y_{j+1/2}^{r+1} - y_{j+1/2}^r) / dt + b(ybar)]

where ^{r+1/2} averages the two time levels, _{j+1/2} the two nodes and ybar all four
corners. Centring in both directions makes the scheme second order in ds and dt.
Residuals are returned multiplied by ds, in the units of y.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.cable import kernels, shape_kernels
from towflight.cable.damping import strain_coefficients
from towflight.cable.equations import kernel_params
from towflight.cable.history import CableHistory
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels


def prepare_cells(
    y_old: np.ndarray,
    ds_old: np.ndarray,
    dt: float,
    cable: CableProperties,
    env: Environment,
    ds_new: np.ndarray | None = None,
    end_speed: float = 0.0,
    levels: TimeLevels | None = None,
    history: CableHistory | None = None,
    cell_density: np.ndarray | None = None,
    cell_wind: np.ndarray | None = None,
) -> CellEquations:
    """The box-scheme residuals of every cell as a function of the new node states.

    The old level's sums are formed once per step; the returned function maps node states
    (6, N) at the new level to residuals (6, N-1).

    While the winch pays out or reels in, the aircraft-end node moves along the unstretched
    cable at ``end_speed`` = dL/dt, so the last cell's length changes from ``ds_old[-1]`` to
    ``ds_new[-1]``. Its time difference then follows the nodes, and the derivative at fixed s
    is recovered as y_t|_s = y_t|_nodes - sdot y_s, with sdot = end_speed / 2 the material
    speed at the cell's centre (the body-end node is fixed): still centred, still second
    order. (s is the unstretched coordinate, so sdot is the winch speed itself, stretch or
    not: the stretch enters at the aircraft-end boundary, ``kernels.aircraft_end_rows``.)

    ``levels`` (default: centred, the paper's scheme) places the equations in time: states at
    y_a = y_old + alpha_f (y_new - y_old), rates v_m from the old rates in ``history``
    (numerics/generalized_alpha.py); the centred levels give the formula of the module doc.
    With Kelvin-Voigt damping (``cable.axial_damping`` > 0) the strain of (1)-(6) is the
    history's strain advanced by ``damping.strain_update`` from the new tension.

    ``cell_density`` is the air density at each cell's centre (shape (N-1,)), fixed for the
    step so that the Jacobian stays banded; None: the environment's uniform density.
    ``cell_wind`` (N-1, 3) likewise the wind at each cell (a wind field); None: the
    environment's uniform wind.
    """
    levels = TimeLevels.centred() if levels is None else levels
    if history is None:
        history = CableHistory.steady(y_old, cable)
    ds_new = ds_old if ds_new is None else ds_new
    ds_a = np.ascontiguousarray(levels.value(ds_new, ds_old), dtype=float)
    ratio = levels.alpha_m / levels.gamma if levels.uses_rates else 1.0
    strain_slope, strain_intercept = strain_coefficients(
        cable, levels, dt, y_old[0], history.strain, history.strain_rate
    )
    if cable.axial_damping > 0.0:
        strain_old = np.array([history.strain, history.strain_rate])
    else:  # strain eT at both levels, so the history's strain is the old tension's
        strain_old = cable.compliance * np.array([y_old[0], history.node_rates[0]])
    cells_count = y_old.shape[1] - 1
    density = np.full(cells_count, env.air_density) if cell_density is None else cell_density
    if cell_wind is None:
        cell_wind = np.broadcast_to(np.asarray(env.wind, dtype=float), (cells_count, 3))
    return CellEquations(
        old=np.ascontiguousarray(np.array([y_old.T, history.node_rates.T])),
        levels=np.array(
            [levels.alpha_f, ratio, 1.0 / dt, strain_slope, 0.5 * end_speed / ds_a[-1]]
        ),
        strain_old=np.ascontiguousarray(strain_old, dtype=float),
        strain_intercept=np.ascontiguousarray(
            np.broadcast_to(strain_intercept, y_old.shape[1]), dtype=float
        ),
        ds=ds_a,
        density=np.ascontiguousarray(density, dtype=float),
        wind=np.ascontiguousarray(cell_wind, dtype=float),
        params=kernel_params(cable, env),
    )


@dataclass(frozen=True)
class CellEquations:
    """The box-scheme cells of one step, old level prepared (``prepare_cells``): calling it
    with the new node states (6, N) gives the residuals (6, N-1); ``jacobian`` writes their
    derivatives. The equations are the compiled ``kernels.cell_residuals``."""

    old: np.ndarray
    levels: np.ndarray
    strain_old: np.ndarray
    strain_intercept: np.ndarray
    ds: np.ndarray
    density: np.ndarray
    wind: np.ndarray
    params: np.ndarray

    def _arguments(self, nodes: np.ndarray) -> tuple:
        return (
            nodes,
            self.old,
            self.levels,
            self.strain_old,
            self.strain_intercept,
            self.ds,
            self.density,
            self.wind,
            self.params,
        )

    def __call__(self, y_new: np.ndarray) -> np.ndarray:
        # node-major (N, 6): the layout of the unknowns, so no copy when y_new is a view
        nodes = np.ascontiguousarray(np.asarray(y_new, dtype=float).T)
        out = np.empty(6 * (nodes.shape[0] - 1))
        kernels.cell_residuals(*self._arguments(nodes), out)
        # (6, N-1) over cell-major storage, so .T.ravel() is free
        return out.reshape(-1, 6).T

    def jacobian(
        self,
        nodes: np.ndarray,
        steps: np.ndarray,
        ab: np.ndarray,
        diagonal: int,
        row0: int,
        col0: int,
    ) -> None:
        """Forward differences of the cells in their own unknowns into the band storage ``ab``
        (``kernels.cell_jacobian``): ``nodes``, ``steps`` (N, 6) the new states and their
        difference steps; cell j's rows start at row0 + 6 j and node n's columns at
        col0 + 6 n; entry (r, c) sits at ab[diagonal + r - c, c]."""
        kernels.cell_jacobian(
            *self._arguments(np.array(nodes, dtype=float)), steps, ab, diagonal, row0, col0
        )


def node_positions(
    y: np.ndarray,
    ds: np.ndarray,
    compliance: float,
    aircraft_position: np.ndarray,
    strain: np.ndarray | None = None,
) -> np.ndarray:
    """Node positions (N, 3) from the shape: dR/ds = -(1 + strain) t, R(L) = tow point.

    ``strain`` defaults to eT (``compliance`` times the tension, the paper's cable).
    Integrated from the aircraft end with the trapezoidal rule (second order, like the
    scheme).
    """
    strain = compliance * y[0] if strain is None else strain
    return shape_kernels.node_positions(
        np.asarray(y, dtype=float),
        np.asarray(ds, dtype=float),
        np.ascontiguousarray(np.broadcast_to(np.asarray(strain, dtype=float), y.shape[1:])),
        np.asarray(aircraft_position, dtype=float),
    )


def node_velocities(y: np.ndarray) -> np.ndarray:
    """Node velocities (N, 3) in the fixed frame, V = u_t t + u_n n + u_b b."""
    return shape_kernels.node_velocities(np.asarray(y, dtype=float))
