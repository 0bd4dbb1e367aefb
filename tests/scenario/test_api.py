"""The Python API: what it returns is what the files hold, its errors are the CLI's."""

from __future__ import annotations

import json
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import towflight
from towflight.cli import main as cli_main
from towflight.results import CONTRACT_COLUMNS, load_cable

REPO = Path(__file__).resolve().parents[2]
LEVEL_TURN = REPO / "scenarios" / "level-turn.toml"

# 6 s of the level turn, entered at once, with a payout ramped to 10 m/s: a node is added
# (at 523 m), so the per-node fields are NaN-padded after it
SHORT = {
    "duration_s": 6.0,
    "tow.turn_rate_rad_s": {"times_s": [0.5, 1.5], "values": [0.0, 0.0748], "interp": "cosine"},
    "tow.payout_speed_m_s": {"times_s": [0.5, 2.5], "values": [0.0, 10.0], "interp": "cosine"},
}


@pytest.fixture(scope="module")
def folder_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[towflight.Results, Path]:
    out = tmp_path_factory.mktemp("api") / "turn"
    results = towflight.run(towflight.load_scenario(LEVEL_TURN, SHORT), out=out)
    assert results.completed, results.message
    return results, out


def test_mapping_overrides_are_the_cli_texts() -> None:
    texts = [
        "duration_s=6.0",
        "tow.turn_rate_rad_s={times_s=[0.5, 1.5], values=[0.0, 0.0748], interp='cosine'}",
        "tow.payout_speed_m_s={times_s=[0.5, 2.5], values=[0.0, 10.0], interp='cosine'}",
    ]
    assert towflight.load_scenario(LEVEL_TURN, SHORT) == towflight.load_scenario(LEVEL_TURN, texts)
    sc = towflight.load_scenario(LEVEL_TURN, {"cable.length_m": 600.0, "body.model": "drogue"})
    assert sc["cable"]["length_m"] == 600.0 and sc["body"]["model"] == "drogue"


@pytest.mark.parametrize(
    ("overrides", "text"),
    [
        ({"cable.lenght_m": 600.0}, "cable.lenght_m=600.0"),
        ({"cable.nodes": -3}, "cable.nodes=-3"),
        ({"tow.mode": "glider"}, "tow.mode=glider"),
    ],
)
def test_a_bad_key_raises_the_message_the_cli_prints(overrides, text, capsys) -> None:
    with pytest.raises(towflight.ScenarioError) as error:
        towflight.load_scenario(LEVEL_TURN, overrides)
    code = cli_main(["run", str(LEVEL_TURN), "--out", "unused", "--set", text])
    assert code == 2
    assert capsys.readouterr().err == f"towflight: error: {error.value}\n"
    assert next(iter(overrides)).split(".")[1] in str(error.value)  # it names the key


def test_results_are_the_files(folder_run) -> None:
    results, out = folder_run
    # the DataFrame is timeseries.csv exactly: its columns in order, its values to the bit
    on_disk = pd.read_csv(out / "timeseries.csv")
    pd.testing.assert_frame_equal(results.timeseries, on_disk, check_exact=True)
    assert tuple(results.timeseries.columns[: len(CONTRACT_COLUMNS)]) == CONTRACT_COLUMNS
    cable = load_cable(out)
    for name, field in [
        ("time_s", "time"),
        ("node_count", "node_count"),
        ("arc_length_m", "arc_length"),
        ("position_m", "position"),
        ("tension_N", "tension"),
        ("azimuth_rad", "azimuth"),
        ("depression_rad", "depression"),
        ("velocity_tnb_m_s", "velocity_tnb"),
        ("velocity_m_s", "velocity"),
    ]:
        np.testing.assert_array_equal(getattr(results, field), cable[name], err_msg=field)
    # the node count changes (payout): the first levels are padded with NaN past their nodes
    counts = results.node_count
    assert counts[0] < counts[-1] == results.tension.shape[1]
    assert np.isnan(results.tension[0, counts[0] :]).all()
    assert np.isfinite(results.tension[0, : counts[0]]).all()
    assert results.summary["status"] == "completed" and results.scenario["duration_s"] == 6.0
    np.testing.assert_array_equal(results.time, results.timeseries["time_s"])


def test_load_results_gives_the_same_results(folder_run) -> None:
    results, out = folder_run
    again = towflight.load_results(out)
    assert isinstance(again, towflight.Results) and again.outcome is None
    pd.testing.assert_frame_equal(again.timeseries, results.timeseries, check_exact=True)
    np.testing.assert_array_equal(again.position, results.position)
    assert again.summary == results.summary and again.scenario == results.scenario


def test_a_run_in_memory_equals_the_run_into_a_folder(folder_run) -> None:
    results, _ = folder_run
    memory = towflight.run(towflight.load_scenario(LEVEL_TURN, SHORT))
    assert memory.folder is None and memory.completed
    pd.testing.assert_frame_equal(memory.timeseries, results.timeseries, check_exact=True)
    for field in ("position", "tension", "depression", "velocity_tnb"):
        np.testing.assert_array_equal(getattr(memory, field), getattr(results, field))
    assert memory.scenario == results.scenario


def test_load_results_refuses_a_folder_that_is_not_one(tmp_path: Path) -> None:
    with pytest.raises(towflight.TowflightError, match="no such folder"):
        towflight.load_results(tmp_path / "missing")
    with pytest.raises(towflight.TowflightError, match="not a results folder"):
        towflight.load_results(tmp_path)


def test_every_export_resolves_and_import_stays_light() -> None:
    for name in towflight.__all__:
        assert getattr(towflight, name) is not None, name
    # `import towflight` (and so `towflight --help`) imports none of the numerics
    code = "import sys, towflight; print(sorted(m for m in sys.modules if m.startswith('num')))"
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert loaded.strip() == "[]", loaded


def test_the_example_runs(tmp_path: Path, capsys) -> None:
    example = runpy.run_path(str(REPO / "docs" / "examples" / "api_example.py"))
    results = example["main"](tmp_path / "example", duration_s=2.0)
    assert results.completed and results.scenario["cable"]["length_m"] == 600.0
    assert "levels to t = 2 s" in capsys.readouterr().out


def test_steady_is_the_cli_steady(tmp_path: Path, capsys) -> None:
    """towflight.solve_steady solves what `towflight steady` solves and writes the same
    files; its mistakes are the CLI's."""

    sc = towflight.load_scenario(LEVEL_TURN, {"cable.nodes": 11})
    tow = towflight.solve_steady(sc, turn_rate_rad_s=0.3, out=tmp_path / "api")
    argv = ["steady", str(LEVEL_TURN), "--set", "cable.nodes=11", "--turn-rate-rad-s", "0.3"]
    assert cli_main([*argv, "--out", str(tmp_path / "cli")]) == 0
    written = json.loads((tmp_path / "api" / "steady.json").read_text())
    by_cli = json.loads((tmp_path / "cli" / "steady.json").read_text())
    for key in ("tension_aircraft_end_N", "body_orbit_radius_m", "body_lag_angle_rad"):
        assert written[key] == by_cli[key] == tow.summary[key]
    assert tow.summary["aircraft_orbit_radius_m"] == pytest.approx(150.0 / 0.3)
    assert len(tow.cable["tension_N"]) == 11
    assert tow.cable["tension_N"][-1] == tow.summary["tension_aircraft_end_N"]
    with pytest.raises(towflight.ScenarioError, match=r"level-turn.toml.*--climb-rate-m-s"):
        towflight.solve_steady(str(LEVEL_TURN), climb_rate_m_s=200.0)
    with pytest.raises(towflight.SolverError, match="did not converge"):
        towflight.solve_steady(sc, turn_rate_rad_s=1.0)
