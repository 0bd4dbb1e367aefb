"""The command line: results files, exit codes, messages without tracebacks."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from towflight.cli import main
from towflight.results import CONTRACT_COLUMNS, load_cable, load_timeseries

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_help_reads_well(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    assert "towflight run scenarios/level-turn.toml --out runs/turn" in out
    assert "run" in out and "keys" in out


def test_help_imports_no_numerics():
    """``towflight --help`` and every command's ``--help`` build the parser only: the commands
    import what they run lazily (towflight/cli/), so no numpy, pandas or scenario schema."""
    code = (
        "import sys\n"
        "from towflight.cli import main\n"
        "for argv in ([], ['run'], ['compare'], ['steady'], ['sweep'], ['plot'], ['view'], "
        "['keys']):\n"
        "    try:\n"
        "        main([*argv, '--help'])\n"
        "    except SystemExit:\n"
        "        pass\n"
        "heavy = ('numpy', 'pandas', 'numba', 'towflight.scenario', 'towflight.api')\n"
        "print(sorted(m for m in sys.modules if m.startswith(heavy)), file=sys.stderr)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stderr.strip() == "[]", result.stderr
    assert result.stdout.count("usage: towflight") == 8


def test_run_writes_the_results_folder(tmp_path):
    out = tmp_path / "turn"
    code = main(
        [
            "run",
            str(SCENARIOS / "level-turn.toml"),
            "--out",
            str(out),
            "--set",
            "duration_s=15",
            "--quiet",
        ]
    )
    assert code == 0
    columns = load_timeseries(out)
    for name in CONTRACT_COLUMNS:
        assert name in columns
    assert columns["time_s"].size == 151  # t = 0 and 150 steps
    assert np.allclose(np.diff(columns["time_s"]), 0.1)
    cable = load_cable(out)
    assert cable["position_m"].shape == (151, 31, 3)
    # the aircraft end of the cable is the tow point, in both files
    assert np.allclose(cable["position_m"][:, -1, 0], columns["aircraft_x_m"])
    assert np.allclose(cable["tension_N"][:, -1], columns["tension_aircraft_end_N"], rtol=1e-10)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["steps"] == 150
    assert summary["solver_iterations_max"] >= summary["solver_iterations_mean"] > 0
    resolved = (out / "scenario.toml").read_text()
    assert "duration_s = 15.0" in resolved and "grading_ratio = 1.15" in resolved


def test_failed_run_keeps_what_it_computed(tmp_path):
    out = tmp_path / "fail"
    # one iteration per step cannot follow the turn entry: the run stops part-way
    code = main(
        [
            "run",
            str(SCENARIOS / "level-turn.toml"),
            "--out",
            str(out),
            "--quiet",
            "--set",
            "solver.max_iterations=1",
            "--set",
            "duration_s=20",
        ]
    )
    assert code == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert "did not converge" in summary["message"] and "t = " in summary["message"]
    steps = summary["steps"]
    assert 0 < steps < 200
    assert load_timeseries(out)["time_s"].size == steps + 1
    assert load_cable(out)["tension_N"].shape[0] == steps + 1
    assert (out / "scenario.toml").exists()


def test_bad_input_exits_2_without_traceback(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "towflight.cli",
            "run",
            str(SCENARIOS / "level-turn.toml"),
            "--out",
            str(tmp_path / "x"),
            "--set",
            "cable.lenght_m=3",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "lenght_m: unknown key (did you mean 'length_m'?)" in result.stderr


def test_vertical_cable_is_a_clear_failure(tmp_path):
    out = tmp_path / "slow"
    # at 2 m/s the drogue's drag (0.1 N) cannot lift 15 N of cable: it hangs nearly vertical
    code = main(
        [
            "run",
            str(SCENARIOS / "straight-tow.toml"),
            "--out",
            str(out),
            "--quiet",
            "--set",
            "tow.speed_m_s=2.0",
        ]
    )
    assert code == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "vertical" in summary["message"]


def test_an_observer_failing_part_way_still_leaves_the_results(tmp_path):
    """A fault outside the physics (here an observer raising) ends the run as failed, with
    the records so far written and the cause in summary.json."""
    from towflight import assemble
    from towflight import scenario as scenario_io
    from towflight.runner import run_scenario

    sc = scenario_io.load(SCENARIOS / "level-turn.toml", ["duration_s=5"])
    calls = []

    def observer(record):
        calls.append(record.time)
        if len(calls) == 11:
            raise RuntimeError("viewer went away")

    outcome = run_scenario(assemble.simulation(sc), sc, tmp_path / "r", [observer])
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert outcome.status == "failed" and summary["status"] == "failed"
    assert "RuntimeError: viewer went away" in summary["message"]
    assert "Traceback" in summary["traceback"]
    assert load_timeseries(tmp_path / "r")["time_s"].size == 11
