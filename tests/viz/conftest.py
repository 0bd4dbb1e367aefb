"""A small synthetic run, in memory (StepRecord list) and on disk (a results directory).

Until the lead's ``towflight run`` exists, the visualisation is tested on a made-up run that has
the documented shape of a real one (docs/results-format.md): 50 steps of 0.1 s, a cable of 31
nodes (32 from step 30 on, as during payout) trailing behind an aircraft in a gentle climbing
turn and swinging from side to side, tension varying along the cable and in time. Nothing in it
is physics; only the file layout matters. To test on a real run instead, replace
``_make_records`` by a short ``towflight run`` and keep the fixtures' names.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from towflight.results import StepRecord

STEPS = 50
DT = 0.1
SPEED = 150.0
TURN_RATE = 0.05  # rad/s, a right turn
CLIMB_RATE = 2.0  # m/s
GRID_RATIO = 1.15


def _arc_lengths(nodes: int, first_element: float) -> np.ndarray:
    """Geometric grid from the body end, as the paper's (ratio 1.15)."""
    elements = first_element * GRID_RATIO ** np.arange(nodes - 1)
    return np.concatenate([[0.0], np.cumsum(elements)])


def _make_records(module: bool, coupled: bool) -> list[StepRecord]:
    first_element = 500.0 * (GRID_RATIO - 1.0) / (GRID_RATIO**30 - 1.0)
    records = []
    for k in range(STEPS):
        t = k * DT
        heading = TURN_RATE * t
        radius = SPEED / TURN_RATE
        aircraft = np.array(
            [radius * np.sin(heading), radius * (1 - np.cos(heading)), -CLIMB_RATE * t]
        )
        velocity = np.array([SPEED * np.cos(heading), SPEED * np.sin(heading), -CLIMB_RATE])
        nodes = 31 if k < 30 else 32
        s = _arc_lengths(nodes, first_element)
        length = float(s[-1])
        back = length - s  # distance behind the aircraft along the cable
        forward = np.array([np.cos(heading), np.sin(heading), 0.0])
        right = np.array([-np.sin(heading), np.cos(heading), 0.0])
        swing = 15.0 * np.sin(2 * np.pi * t / 3.0) * np.sin(0.5 * np.pi * back / length)
        position = (
            aircraft
            - np.outer(back * np.cos(0.35), forward)
            + np.outer(back * np.sin(0.35), [0.0, 0.0, 1.0])
            + np.outer(swing, right)
        )
        tension = 3000.0 + 2.0 * s + 300.0 * np.sin(2 * np.pi * t / 2.0) * s / length
        body_outputs = {}
        if module:
            body_outputs = {
                "body_roll_rad": 0.1 * np.sin(2 * np.pi * t / 3.0),
                "body_pitch_rad": 0.05,
                "body_yaw_rad": heading + 0.1 * np.cos(2 * np.pi * t / 3.0),
            }
        aircraft_outputs = {}
        if coupled:
            aircraft_outputs = {
                "aircraft_roll_rad": float(np.arctan(SPEED * TURN_RATE / 9.81)),
                "aircraft_pitch_rad": 0.02,
                "aircraft_yaw_rad": heading,
                "aircraft_airspeed_m_s": SPEED + np.sin(t),
                "aircraft_throttle": 0.6 + 0.1 * np.sin(t),
            }
        records.append(
            StepRecord(
                time=t,
                arc_length=s,
                position=position,
                tension=tension,
                azimuth=np.full(nodes, heading),
                depression=np.full(nodes, 0.35),
                velocity_tnb=np.zeros((nodes, 3)),
                velocity=np.tile(velocity, (nodes, 1)),
                cable_length=length,
                body_position=position[0] + np.array([0.0, 0.0, 0.3]),
                aircraft_position=aircraft,
                aircraft_velocity=velocity,
                payout_speed=0.0 if k < 30 else 10.0,
                iterations=0 if k == 0 else 3,
                body_outputs=body_outputs,
                aircraft_outputs=aircraft_outputs,
            )
        )
    return records


def write_results_dir(records: list[StepRecord], out: Path, name: str) -> Path:
    """Write records as a results directory in the documented format (the four files)."""
    out.mkdir(parents=True, exist_ok=True)
    width = max(r.node_count for r in records)
    steps = len(records)

    def padded(attr: str, trailing: tuple[int, ...]) -> np.ndarray:
        array = np.full((steps, width, *trailing), np.nan)
        for k, r in enumerate(records):
            array[k, : r.node_count] = getattr(r, attr)
        return array

    np.savez(
        out / "cable.npz",
        time_s=np.array([r.time for r in records]),
        node_count=np.array([r.node_count for r in records], dtype=int),
        arc_length_m=padded("arc_length", ()),
        position_m=padded("position", (3,)),
        tension_N=padded("tension", ()),
        azimuth_rad=padded("azimuth", ()),
        depression_rad=padded("depression", ()),
        velocity_tnb_m_s=padded("velocity_tnb", (3,)),
        velocity_m_s=padded("velocity", (3,)),
    )
    columns: dict[str, list[float]] = {}
    for r in records:
        row = {
            "time_s": r.time,
            "tension_aircraft_end_N": r.tension[-1],
            "tension_body_end_N": r.tension[0],
            "cable_length_m": r.cable_length,
            "node_count": r.node_count,
            **{f"aircraft_{a}_m": v for a, v in zip("xyz", r.aircraft_position, strict=True)},
            **{f"body_{a}_m": v for a, v in zip("xyz", r.body_position, strict=True)},
            **{f"aircraft_v{a}_m_s": v for a, v in zip("xyz", r.aircraft_velocity, strict=True)},
            "payout_speed_m_s": r.payout_speed,
            "solver_iterations": r.iterations,
            **r.body_outputs,
            **r.aircraft_outputs,
        }
        for key, value in row.items():
            columns.setdefault(key, []).append(float(value))
    header = ",".join(columns)
    table = np.column_stack([columns[key] for key in columns])
    np.savetxt(
        out / "timeseries.csv", table, delimiter=",", header=header, comments="", fmt="%.17g"
    )
    (out / "scenario.toml").write_text(f'name = "{name}"\ndt_s = {DT}\nduration_s = 4.9\n')
    summary = {
        "status": "completed",
        "message": "",
        "wall_time_s": 0.05,
        "steps": steps - 1,
        "simulated_time_s": records[-1].time,
        "solver_iterations_mean": 3.0,
        "solver_iterations_max": 3,
        "jacobian_evaluations": 1,
        "scenario": name,
        "towflight_version": "0.1.0",
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return out


@pytest.fixture(scope="session")
def synthetic_records() -> list[StepRecord]:
    """Records of a coupled run with the 6-DOF module (all optional columns present)."""
    return _make_records(module=True, coupled=True)


@pytest.fixture(scope="session")
def results_dir(synthetic_records: list[StepRecord], tmp_path_factory: pytest.TempPathFactory):
    """The coupled module run as a results directory."""
    return write_results_dir(
        synthetic_records, tmp_path_factory.mktemp("run") / "coupled", "synthetic coupled swing"
    )


@pytest.fixture(scope="session")
def drogue_records() -> list[StepRecord]:
    """Records of a prescribed-path run with a point drogue (no optional attitude columns)."""
    return _make_records(module=False, coupled=False)


@pytest.fixture(scope="session")
def drogue_results_dir(drogue_records: list[StepRecord], tmp_path_factory: pytest.TempPathFactory):
    """The drogue run as a results directory."""
    return write_results_dir(
        drogue_records, tmp_path_factory.mktemp("run") / "drogue", "synthetic drogue swing"
    )
