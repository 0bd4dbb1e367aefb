"""``steady(scenario, ...)``: the steady tow of a scenario, solved directly, and its files.

The scenario gives the cable, the body, the air, the mesh and the time step; the flight is
the scenario's speed at t = 0 with the given turn and climb rates (``turn.Flight``). The
state is that of ``turn.turn_equilibrium`` (the discrete relative equilibrium), with the
aircraft at the origin heading along x at t = 0, as a run starts. Its geometry: a right turn
(W > 0) circles the centre (0, V_h / W, 0); radii are horizontal distances from the turn's
axis; the body's lag is the angle on the orbit by which it trails the aircraft (positive:
behind), and as a distance the arc of that angle on the body's own orbit. In straight flight
the radii are infinite (null in JSON) and the lag is the along-track distance behind.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cable.box_scheme import node_positions
from towflight.cable.mesh import graded_arc_lengths
from towflight.errors import ScenarioError
from towflight.simulation.step_system import StepSystem
from towflight.steady.turn import Flight, turn_equilibrium

CABLE_COLUMNS = (
    "node",
    "arc_length_m",
    "x_m",
    "y_m",
    "z_m",
    "orbit_radius_m",
    "tension_N",
    "azimuth_rad",
    "depression_rad",
    "u_t_m_s",
    "u_n_m_s",
    "u_b_m_s",
)


@dataclass(frozen=True)
class SteadyTow:
    """The steady tow: ``summary`` (the keys of steady.json) and the cable's node arrays."""

    summary: dict[str, Any]
    cable: dict[str, np.ndarray]

    def write(self, folder: Path) -> None:
        """``folder/steady.json`` and ``folder/steady_cable.csv``."""
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "steady.json").write_text(json.dumps(self.summary, indent=2) + "\n")
        with open(folder / "steady_cable.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(CABLE_COLUMNS)
            columns = [self.cable[c] for c in CABLE_COLUMNS]
            for row in zip(*columns, strict=True):
                writer.writerow([int(row[0])] + [_number(v) for v in row[1:]])


def _number(value: float) -> str:
    return "" if not math.isfinite(value) else repr(float(value))


def check_flight(sc: dict[str, Any], turn_rate: float, climb_rate: float) -> Flight:
    """The flight of the steady tow, or ScenarioError naming the bad value."""
    speed = float(scenario_io.schedule(sc["tow"]["speed_m_s"])(0.0))
    if not math.isfinite(turn_rate):
        raise ScenarioError(f"--turn-rate-rad-s = {turn_rate}: must be a finite number")
    if not math.isfinite(climb_rate) or abs(climb_rate) >= speed:
        raise ScenarioError(
            f"--climb-rate-m-s = {climb_rate}: must be smaller in size than [tow] speed_m_s "
            f"at t = 0 ({speed:g} m/s), the speed along the path"
        )
    if turn_rate != 0.0 and any(w != 0.0 for w in sc["environment"]["wind_m_s"]):
        raise ScenarioError(
            f"[environment] wind_m_s = {sc['environment']['wind_m_s']} with --turn-rate-rad-s "
            f"= {turn_rate}: a turn in a wind has no steady state (the wind's direction turns "
            "in the aircraft's frame); use wind_m_s = [0, 0, 0] or a straight flight"
        )
    return Flight(speed, float(turn_rate), float(climb_rate))


def steady(
    sc: dict[str, Any], turn_rate_rad_s: float = 0.0, climb_rate_m_s: float = 0.0
) -> SteadyTow:
    """The steady tow of the validated scenario ``sc`` (``scenario.load``) in a flight at its
    speed at t = 0, turning at ``turn_rate_rad_s`` (positive right) and climbing at
    ``climb_rate_m_s``. Raises ScenarioError for bad input, SolverError if it finds none."""
    started = time.perf_counter()
    flight = check_flight(sc, turn_rate_rad_s, climb_rate_m_s)
    env = assemble.environment(sc)
    c = sc["cable"]
    system = StepSystem(
        assemble.cable(sc),
        graded_arc_lengths(c["length_m"], c["nodes"], c["grading_ratio"]),
        assemble.body(sc, env),
        env,
        assemble.time_levels(sc),
    )
    solve_started = time.perf_counter()
    solution = turn_equilibrium(system, flight, sc["dt_s"], tolerance=1e-12)
    solve_time = time.perf_counter() - solve_started
    summary, cable = describe(system, flight, solution.x)
    summary |= {
        "turn_rate_rad_s": flight.turn_rate,
        "climb_rate_m_s": flight.climb_rate,
        "speed_m_s": flight.speed,
        "dt_s": sc["dt_s"],
        "nodes": system.nodes,
        "solver_iterations": solution.iterations,
        "jacobian_evaluations": solution.jacobians,
        "continuation_steps": solution.continuation_steps,
        "residual": solution.residual,
        "solve_time_s": round(solve_time, 6),
        "wall_time_s": round(time.perf_counter() - started, 6),
        "scenario": sc["name"],
    }
    return SteadyTow(summary, cable)


def describe(
    system: StepSystem, flight: Flight, x: np.ndarray
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Tensions, orbit radii, depth and lag of the steady state x (module doc), and the
    cable's node table."""
    body_state, y = system.split(x)
    positions = node_positions(y, system.ds, system.cable.compliance, np.zeros(3))
    body = np.asarray(system.body.position(body_state, positions[0]), float)
    w = flight.turn_rate
    if w != 0.0:
        centre = np.array([0.0, flight.horizontal_speed / w, 0.0])
        radii = np.hypot(positions[:, 0] - centre[0], positions[:, 1] - centre[1])
        body_radius = float(np.hypot(body[0] - centre[0], body[1] - centre[1]))
        aircraft_angle = math.atan2(-centre[1], -centre[0])
        body_angle = math.atan2(body[1] - centre[1], body[0] - centre[0])
        lag = math.copysign(1.0, w) * (aircraft_angle - body_angle)
        lag = (lag + math.pi) % (2.0 * math.pi) - math.pi
        geometry = {
            "aircraft_orbit_radius_m": abs(flight.horizontal_speed / w),
            "body_orbit_radius_m": body_radius,
            # how far inside the aircraft's circle the body flies (negative: outside)
            "body_inside_m": abs(flight.horizontal_speed / w) - body_radius,
            "body_lag_angle_rad": lag,
            "body_lag_distance_m": lag * body_radius,
        }
    else:
        radii = np.full(system.nodes, math.inf)
        geometry = {
            "aircraft_orbit_radius_m": None,
            "body_orbit_radius_m": None,
            "body_inside_m": None,
            "body_lag_angle_rad": 0.0,
            "body_lag_distance_m": float(-body[0]),
        }
    summary = {
        "tension_aircraft_end_N": float(y[0, -1]),
        "tension_body_end_N": float(y[0, 0]),
        **geometry,
        "body_below_aircraft_m": float(body[2]),
        "body_position_m": [float(v) for v in body],
        # the module's attitude and rates (body/module.py); none for a drogue
        **{k: float(v) for k, v in system.body.outputs(body_state).items()},
    }
    cable = {
        "node": np.arange(system.nodes),
        "arc_length_m": system.arc_length,
        "x_m": positions[:, 0],
        "y_m": positions[:, 1],
        "z_m": positions[:, 2],
        "orbit_radius_m": radii,
        "tension_N": y[0],
        "azimuth_rad": y[1],
        "depression_rad": y[2],
        "u_t_m_s": y[3],
        "u_n_m_s": y[4],
        "u_b_m_s": y[5],
    }
    return summary, cable
