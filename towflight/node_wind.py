"""One wind for cable, body and aircraft: a wind field evaluated where each of them is.

With a wind field (``Environment.wind_field``: a profile, gusts, turbulence;
towflight/weather/) each cell of the box scheme and the body see the air's velocity at their
own position and time. The node positions are a running sum of the shape from the aircraft
end (``box_scheme.node_positions``), so a wind evaluated at the new level's positions would
make every cell depend on every node and fill the banded Jacobian. As for the density of a
layered atmosphere (``towflight.air``), the wind is frozen for each step at a predictor of
the nodes' positions at the half step, where the box scheme is centred:

    R_j^{r+1/2} ~ R_j^r + dt/2 * V_j^r,      t^{r+1/2} = t^r + dt/2

(an O(dt^2) estimate of the place, the exact time), and each cell takes the mean of its two
nodes' winds. The body takes the wind at its own centre's predictor. The error this leaves
is measured by ``benchmarks/wind_lag.py`` against a fixed-point pass on converged positions
(``set_node_wind_between``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from towflight.cable.box_scheme import node_velocities
from towflight.results.layout import WIND_COLUMN

if TYPE_CHECKING:
    from towflight.simulation.step_system import StepSystem


def wind_points(system: StepSystem, x: np.ndarray, aircraft_position: np.ndarray) -> np.ndarray:
    """The nodes' positions (body end first) and the body's centre, (N + 1, 3)."""
    body_state, _ = system.split(x)
    positions = system.node_positions(x, aircraft_position)
    body = np.asarray(system.body.position(body_state, positions[0]), dtype=float)
    return np.vstack([positions, body])


def prepare_node_wind(
    system: StepSystem,
    x_old: np.ndarray,
    aircraft_position_old: np.ndarray,
    time_old: float,
    dt: float,
) -> None:
    """Set ``system.node_wind`` and ``system.body_wind`` for the step from ``x_old`` (at
    ``time_old``): the wind at each node's and the body's half-step predictor. Does nothing
    without a wind field."""
    field = system.env.wind_field
    if field is None:
        return
    _, y = system.split(x_old)
    velocities = node_velocities(y)
    points = wind_points(system, x_old, aircraft_position_old)
    points[:-1] += 0.5 * dt * velocities
    points[-1] += 0.5 * dt * velocities[0]  # the body moves with the cable's end
    wind = field.velocity(points, time_old + 0.5 * dt)
    system.node_wind, system.body_wind = wind[:-1], wind[-1]


def set_node_wind_between(
    system: StepSystem,
    x_old: np.ndarray,
    x_new: np.ndarray,
    aircraft_position_old: np.ndarray,
    aircraft_position_new: np.ndarray,
    time_old: float,
    dt: float,
) -> float:
    """Set the wind at the mean of the old and new levels' positions, at the half step (a
    fixed-point pass on converged positions, for measuring the predictor's error); returns
    the largest change of the wind, m/s."""
    field = system.env.wind_field
    assert field is not None
    points = 0.5 * (
        wind_points(system, x_old, aircraft_position_old)
        + wind_points(system, x_new, aircraft_position_new)
    )
    wind = field.velocity(points, time_old + 0.5 * dt)
    previous = system.node_wind
    system.node_wind, system.body_wind = wind[:-1], wind[-1]
    if previous is None:
        return float("inf")
    return float(np.max(np.abs(wind[:-1] - previous)))


def wind_outputs(
    env_field: object, aircraft_position: np.ndarray, body_position: np.ndarray, time: float
) -> dict[str, float]:
    """The timeseries.csv columns of the wind at the aircraft and at the body (m/s, fixed
    frame), at a level's own positions and time."""
    wind = env_field.velocity(np.vstack([aircraft_position, body_position]), time)  # type: ignore[attr-defined]
    columns = {}
    for where, row in zip(("aircraft", "body"), wind, strict=True):
        for axis, value in zip("xyz", row, strict=True):
            columns[WIND_COLUMN.format(at=where, axis=axis)] = float(value)
    return columns
