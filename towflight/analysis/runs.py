"""The runs the studies are made of: one scenario in one tow-point mode, and the untowed flight.

- ``prescribed``: the paper's tow point, which follows the schedules exactly (its acceleration
  jumps wherever a schedule jumps or bends);
- ``jsbsim``: JSBSim flies the same schedules with its autopilot and feels the cable force
  (the coupled co-simulation);
- ``replay``: the prescribed mode driven by a recorded tow-point path (the coupled run's, or
  the untowed flight's: ``replay-untowed``).

Every mode runs ``consistent_scenario``: one atmosphere (JSBSim's) for all.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.results import load_timeseries
from towflight.runner import run_scenario

MODES = ("prescribed", "jsbsim", "replay")
#: the fourth run: the cable replaying the same manoeuvre flown without the tow force
UNTOWED_REPLAY = "replay-untowed"
MODE_LABELS = {
    "prescribed": "prescribed path",
    "jsbsim": "coupled (JSBSim)",
    "replay": "replay of the flown path",
    UNTOWED_REPLAY: "replay of the untowed flight",
}


@dataclass
class ModeRun:
    """One mode's run: where its results are and how it ended."""

    mode: str
    out_dir: Path
    status: str
    message: str
    wall_time: float
    steps: int
    columns: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    trim_throttle: float = math.nan  # JSBSim's trim at t = 0 (jsbsim mode only)


def consistent_scenario(scenario: dict[str, Any]) -> dict[str, Any]:
    """The scenario every mode of a comparison runs: one atmosphere for all.

    JSBSim flies in the standard atmosphere, so the prescribed and replayed runs get it too
    (``environment.atmosphere = "isa"``, each node and the body at its own altitude, the
    fixed frame's origin at ``tow.altitude_m``); the wind is the scenario's in every mode. The
    result is checked as a jsbsim scenario (``dt_s`` a whole multiple of ``tow.jsbsim_dt_s``,
    no vertical wind): a mismatch raises ``ScenarioError`` naming the keys.
    """
    sc = copy.deepcopy(scenario)
    sc["environment"]["atmosphere"] = "isa"
    flown = copy.deepcopy(sc)
    flown["tow"]["mode"] = "jsbsim"
    flown["tow"]["replay_file"] = ""
    scenario_io.validate(flown)
    return sc


def mode_scenario(scenario: dict[str, Any], mode: str, replay_file: Path | None = None) -> dict:
    """A copy of ``scenario`` run in ``mode`` (and replaying ``replay_file``)."""
    sc = copy.deepcopy(scenario)
    sc["tow"]["mode"] = mode
    if mode == "replay":
        if replay_file is None:
            raise ValueError("the replay mode needs the recorded timeseries.csv")
        sc["tow"]["replay_file"] = str(Path(replay_file).resolve())
    else:
        sc["tow"]["replay_file"] = ""  # a replay scenario compared: its file is not used
    return sc


def run_mode(sc: dict[str, Any], label: str, out_dir: Path, quiet: bool) -> ModeRun:
    """Run ``sc`` into the results folder ``out_dir / label``; a run that fails part-way
    keeps what it recorded (its columns) and says why (status, message)."""
    folder = out_dir / label
    sim = assemble.simulation(sc)
    outcome = run_scenario(sim, sc, folder, quiet=quiet)
    columns = load_timeseries(folder) if outcome.last is not None else {}
    trim = getattr(sim.tow_point, "trim_report", None) or {}
    return ModeRun(
        label,
        folder,
        outcome.status,
        outcome.message,
        outcome.wall_time,
        outcome.steps,
        columns,
        float(trim.get("throttle", math.nan)),
    )


def fly_untowed(scenario: dict[str, Any]) -> tuple[dict[str, np.ndarray], float]:
    """The JSBSim flight of the scenario's schedules with no tow force.

    Returns the flight as columns (time_s, aircraft_{x,y,z}_m, aircraft_v{x,y,z}_m_s,
    aircraft_airspeed_m_s, aircraft_throttle) on the cable run's time grid (a file of them
    can be replayed), and the trim throttle at t = 0.
    """
    sc = copy.deepcopy(scenario)
    sc["tow"]["mode"] = "jsbsim"
    tow_point = assemble.tow_point(sc)
    zero = np.zeros(3)
    dt = sc["dt_s"]
    steps = int(round(sc["duration_s"] / dt))
    states = [tow_point.start(zero)]
    trim = float(tow_point.trim_report["throttle"])
    for n in range(1, steps + 1):
        states.append(tow_point.advance(n * dt, zero))
    columns = {
        "time_s": np.array([s.time for s in states]),
        **{
            f"aircraft_{axis}_m": np.array([s.position[k] for s in states])
            for k, axis in enumerate("xyz")
        },
        **{
            f"aircraft_v{axis}_m_s": np.array([s.velocity[k] for s in states])
            for k, axis in enumerate("xyz")
        },
        "aircraft_airspeed_m_s": np.array([s.outputs["aircraft_airspeed_m_s"] for s in states]),
        "aircraft_throttle": np.array([s.outputs["aircraft_throttle"] for s in states]),
    }
    return columns, trim
