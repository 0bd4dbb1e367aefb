"""What a run produces, step by step, and how it is written to a results directory.

Observers (rerun logging, the live viewer, progress) receive one ``StepRecord`` per time level
from the simulation loop; ``RunRecorder`` keeps them all and writes the files described in
docs/results-format.md.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
import tomli_w


@dataclass(frozen=True)
class StepRecord:
    """The whole system at one time level (fixed frame, SI units).

    Node 0 is the body end (s = 0), the last node the aircraft end (s = L).
    """

    time: float
    arc_length: np.ndarray  # (N,) unstretched s from the body end, m
    position: np.ndarray  # (N, 3) node positions, m
    tension: np.ndarray  # (N,) T, N
    azimuth: np.ndarray  # (N,) theta, rad
    depression: np.ndarray  # (N,) phi, rad
    velocity_tnb: np.ndarray  # (N, 3) u_t, u_n, u_b, m/s
    velocity: np.ndarray  # (N, 3) node velocity in the fixed frame, m/s
    cable_length: float  # unstretched length L, m
    body_position: np.ndarray  # (3,) centre of mass of the body, m
    aircraft_position: np.ndarray  # (3,) tow point, m
    aircraft_velocity: np.ndarray  # (3,) tow point velocity, m/s
    payout_speed: float  # u_c, m/s
    iterations: int  # nonlinear iterations of the step that produced this level
    body_outputs: dict[str, float] = field(default_factory=dict)
    aircraft_outputs: dict[str, float] = field(default_factory=dict)

    @property
    def node_count(self) -> int:
        return int(self.arc_length.shape[0])


class StepObserver(Protocol):
    """Anything that wants to see the run as it goes (called once per time level)."""

    def __call__(self, record: StepRecord) -> None: ...


CONTRACT_COLUMNS = (
    "time_s",
    "tension_aircraft_end_N",
    "tension_body_end_N",
    "cable_length_m",
    "node_count",
    "aircraft_x_m",
    "aircraft_y_m",
    "aircraft_z_m",
    "body_x_m",
    "body_y_m",
    "body_z_m",
)


def timeseries_columns(records: list[StepRecord]) -> dict[str, np.ndarray]:
    """One column per quantity, one row per time level (docs/results-format.md)."""

    def column(get) -> np.ndarray:
        return np.array([get(r) for r in records], dtype=float)

    columns: dict[str, np.ndarray] = {
        "time_s": column(lambda r: r.time),
        "tension_aircraft_end_N": column(lambda r: r.tension[-1]),
        "tension_body_end_N": column(lambda r: r.tension[0]),
        "cable_length_m": column(lambda r: r.cable_length),
        "node_count": column(lambda r: r.node_count),
    }
    for axis, name in enumerate("xyz"):
        columns[f"aircraft_{name}_m"] = column(lambda r, a=axis: r.aircraft_position[a])
    for axis, name in enumerate("xyz"):
        columns[f"body_{name}_m"] = column(lambda r, a=axis: r.body_position[a])
    for axis, name in enumerate("xyz"):
        columns[f"aircraft_v{name}_m_s"] = column(lambda r, a=axis: r.aircraft_velocity[a])
    for axis, name in enumerate("xyz"):
        columns[f"body_v{name}_m_s"] = column(lambda r, a=axis: r.velocity[0, a])
    columns["payout_speed_m_s"] = column(lambda r: r.payout_speed)
    columns["solver_iterations"] = column(lambda r: r.iterations)
    extra_keys: list[str] = []
    for r in records:
        for key in (*r.body_outputs, *r.aircraft_outputs):
            if key not in extra_keys:
                extra_keys.append(key)
    for key in extra_keys:
        columns[key] = column(
            lambda r, k=key: r.body_outputs.get(k, r.aircraft_outputs.get(k, np.nan))
        )
    return columns


def cable_arrays(records: list[StepRecord]) -> dict[str, np.ndarray]:
    """Per-node arrays of every time level, NaN-padded to the largest node count."""
    levels = len(records)
    width = max((r.node_count for r in records), default=0)

    def padded(get, trailing: tuple[int, ...] = ()) -> np.ndarray:
        out = np.full((levels, width, *trailing), np.nan)
        for k, r in enumerate(records):
            values = get(r)
            out[k, : values.shape[0]] = values
        return out

    return {
        "time_s": np.array([r.time for r in records], dtype=float),
        "node_count": np.array([r.node_count for r in records], dtype=np.int64),
        "arc_length_m": padded(lambda r: r.arc_length),
        "position_m": padded(lambda r: r.position, (3,)),
        "tension_N": padded(lambda r: r.tension),
        "azimuth_rad": padded(lambda r: r.azimuth),
        "depression_rad": padded(lambda r: r.depression),
        "velocity_tnb_m_s": padded(lambda r: r.velocity_tnb, (3,)),
        "velocity_m_s": padded(lambda r: r.velocity, (3,)),
    }


def write_timeseries(path: Path, columns: dict[str, np.ndarray]) -> None:
    """One row per time level; floats in their shortest exact form (they read back equal)."""
    names = list(columns)
    integer_columns = {"node_count", "solver_iterations"}
    formats = [(lambda v: str(int(v))) if n in integer_columns else _exact for n in names]
    rows = zip(*(columns[n] for n in names), strict=True)
    with open(path, "w", encoding="utf-8") as out:
        out.write(",".join(names) + "\n")
        for row in rows:
            out.write(",".join(f(v) for f, v in zip(formats, row, strict=True)) + "\n")


def _exact(value: float) -> str:
    # repr of a Python float is the shortest string that reads back to the same double
    return repr(float(value))


def write_run(
    out_dir: Path | str, records: list[StepRecord], scenario: dict, summary: dict
) -> None:
    """Write timeseries.csv, cable.npz, scenario.toml and summary.json into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if records:
        write_timeseries(out / "timeseries.csv", timeseries_columns(records))
    else:
        (out / "timeseries.csv").write_text(",".join(CONTRACT_COLUMNS) + "\n")
    np.savez_compressed(out / "cable.npz", **cable_arrays(records))
    (out / "scenario.toml").write_text(tomli_w.dumps(scenario))
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")


def load_timeseries(path: Path | str) -> dict[str, np.ndarray]:
    """timeseries.csv (of a results folder, or the file itself) as a dict of columns.

    ``pandas.read_csv`` reads the file just as well.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "timeseries.csv"
    table = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.atleast_1d(table[name]) for name in table.dtype.names}
