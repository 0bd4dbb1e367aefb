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

from towflight.cable import kernels, shape_kernels, step_kernels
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
    levels = _CENTRED if levels is None else levels
    if history is None:
        history = CableHistory.steady(y_old, cable)
    ds_old = np.ascontiguousarray(ds_old, dtype=float)
    if ds_new is None or ds_new is ds_old:
        ds_a = ds_old  # = levels.value(ds_old, ds_old) exactly
    else:
        ds_a = np.ascontiguousarray(levels.value(ds_new, ds_old), dtype=float)
    ratio = levels.alpha_m / levels.gamma if levels.uses_rates else 1.0
    strain_slope, strain_intercept = strain_coefficients(
        cable, levels, dt, y_old[0], history.strain, history.strain_rate
    )
    nodes = y_old.shape[1]
    if history.node_rates.shape != y_old.shape or history.strain.shape != (nodes,):
        # the compiled packing below reads node by node, without bounds checks
        raise ValueError(
            f"the history holds {history.strain.shape} nodes, the old level {nodes}: the "
            "history must follow the mesh (CableHistory.inserted/removed)"
        )
    # the old states and rates node-major (2, N, 6), the old strain and its rate (2, N):
    # without damping, eT at both levels, so the history's strain is the old tension's
    old, strain_old = np.empty((2, nodes, 6)), np.empty((2, nodes))
    step_kernels.old_level(
        y_old,
        history.node_rates,
        history.strain,
        history.strain_rate,
        cable.compliance,
        cable.axial_damping > 0.0,
        old,
        strain_old,
    )
    params, uniform_density, uniform_wind = _cell_constants(cable, env, nodes - 1)
    density = uniform_density if cell_density is None else cell_density
    cell_wind = uniform_wind if cell_wind is None else cell_wind
    return CellEquations(
        old=old,
        levels=np.array(
            [levels.alpha_f, ratio, 1.0 / dt, strain_slope, 0.5 * end_speed / ds_a[-1]]
        ),
        strain_old=strain_old,
        strain_intercept=np.ascontiguousarray(strain_intercept, dtype=float),
        ds=ds_a,
        density=np.ascontiguousarray(density, dtype=float),
        wind=np.ascontiguousarray(cell_wind, dtype=float),
        params=params,
    )


_CENTRED = TimeLevels.centred()

#: the constants of the last few (cable, air, cell count): ``_cell_constants``
_CONSTANTS: list[tuple[CableProperties, Environment, int, tuple]] = []


def _cell_constants(
    cable: CableProperties, env: Environment, cells: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(kernel params, the uniform density and the uniform wind at every cell) of a cable in
    the air, built once per (cable, air, cell count) rather than every step: the same values
    each step, and shared by the steps' ``CellEquations``, which only read them. Kept for the
    last few combinations (a paying-out cable changes its cell count; the objects are held
    here, so identity is a safe key: frozen dataclasses, never modified)."""
    for held_cable, held_env, held_cells, constants in _CONSTANTS:
        if held_cable is cable and held_env is env and held_cells == cells:
            return constants
    wind = np.empty((cells, 3))
    wind[:] = np.asarray(env.wind, dtype=float)
    constants = (kernel_params(cable, env), np.full(cells, env.air_density), wind)
    _CONSTANTS.insert(0, (cable, env, cells, constants))
    del _CONSTANTS[8:]
    return constants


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

    def end_strain(self) -> tuple[float, float]:
        """(slope, intercept) of the aircraft-end node's new strain, slope * T_new + intercept
        (``damping.strain_coefficients`` at the last node, as the cells use it)."""
        return float(self.levels[3]), float(self.strain_intercept[-1])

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
        residual: np.ndarray | None = None,
    ) -> None:
        """Forward differences of the cells in their own unknowns into the band storage ``ab``
        (``kernels.cell_jacobian``): ``nodes``, ``steps`` (N, 6) the new states and their
        difference steps; cell j's rows start at row0 + 6 j and node n's columns at
        col0 + 6 n; entry (r, c) sits at ab[diagonal + r - c, c]. ``residual``: the cells'
        residuals at ``nodes``, cell-major (6 (N-1),), when the caller has them (the solver
        does: the residual at the point of the Jacobian); None evaluates them here."""
        arguments = self._arguments(np.array(nodes, dtype=float))
        if residual is None:
            residual = np.empty(6 * (arguments[0].shape[0] - 1))
            kernels.cell_residuals(*arguments, residual)
        base = np.ascontiguousarray(residual, dtype=float)
        kernels.cell_jacobian(*arguments, base, steps, ab, diagonal, row0, col0)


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
    y = np.asarray(y, dtype=float)
    strain = compliance * y[0] if strain is None else np.ascontiguousarray(strain, dtype=float)
    if strain.shape != y.shape[1:]:  # one strain for every node
        strain = np.full(y.shape[1:], strain)
    return shape_kernels.node_positions(
        y, np.asarray(ds, dtype=float), strain, np.asarray(aircraft_position, dtype=float)
    )


#: no strain array: the paper's cable, strain eT
_NO_STRAIN = np.empty(0)


def node_table(
    arc_length: np.ndarray,
    states: np.ndarray,
    ds: np.ndarray,
    compliance: float,
    aircraft_position: np.ndarray,
    strain: np.ndarray | None = None,
) -> np.ndarray:
    """A level's per-node values as one (N, 13) array (a record's node table): s, the
    ``node_positions``, the states and the ``node_velocities``, from one evaluation of each
    node's triad. ``states``: the node states node-major, 6 a node (the unknowns' layout);
    ``strain`` at every node, or None for eT (``compliance`` times the tension)."""
    strain = _NO_STRAIN if strain is None else np.ascontiguousarray(strain, dtype=float)
    nodes = arc_length.shape[0]
    if (
        states.shape != (6 * nodes,)
        or ds.shape != (nodes - 1,)
        or strain.shape not in ((0,), (nodes,))
    ):  # no bounds checks in the compiled call
        raise ValueError(
            f"{nodes} nodes, {states.shape} states, {strain.shape} strains, {ds.shape} lengths"
        )
    return shape_kernels.node_table(
        arc_length, states, ds, strain, float(compliance), aircraft_position
    )


def node_velocities(y: np.ndarray) -> np.ndarray:
    """Node velocities (N, 3) in the fixed frame, V = u_t t + u_n n + u_b b."""
    return shape_kernels.node_velocities(np.asarray(y, dtype=float))
