"""Nothing is lost: the results folder streamed while the run goes, signals, resume.

Resumed runs are compared byte for byte with uninterrupted ones (summary.json aside from its
wall time), in the prescribed mode with payout (node insertions) and the 6-DOF module, in the
replay mode and in the JSBSim mode.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cli import main
from towflight.errors import RunInterrupted
from towflight.results import chunk_paths, load_cable, load_timeseries
from towflight.results import writer as results_writer
from towflight.runner import run_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
ROOT = Path(__file__).resolve().parents[2]
#: paper 1, shortened: the turn entry and the start of the payout (two node insertions)
PAYOUT = [
    "duration_s=6",
    "tow.payout_speed_m_s={times_s=[0.5, 1.5], values=[0.0, 10.0], interp='cosine'}",
    "tow.turn_rate_rad_s={times_s=[1.0, 1.0], values=[0.0, 0.0748]}",
]


def folder_files(out: Path) -> dict[str, bytes]:
    """Every file of a results folder, summary.json without its wall time."""
    files = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    summary = json.loads(files.pop("summary.json"))
    summary.pop("wall_time_s")
    files["summary.json"] = json.dumps(summary).encode()
    return files


def stop_at(level: int):
    """An observer that stops the run at an output level, as a signal would."""
    seen = []

    def observer(record):
        seen.append(record.time)
        if len(seen) == level:
            raise RunInterrupted("SIGTERM")

    return observer


def _scenario(name: str, overrides: list[str]) -> dict:
    return scenario_io.load(SCENARIOS / f"{name}.toml", overrides)


def _interrupt_and_resume(sc: dict, tmp_path: Path, level: int, flush_seconds: float) -> None:
    reference, resumed = tmp_path / "reference", tmp_path / "resumed"
    assert run_scenario(assemble.simulation(sc), sc, reference).status == "completed"
    first = run_scenario(
        assemble.simulation(sc), sc, resumed, [stop_at(level)], flush_seconds=flush_seconds
    )
    assert first.status == "failed" and "interrupted by SIGTERM at t = " in first.message
    assert (resumed / "checkpoint" / "state.bin").is_file()
    outcome = run_scenario(assemble.simulation(sc), sc, resumed, resume=True)
    assert outcome.status == "completed", outcome.message
    assert folder_files(resumed) == folder_files(reference)
    assert len(chunk_paths(reference)) > 1  # the resume crossed chunk files


@pytest.fixture
def small_chunks(monkeypatch):
    """A few levels per chunk file, so that runs of seconds span several."""
    monkeypatch.setattr(results_writer, "CHUNK_BYTES", 1)
    return results_writer.chunk_levels_for(31)


@pytest.mark.parametrize("flush_seconds", [0.0, 1e9], ids=["every-level", "first-level-only"])
def test_prescribed_run_with_payout_resumes_identically(tmp_path, small_chunks, flush_seconds):
    """Checkpoints at every level, or only at the first (no flush at a full chunk since
    round 7: the levels written after the checkpoint, whole chunk files among them, are
    dropped and computed again); the payout inserts nodes meanwhile."""
    sc = _scenario("paper-1-circle-payout", PAYOUT)
    _interrupt_and_resume(sc, tmp_path, 2 * small_chunks + 3, flush_seconds)


def _not_the_loops(record):
    raise AttributeError("a record made with its tables")


def test_a_folder_of_format_1_reads_and_resumes(tmp_path, small_chunks, monkeypatch):
    """A folder an older towflight left (cable/ of format 1: the node tables in .npz files,
    here written by the writer's path for records made with their tables) reads the same as
    one of format 2, and resumes: its open chunk goes on in format 1, the chunks after it
    in format 2, and the whole reads bit for bit as an uninterrupted run of today."""
    sc = _scenario("paper-1-circle-payout", PAYOUT)
    reference, old = tmp_path / "reference", tmp_path / "old"
    assert run_scenario(assemble.simulation(sc), sc, reference).status == "completed"
    assert {p.suffix for p in chunk_paths(reference)} == {".bin"}
    with monkeypatch.context() as patch:  # the records' own tables, into .npz files
        patch.setattr(results_writer.Levels, "pull", _not_the_loops)
        first = run_scenario(
            assemble.simulation(sc), sc, old, [stop_at(small_chunks + 3)], flush_seconds=0.0
        )
    assert first.status == "failed"
    assert {p.suffix for p in chunk_paths(old)} == {".npz"}
    before, expected = load_cable(old), load_cable(reference)
    levels, width = before["tension_N"].shape
    assert np.array_equal(
        before["position_m"], expected["position_m"][:levels, :width], equal_nan=True
    )
    outcome = run_scenario(assemble.simulation(sc), sc, old, resume=True)
    assert outcome.status == "completed", outcome.message
    suffixes = [p.suffix for p in chunk_paths(old)]
    assert suffixes[:2] == [".npz", ".npz"] and set(suffixes[2:]) == {".bin"}, suffixes
    assert (old / "timeseries.csv").read_bytes() == (reference / "timeseries.csv").read_bytes()
    cable = load_cable(old)
    assert cable.keys() == expected.keys()
    for name, values in expected.items():
        assert values.dtype == cable[name].dtype
        assert values.tobytes() == cable[name].tobytes(), name


def test_damped_generalised_alpha_run_with_payout_resumes_identically(tmp_path, small_chunks):
    """The cable's history (Kelvin-Voigt strain, generalised-alpha rates) and the body's
    carried rates go into the checkpoint: without them the resumed run would differ."""
    sc = _scenario(
        "paper-1-circle-payout",
        [
            *PAYOUT,
            "cable.axial_damping_N_s=3000.0",
            "solver.time_scheme='generalized_alpha'",
        ],
    )
    _interrupt_and_resume(sc, tmp_path, 2 * small_chunks + 3, 0.0)


def test_replay_run_resumes_identically(tmp_path, small_chunks):
    recorded = tmp_path / "recorded"
    sc = _scenario("level-turn", ["duration_s=4"])
    run_scenario(assemble.simulation(sc), sc, recorded)
    replay = _scenario(
        "level-turn",
        ["duration_s=4", "tow.mode=replay", f"tow.replay_file='{recorded / 'timeseries.csv'}'"],
    )
    _interrupt_and_resume(replay, tmp_path, small_chunks + 2, 1e9)


@pytest.mark.integration
@pytest.mark.parametrize("process", ["separate", "same"])
def test_jsbsim_run_resumes_identically(tmp_path, small_chunks, process):
    """JSBSim is re-flown from t = 0 with the recorded tow forces (in its own process, where
    the interrupted run's child had a step flown ahead, or in the simulation's)."""
    sc = _scenario("coupled-level-turn", ["duration_s=3", f"tow.jsbsim_process={process}"])
    _interrupt_and_resume(sc, tmp_path, small_chunks + 3, 1e9)


@pytest.mark.integration
def test_where_jsbsim_flies_does_not_bar_a_resume(tmp_path, small_chunks):
    """tow.jsbsim_process changes where the flight runs, not its results: a folder run in
    the simulation's process, its scenario.toml as written before the key existed, resumes
    with JSBSim in a process of its own, byte for byte the uninterrupted run."""
    same = _scenario("coupled-level-turn", ["duration_s=3", "tow.jsbsim_process=same"])
    reference, resumed = tmp_path / "reference", tmp_path / "resumed"
    assert run_scenario(assemble.simulation(same), same, reference).status == "completed"
    first = run_scenario(assemble.simulation(same), same, resumed, [stop_at(small_chunks + 3)])
    assert first.status == "failed"
    recorded = resumed / "scenario.toml"
    lines = recorded.read_text().splitlines(keepends=True)
    older = [line for line in lines if not line.startswith("jsbsim_process")]
    assert len(older) == len(lines) - 1
    recorded.write_text("".join(older))
    separate = _scenario("coupled-level-turn", ["duration_s=3", "tow.jsbsim_process=separate"])
    outcome = run_scenario(assemble.simulation(separate), separate, resumed, resume=True)
    assert outcome.status == "completed", outcome.message
    resumed_files, reference_files = folder_files(resumed), folder_files(reference)
    # the folder keeps the scenario it was started with
    assert resumed_files.pop("scenario.toml") != reference_files.pop("scenario.toml")
    assert resumed_files == reference_files


def test_the_folder_is_readable_while_the_run_goes(tmp_path):
    sc = _scenario("level-turn", ["duration_s=2"])
    out = tmp_path / "live"
    seen = []

    def reader(record):
        # the writer flushed every level before this one (flush_seconds = 0, in this thread)
        if not (out / "timeseries.csv").exists():  # the first level: nothing flushed yet
            assert not seen
            seen.append((0, load_cable(out)["time_s"].size))
            return
        rows = load_timeseries(out)["time_s"]
        cable = load_cable(out)
        seen.append((rows.size, cable["time_s"].size))
        assert np.array_equal(rows, cable["time_s"])
        assert json.loads((out / "summary.json").read_text())["status"] == "running"

    outcome = run_scenario(
        assemble.simulation(sc), sc, out, [reader], flush_seconds=0.0, background=False
    )
    assert outcome.status == "completed", outcome.message
    assert seen == [(k, k) for k in range(len(seen))]
    assert len(seen) == 21


def test_output_decimation_keeps_every_kth_level_of_the_full_run(tmp_path):
    full, sparse = tmp_path / "full", tmp_path / "sparse"
    sc = _scenario("level-turn", ["duration_s=3"])
    run_scenario(assemble.simulation(sc), sc, full)
    sc5 = _scenario("level-turn", ["duration_s=3", "output_dt_s=0.5"])
    run_scenario(assemble.simulation(sc5), sc5, sparse)
    every = load_timeseries(full)
    kept = load_timeseries(sparse)
    assert np.allclose(kept["time_s"], np.arange(7) * 0.5)
    for name, column in kept.items():
        if name != "solver_iterations":
            assert np.array_equal(column, every[name][::5]), name
    assert np.array_equal(load_cable(sparse)["tension_N"], load_cable(full)["tension_N"][::5])
    summary = json.loads((sparse / "summary.json").read_text())
    assert summary["steps"] == 30


def test_output_dt_must_be_a_multiple_of_dt(tmp_path):
    code = main(
        ["run", str(SCENARIOS / "level-turn.toml"), "--out", str(tmp_path / "x"), "--quiet"]
        + ["--set", "output_dt_s=0.25"]
    )
    assert code == 2
    assert not (tmp_path / "x").exists()


def test_resume_refuses_another_scenario_and_a_completed_run(tmp_path, capsys):
    out = tmp_path / "run"
    base = ["run", str(SCENARIOS / "level-turn.toml"), "--out", str(out), "--quiet"]
    assert main([*base, "--set", "duration_s=1"]) == 0
    assert main([*base, "--set", "duration_s=1", "--resume"]) == 2
    assert "no checkpoint to resume from" in capsys.readouterr().err
    assert main([*base, "--set", "duration_s=2", "--resume"]) == 2
    err = capsys.readouterr().err
    assert "the scenario differs" in err and "duration_s: 1.0 then, 2.0 now" in err
    assert "(--set duration_s=1.0)" in err  # what to add to resume it as it was run


#: simulated seconds of a run that must still be going a second of wall time in, at its
#: first flush after the start (a run flushes every second, and since round 7 not at a full
#: chunk: 150 s of the level turn take 0.7 s here)
LONG_S = 600.0


def _start_run(out: Path, duration: float) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "towflight.cli", "run", str(SCENARIOS / "level-turn.toml")]
    command += ["--out", str(out), "--quiet", "--set", f"duration_s={duration}"]
    return subprocess.Popen(command, env=env, stderr=subprocess.PIPE, text=True)


def _wait_for_rows(out: Path, rows: int, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and process.poll() is None:
        csv = out / "timeseries.csv"
        if csv.exists() and csv.read_bytes().count(b"\n") > rows:
            return
        time.sleep(0.05)
    raise AssertionError("the run wrote no rows")


@pytest.mark.parametrize(
    "name",
    ["SIGTERM", pytest.param("SIGHUP", marks=pytest.mark.slow)],  # the same path
)
def test_a_signal_stops_the_run_like_ctrl_c(tmp_path, name):
    out = tmp_path / name
    process = _start_run(out, LONG_S)
    _wait_for_rows(out, 20, process)
    process.send_signal(getattr(signal, name))
    _, err = process.communicate(timeout=60)
    assert process.returncode == 1, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert f"interrupted by {name} at t = {summary['simulated_time_s']:g} s" in summary["message"]
    rows = load_timeseries(out)["time_s"]
    assert rows[-1] == summary["simulated_time_s"] and rows.size == summary["steps"] + 1


def test_kill_9_keeps_the_flushed_rows_and_resumes_identically(tmp_path):
    """The run must still be going when the kill lands: the first flush after the start comes
    a second of wall time in, so the run is made several seconds long (``LONG_S``)."""
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    assert (
        main(
            ["run", str(SCENARIOS / "level-turn.toml"), "--out", str(reference), "--quiet"]
            + ["--set", f"duration_s={LONG_S}"]
        )
        == 0
    )
    process = _start_run(killed, LONG_S)
    _wait_for_rows(killed, 30, process)
    process.kill()
    process.communicate(timeout=60)
    rows = load_timeseries(killed)
    assert rows["time_s"].size > 30
    assert json.loads((killed / "summary.json").read_text())["status"] == "running"
    assert load_cable(killed, rows["time_s"].size)["time_s"].size >= 1
    code = main(
        ["run", str(SCENARIOS / "level-turn.toml"), "--out", str(killed), "--quiet"]
        + ["--set", f"duration_s={LONG_S}", "--resume"]
    )
    assert code == 0
    assert folder_files(killed) == folder_files(reference)


def test_a_torn_last_row_is_left_out(tmp_path):
    sc = _scenario("level-turn", ["duration_s=0.5"])
    out = tmp_path / "torn"
    run_scenario(assemble.simulation(sc), sc, out)
    with open(out / "timeseries.csv", "a", encoding="utf-8") as handle:
        handle.write("0.6,1192.07")  # a kill inside the write of a flush
    assert load_timeseries(out)["time_s"].size == 6


def test_a_run_stopped_before_its_second_flush_resumes_from_t_0(tmp_path, small_chunks):
    """The first level is flushed (and checkpointed, with no tow force yet) at once."""
    sc = _scenario("level-turn", ["duration_s=3"])
    _interrupt_and_resume(sc, tmp_path, 3, 1e9)
