"""A coupled run in one atmosphere: the flown aircraft, the cable and the body in the same
standard atmosphere and the same wind, and the autopilot's saturations reported."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cli import main
from towflight.results import load_timeseries
from towflight.runner import run_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
STRAIGHT = SCENARIOS / "straight-tow.toml"


def _run(overrides: list[str], out: Path) -> dict[str, np.ndarray]:
    sc = scenario_io.load(STRAIGHT, ["duration_s=10", *overrides])
    outcome = run_scenario(assemble.simulation(sc), sc, out)
    assert outcome.status == "completed", outcome.message
    return load_timeseries(out)


@pytest.mark.integration
def test_coupled_tow_at_3000_m_pulls_as_the_prescribed_isa_run(tmp_path, measured):
    """Before, JSBSim flew in the standard atmosphere (0.909 kg/m3 at 3000 m) while cable and
    body felt the uniform 1.22: 1192 N against 931 N. Now both are in the standard
    atmosphere, each node at its own altitude: the coupled tension is the prescribed one to the
    trim's residual (the project's bound: 2 %)."""
    flown = _run(["tow.mode=jsbsim", "tow.altitude_m=3000"], tmp_path / "flown")
    prescribed = _run(["environment.atmosphere=isa", "tow.altitude_m=3000"], tmp_path / "isa")
    t_flown = flown["tension_aircraft_end_N"]
    t_prescribed = prescribed["tension_aircraft_end_N"]
    difference = float(np.max(np.abs(t_flown / t_prescribed - 1.0)))
    measured("coupled 3000 m: aircraft-end tension, N", float(t_flown[-1]))
    measured("prescribed ISA 3000 m: aircraft-end tension, N", float(t_prescribed[-1]))
    measured("coupled against prescribed ISA: max relative difference", difference)
    assert difference < 0.02


@pytest.mark.integration
def test_headwind_is_felt_by_the_aircraft_too(tmp_path, measured):
    """A 10 m/s headwind: JSBSim flies 150 m/s through the air, so over the ground it makes
    140 m/s, and the cable (which sees the same air) pulls as in still air at 150 m/s."""
    wind = ["environment.wind_m_s=[-10.0, 0.0, 0.0]"]
    flown = _run(["tow.mode=jsbsim", *wind], tmp_path / "flown")
    still = _run(["tow.mode=jsbsim"], tmp_path / "still")
    ground = np.hypot(flown["aircraft_vx_m_s"], flown["aircraft_vy_m_s"])
    excess = flown["aircraft_airspeed_m_s"] - ground
    measured("headwind 10 m/s: airspeed minus ground speed, min, m/s", float(excess.min()))
    measured("headwind 10 m/s: airspeed minus ground speed, max, m/s", float(excess.max()))
    assert np.all(np.abs(excess - 10.0) < 0.5)
    assert flown["tension_aircraft_end_N"][-1] == pytest.approx(
        still["tension_aircraft_end_N"][-1], rel=1e-4
    )


@pytest.mark.integration
def test_saturation_reaches_summary_json_and_the_terminal(tmp_path, capsys):
    """A speed step the engines cannot follow at once: full throttle from the step on."""
    out = tmp_path / "step"
    code = main(
        [
            "run",
            str(STRAIGHT),
            "--out",
            str(out),
            "--quiet",
            "--set",
            "tow.mode=jsbsim",
            "--set",
            "duration_s=4",
            "--set",
            "tow.speed_m_s={times_s = [1.0, 1.0], values = [150.0, 200.0]}",
        ]
    )
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    full = [s for s in summary["autopilot_saturation"] if s["limit"] == "throttle_full"]
    assert full and full[0]["start_s"] == pytest.approx(1.0, abs=0.01)
    assert "autopilot: throttle at full" in capsys.readouterr().err


def test_prescribed_runs_report_no_autopilot(tmp_path):
    sc = scenario_io.load(STRAIGHT, ["duration_s=0.2"])
    run_scenario(assemble.simulation(sc), sc, tmp_path / "p")
    assert "autopilot_saturation" not in json.loads((tmp_path / "p" / "summary.json").read_text())
