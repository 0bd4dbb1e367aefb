"""One atmosphere for cable and body: the air density at each node's own altitude.

In a layered atmosphere (``Environment.layered``, the standard atmosphere) each node and the
body feel the density at their depth z. The node positions are a running sum of the shape
from the aircraft end (``node_positions``), so a density evaluated at the new level's positions
would make every cell depend on every node and fill the banded Jacobian. Instead the density
is frozen for each step at a predictor of the nodes' depth at the half step, where the box
scheme is centred:

    z_j^{r+1/2} ~ z_j^r + dt/2 * w_j^r        (w: the node's downward velocity)

an O(dt^2) estimate, so the scheme stays second order (the error this leaves is measured by
``benchmarks/atmosphere_density_lag.py`` against a fixed-point pass on converged positions).
The equilibrium start iterates density and shape to a fixed point instead
(``steady.straight.straight_equilibrium``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from towflight.cable.box_scheme import node_positions, node_velocities

if TYPE_CHECKING:
    from towflight.simulation.step_system import StepSystem


def node_depths(
    system: StepSystem,
    x: np.ndarray,
    aircraft_position: np.ndarray,
    ds: np.ndarray | None = None,
) -> np.ndarray:
    """Depth z (m, fixed frame) of every node of the state x, body end first (element
    lengths ``ds``, default the system's)."""
    _, y = system.split(x)
    ds = system.ds if ds is None else ds
    positions = node_positions(y, ds, system.cable.compliance, aircraft_position)
    return positions[:, 2]


def prepare_node_density(
    system: StepSystem, x_old: np.ndarray, aircraft_position_old: np.ndarray, dt: float
) -> None:
    """Set ``system.node_density`` for the step from ``x_old``: the density at each node's
    half-step depth predictor. Does nothing in a uniform atmosphere."""
    if not system.env.layered:
        return
    _, y = system.split(x_old)
    depth = node_depths(system, x_old, aircraft_position_old)
    depth = depth + 0.5 * dt * node_velocities(y)[:, 2]
    system.node_density = system.env.density_at(depth)


def set_node_density_between(
    system: StepSystem,
    x_old: np.ndarray,
    x_new: np.ndarray,
    aircraft_position_old: np.ndarray,
    aircraft_position_new: np.ndarray,
    ds_new: np.ndarray | None = None,
) -> float:
    """Set the density at the mean of the old and new levels' node depths (a fixed-point
    pass on converged positions, for measuring the predictor's error); returns the largest
    relative change of the density."""
    depth = 0.5 * (
        node_depths(system, x_old, aircraft_position_old)
        + node_depths(system, x_new, aircraft_position_new, ds_new)
    )
    density = system.env.density_at(depth)
    previous = system.node_density
    system.node_density = density
    if previous is None:
        return float("inf")
    return float(np.max(np.abs(density / previous - 1.0)))
