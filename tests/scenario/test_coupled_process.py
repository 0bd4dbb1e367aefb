"""The coupled run with JSBSim in a process of its own ([tow] jsbsim_process = "separate",
towpoint/process.py) against the in-process run ("same"): the same files byte for byte, the
parent without jsbsim, Ctrl-C to the whole process group, no child left behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from towflight.results import load_timeseries

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "coupled-level-turn.toml"

#: a run through the command line that reports the modules it imported
PROGRAM = """
import json, sys
from towflight.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _run(out: Path, process: str, duration: float = 4.0) -> set[str]:
    command = [sys.executable, "-c", PROGRAM, "run", str(SCENARIO), "--out", str(out),
               "--quiet", "--set", f"duration_s={duration}",
               "--set", f"tow.jsbsim_process={process}"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(command, capture_output=True, text=True, check=True, env=env)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 0, done.stderr
    return set(report["modules"])


def _results(out: Path) -> dict[str, bytes]:
    """The run's files but scenario.toml (which records the choice), summary.json without its
    wall time."""
    files = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    files.pop("scenario.toml")
    summary = json.loads(files.pop("summary.json"))
    assert summary.pop("wall_time_s") > 0.0 and summary["status"] == "completed"
    files["summary.json"] = json.dumps(summary).encode()
    return files


@pytest.mark.integration
def test_jsbsim_in_its_own_process_gives_the_in_process_files_byte_for_byte(tmp_path):
    same = _run(tmp_path / "same", "same")
    separate = _run(tmp_path / "separate", "separate")
    files = _results(tmp_path / "separate")
    assert files == _results(tmp_path / "same")
    assert {"timeseries.csv", "summary.json"} < set(files) and any("cable/" in f for f in files)
    assert b"aircraft_roll_rad" in files["timeseries.csv"]  # the flown aircraft's outputs
    assert "jsbsim" in same
    assert "jsbsim" not in separate  # only the child flies
    assert "towflight.towpoint.process" in separate


def _session_processes(session: int) -> list[int]:
    """The live processes of a session (field 6 of /proc/PID/stat), zombies left out."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    fields = stat.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[3]) == session and fields[0] != "Z":
                found.append(int(entry))
    return found


@pytest.mark.integration
def test_ctrl_c_to_the_process_group_stops_a_coupled_run_cleanly_and_ends_the_child(tmp_path):
    """A terminal's Ctrl-C goes to the parent and the child: the child ignores it and flies
    the step in progress, the parent stops after it and keeps what it computed."""
    out = tmp_path / "stopped"
    command = [sys.executable, "-m", "towflight.cli", "run", str(SCENARIO), "--out", str(out),
               "--quiet", "--set", "tow.jsbsim_process=separate"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(
        command, env=env, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + 60.0
    csv = out / "timeseries.csv"
    while time.monotonic() < deadline and process.poll() is None:
        if csv.exists() and csv.read_bytes().count(b"\n") > 20:
            break
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be stopped"
    assert len(_session_processes(process.pid)) == 2  # the simulation and its JSBSim child
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 1, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert (
        summary["message"]
        == f"interrupted by the user (Ctrl-C) at t = {summary['simulated_time_s']:g} s"
    )
    rows = load_timeseries(out)["time_s"]
    assert rows[-1] == summary["simulated_time_s"] and rows.size == summary["steps"] + 1
    assert "autopilot_saturation" in summary  # read from the child before it ended
    deadline = time.monotonic() + 10.0
    while _session_processes(process.pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not _session_processes(process.pid)
