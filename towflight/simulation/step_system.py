"""The per-step nonlinear system: the cable's box scheme, the body and the tow-point boundary.

Unknowns at the new time level, in this order (the ordering keeps the Jacobian banded):

    x = [body state (n_b) | node 0: T, theta, phi, u_t, u_n, u_b | node 1 | ... | node N-1]

Equations, in this order:

    body rows (n_b + 3): the body's equations of motion and its velocity matching at s = 0
    cell rows (6 per element): the box scheme on elements 0 .. N-2
    aircraft rows (3): u_t, u_n, u_b at s = L equal the tow-point velocity plus (1 + strain) u_c
        along t (the winch releases stretched cable)

That is 6 N + n_b unknowns and as many equations (paper-notes: 6 per node plus 9 body states).

``levels`` places the cell and body equations in time (numerics/generalized_alpha.py: the
paper's centred scheme, or generalised-alpha, which damps the highest frequencies); the
velocity rows at both ends hold at the new level in either. What the step needs from the level
before beyond the unknowns (the strain of a damped cable, the rates of generalised-alpha) is
the system's ``history`` (cable/history.py) and ``body_rates``, advanced by ``accept``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from towflight.body.base import TowedBody
from towflight.body.drogue import Drogue
from towflight.cable import kernels
from towflight.cable.box_scheme import (
    node_positions,
    node_table,
    prepare_cells,
)
from towflight.cable.history import CableHistory
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.banded import BandedPattern
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.simulation import drogue_step


@dataclass
class StepSystem:
    """The equations of one time step for a given mesh, body and cable.

    Attributes:
        cable: cable properties.
        arc_length: unstretched s of the nodes, body end first, shape (N,).
        body: the towed body.
        env: the air.
        levels: the time levels of the cell and body equations (default: centred).
        history: the cable's history at the current level; None until the first step is
            accepted (the start is steady: strain eT, no rates).
        body_rates: the rates of the body's ``rated`` quantity at the current level.
    """

    cable: CableProperties
    arc_length: np.ndarray
    body: TowedBody
    env: Environment
    levels: TimeLevels = field(default_factory=TimeLevels.centred)
    history: CableHistory | None = None
    body_rates: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.nodes = int(self.arc_length.shape[0])
        self.n_body = int(self.body.n_states)
        self.ds = np.diff(self.arc_length)
        self.size = self.n_body + 6 * self.nodes
        self.pattern = self._pattern()
        #: air density at each node for the coming step (a layered atmosphere), set by
        #: ``towflight.air``; None: the environment's uniform density
        self.node_density: np.ndarray | None = None
        #: the wind at each node (N, 3) and at the body (3,) for the coming step (a wind
        #: field), set by ``towflight.node_wind``; None: the environment's uniform wind
        self.node_wind: np.ndarray | None = None
        self.body_wind: np.ndarray | None = None

    # --- layout -------------------------------------------------------------------------
    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(body state, node states of shape (6, N)) from the unknown vector."""
        return x[: self.n_body], x[self.n_body :].reshape(self.nodes, 6).T

    def join(self, body_state: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.concatenate([body_state, y.T.ravel()])

    def _pattern(self) -> BandedPattern:
        nb, N = self.n_body, self.nodes
        body_rows = np.arange(nb + 3)
        first_cell = nb + 3
        aircraft_rows = np.arange(first_cell + 6 * (N - 1), first_cell + 6 * (N - 1) + 3)
        column_rows: list[np.ndarray] = [body_rows] * nb
        colour = list(range(12, 12 + nb))
        for j in range(N):
            rows = []
            if j == 0:
                rows.append(body_rows)
            if j >= 1:
                rows.append(np.arange(first_cell + 6 * (j - 1), first_cell + 6 * j))
            if j <= N - 2:
                rows.append(np.arange(first_cell + 6 * j, first_cell + 6 * (j + 1)))
            if j == N - 1:
                rows.append(aircraft_rows)
            node_rows = np.concatenate(rows)
            for k in range(6):
                column_rows.append(node_rows)
                # nodes two apart share no equation: 12 colours cover the whole cable
                colour.append(6 * (j % 2) + k)
        return BandedPattern.from_columns(column_rows, np.array(colour))

    def scales(self, tension: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(unknown scales, row scales) for finite-difference steps and convergence tests."""
        node = np.array([tension, 1.0, 1.0, speed, speed, speed])
        body = np.asarray(self.body.state_scales(), dtype=float)
        unknowns = np.concatenate([body, np.tile(node, self.nodes)])
        rows = np.concatenate(
            [body, np.full(3, speed), np.tile(node, self.nodes - 1), np.full(3, speed)]
        )
        return unknowns, rows

    # --- equations ----------------------------------------------------------------------
    def end_force_and_velocity(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cable force on the body (-T t) and the cable's velocity at s = 0, fixed frame."""
        return kernels.body_end(np.ascontiguousarray(y[:, 0]))

    def step_equations(
        self,
        x_old: np.ndarray,
        tow_velocity: np.ndarray,
        payout_speed: float,
        dt: float,
        new_length: float | None = None,
    ) -> Callable[[np.ndarray], np.ndarray]:
        """The residual of the step from x_old as a function of x_new (old level prepared once).

        ``new_length`` is the unstretched length at the new level (the aircraft-end node moves
        to it); None keeps the current one. The function carries ``banded_jacobian`` (its
        compiled Jacobian) and, for a ``Drogue`` on the centred scheme, ``compiled_driver``
        (the whole solve compiled, simulation/drogue_step.py), which the solver uses.
        """
        return self._equations(x_old, tow_velocity, payout_speed, dt, new_length, steady=False)

    def _equations(
        self,
        x_old: np.ndarray,
        tow_velocity: np.ndarray,
        payout_speed: float,
        dt: float,
        new_length: float | None,
        steady: bool,
    ) -> Callable[[np.ndarray], np.ndarray]:
        body_old, y_old = self.split(x_old)
        force_old, velocity_old = self.end_force_and_velocity(y_old)
        ds_new, end_speed = self.ds, 0.0
        if new_length is not None and new_length != self.arc_length[-1]:
            ds_new = self.ds.copy()
            ds_new[-1] = new_length - self.arc_length[-2]
            if ds_new[-1] <= 0.0:
                raise ValueError("the cable's end passed its last interior node")
            end_speed = (new_length - self.arc_length[-1]) / dt
        history, body_rates = self._history(y_old, steady)
        levels = self.levels
        rho = self.node_density
        cell_density = None if rho is None else 0.5 * (rho[1:] + rho[:-1])
        wind = self.node_wind
        cell_wind = None if wind is None else 0.5 * (wind[1:] + wind[:-1])
        cells = prepare_cells(
            y_old,
            self.ds,
            dt,
            self.cable,
            self.env,
            ds_new,
            end_speed,
            levels,
            history,
            cell_density,
            cell_wind,
        )
        # the aircraft-end node's new strain, slope * T_new + intercept (cable/damping.py):
        # the cells' own coefficients at the last node, for the Python rows and the compiled
        # ones alike
        end_slope, end_intercept = cells.end_strain()
        body, n_body, nodes = self.body_in_air(), self.n_body, self.nodes
        # the body's own scheme for the centred levels; generalised-alpha otherwise
        body_levels = levels if levels.uses_rates else None
        tow = np.asarray(tow_velocity, dtype=float)

        size = self.size
        # the boundary constants of a drogue's step on the centred scheme: its residual, its
        # boundary Jacobian and its whole solve compiled (simulation/drogue_step.py); the
        # 6-DOF module and a drogue on generalised-alpha levels go through Python
        compiled = None
        if type(body) is Drogue and body_levels is None and not steady:
            compiled = drogue_step.boundary_constants(
                body, dt, force_old, velocity_old, tow, payout_speed, (end_slope, end_intercept)
            )

        def body_rows(x_new: np.ndarray) -> np.ndarray:
            """The body's equations and its velocity matching at s = 0 (n_body + 3 rows)."""
            force_new, velocity_new = kernels.body_end(x_new[n_body : n_body + 6])
            return body.residual(
                x_new[:n_body],
                body_old,
                force_new,
                force_old,
                velocity_new,
                velocity_old,
                dt,
                levels=body_levels,
                rates_old=body_rates,
            )

        def aircraft_rows(x_new: np.ndarray, out: np.ndarray) -> None:
            top = x_new[-6:]
            release = (1.0 + (end_slope * top[0] + end_intercept)) * payout_speed
            kernels.aircraft_end_rows(top, tow, release, out)

        def residual(x_new: np.ndarray) -> np.ndarray:
            out = np.empty(size)
            out[: n_body + 3] = body_rows(x_new)
            out[n_body + 3 : -3] = cells(x_new[n_body:].reshape(nodes, 6).T).T.ravel()
            aircraft_rows(x_new, out[-3:])
            return out

        def banded_jacobian(
            x: np.ndarray, f0: np.ndarray, scales: np.ndarray, out: np.ndarray | None = None
        ) -> np.ndarray:
            """The step's Jacobian in LAPACK band storage by forward differences (steps as
            ``numerics.banded.finite_difference_jacobian``): the cells compiled, each in its
            own 12 unknowns; the body rows in the body's unknowns and node 0's; the aircraft
            rows in node N-1's. In ``out`` (zeroed first) if it has the band's shape and
            layout (a retiring LU's storage, ``QuasiNewtonSolver._refresh``)."""
            kl, ku = self.pattern.kl, self.pattern.ku
            diagonal = kl + ku
            # Fortran order: the column-wise layout the LU works in (numerics/banded.py)
            shape = (2 * kl + ku + 1, size)
            if out is not None and out.shape == shape and out.flags.f_contiguous:
                ab = out
                ab.fill(0.0)
            else:
                ab = np.zeros(shape, order="F")
            steps = 1.49e-8 * np.maximum(np.abs(x), scales)
            # f0 is the residual at x (the solver's invariant): its cell rows are the cells'
            # values there, so the differences need no evaluation at x itself
            cells.jacobian(
                x[n_body:].reshape(nodes, 6),
                steps[n_body:].reshape(nodes, 6),
                ab,
                diagonal,
                n_body + 3,
                n_body,
                f0[n_body + 3 : size - 3],
            )
            if compiled is not None:  # the boundary rows of a drogue's step, compiled
                drogue_step.boundary_jacobian(x, f0, steps, ab, diagonal, compiled)
                return ab
            body_f0, top_f0 = f0[: n_body + 3], f0[-3:]
            top_rows = np.arange(size - 3, size)
            top_out = np.empty(3)
            for column in range(n_body + 6):
                xp = x.copy()
                xp[column] += steps[column]
                h = xp[column] - x[column]
                rows = np.arange(n_body + 3)
                ab[diagonal + rows - column, column] = (body_rows(xp) - body_f0) / h
            for column in range(size - 6, size):
                xp = x.copy()
                xp[column] += steps[column]
                h = xp[column] - x[column]
                aircraft_rows(xp, top_out)
                ab[diagonal + top_rows - column, column] = (top_out - top_f0) / h
            return ab

        residual.banded_jacobian = banded_jacobian
        if compiled is not None:
            residual.compiled_driver = drogue_step.compiled_driver(cells, compiled)
        return residual

    def _history(self, y_old: np.ndarray, steady: bool) -> tuple[CableHistory, np.ndarray]:
        """The history of the old level: the accepted one, or steady at y_old."""
        if steady or self.history is None:
            history = CableHistory.steady(y_old, self.cable)
        else:
            history = self.history
        if steady or self.body_rates is None:
            return history, np.zeros(self.body.n_rates)
        return history, self.body_rates

    def accept(
        self, x_old: np.ndarray, x_new: np.ndarray, dt: float, new_length: float | None = None
    ) -> None:
        """Make x_new, solved from x_old over dt, the current level: advance the history and
        move the aircraft-end node to ``new_length`` (None keeps it)."""
        body_old, y_old = self.split(x_old)
        body_new, y_new = self.split(x_new)
        history, body_rates = self._history(y_old, steady=False)
        end_speed = 0.0
        if new_length is not None:
            end_speed = (new_length - self.arc_length[-1]) / dt
        self.history = history.advanced(y_old, y_new, self.cable, self.levels, dt, end_speed)
        _, velocity_old = self.end_force_and_velocity(y_old)
        _, velocity_new = self.end_force_and_velocity(y_new)
        self.body_rates = self.levels.new_rate(
            np.asarray(self.body.rated(body_new, velocity_new), float),
            np.asarray(self.body.rated(body_old, velocity_old), float),
            body_rates,
            dt,
        )
        if new_length is not None:
            self.set_length(new_length)

    def remeshed(self, arc_length: np.ndarray, history: CableHistory | None) -> StepSystem:
        """The system on a new mesh, with the history carried over to it."""
        return StepSystem(
            self.cable,
            arc_length,
            self.body,
            self.env,
            self.levels,
            history,
            None if self.body_rates is None else self.body_rates.copy(),
        )

    def strain(self, x: np.ndarray) -> np.ndarray:
        """The material strain at the nodes of the current level."""
        return self._strain(self.split(x)[1])

    def _strain(self, y: np.ndarray) -> np.ndarray:
        damped = self._damped_strain()
        return self.cable.compliance * y[0] if damped is None else damped

    def _damped_strain(self) -> np.ndarray | None:
        """The history's strain with axial damping; None: the paper's cable, strain eT."""
        if self.history is not None and self.cable.axial_damping > 0.0:
            return self.history.strain
        return None

    def node_positions(self, x: np.ndarray, aircraft_position: np.ndarray) -> np.ndarray:
        """Node positions (N, 3) of the current level from its shape and strain."""
        _, y = self.split(x)
        strain = self._strain(y)
        return node_positions(y, self.ds, self.cable.compliance, aircraft_position, strain)

    def node_table(self, x: np.ndarray, aircraft_position: np.ndarray) -> np.ndarray:
        """The current level's per-node values, (N, 13) (a record's ``nodes``), with the
        strain ``node_positions`` uses."""
        return node_table(
            self.arc_length,
            x[self.n_body :],
            self.ds,
            self.cable.compliance,
            np.asarray(aircraft_position, dtype=float),
            self._damped_strain(),
        )

    def body_in_air(self) -> TowedBody:
        """The body at the air density of the cable's end node and in the wind at its own
        centre, if the body can take them."""
        body = self.body
        with_density = getattr(body, "with_air_density", None)
        if self.node_density is not None and with_density is not None:
            body = with_density(float(self.node_density[0]))
        if self.body_wind is not None:
            body = body.with_wind(self.body_wind)
        return body

    def set_length(self, length: float) -> None:
        """Move the aircraft-end node to the unstretched length ``length``."""
        if length == self.arc_length[-1]:
            return  # a winch holding the cable: every step, nothing to move
        self.arc_length = self.arc_length.copy()
        self.arc_length[-1] = length
        self.ds = np.diff(self.arc_length)

    def steady_residual(self, x: np.ndarray, tow_velocity: np.ndarray) -> np.ndarray:
        """The equations with the old level equal to the new: the scheme's own steady state.

        With y_old = y_new the time differences vanish, so this is the steady box scheme and
        the body's equilibrium; the time step is immaterial (1 s).
        """
        return self._equations(x, tow_velocity, 0.0, 1.0, None, steady=True)(x)

    def tension_on_aircraft(self, x: np.ndarray) -> np.ndarray:
        """The cable's pull on the tow point, T t at s = L (towards the body), N."""
        _, y = self.split(x)
        tension, azimuth, depression = float(y[0, -1]), float(y[1, -1]), float(y[2, -1])
        # t of cable/equations.py's triad, on floats (every step asks for it)
        cp = math.cos(depression)
        t = (-math.cos(azimuth) * cp, -math.sin(azimuth) * cp, math.sin(depression))
        return np.array([tension * t[0], tension * t[1], tension * t[2]])
