"""The results writer's file work on its own thread (results/background.py): the same files,
nothing lost on a stop, and a failure there stops the run with a clear message.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest
import test_streaming

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.errors import RunInterrupted
from towflight.results import chunk_paths
from towflight.results import writer as results_writer
from towflight.results.background import FileWorker, ResultsWriteError
from towflight.runner import run_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
#: paper 1, shortened (node insertions), and a folder's files: test_streaming's
PAYOUT = test_streaming.PAYOUT
folder_files = test_streaming.folder_files


@pytest.fixture
def sc(monkeypatch) -> dict:
    """The payout case with a few levels a chunk, so that it spans several chunk files."""
    monkeypatch.setattr(results_writer, "CHUNK_BYTES", 1)
    return scenario_io.load(SCENARIOS / "paper-1-circle-payout.toml", PAYOUT)


def test_jobs_run_in_order_and_a_failure_is_carried_back():
    worker, done = FileWorker(), []
    for k in range(20):
        worker.submit(lambda k=k: done.append(k))
    worker.wait()
    assert done == list(range(20))

    def fail() -> None:
        raise OSError(28, "No space left on device")

    worker.submit(fail)
    worker.submit(lambda: done.append("after"))  # may be handed over before the failure shows
    with pytest.raises(ResultsWriteError, match=r"writing the results failed \(OSError: "):
        worker.wait()
    with pytest.raises(ResultsWriteError, match="No space left on device"):
        worker.submit(lambda: done.append("later"))
    with pytest.raises(ResultsWriteError):
        worker.close()
    assert done == list(range(20))  # nothing ran after the failure
    assert not any(t.name == "towflight-writer" and t.is_alive() for t in threading.enumerate())


def test_the_thread_writes_the_same_files(sc, tmp_path):
    inline, thread = tmp_path / "inline", tmp_path / "thread"
    for out, background in ((inline, False), (thread, True)):
        outcome = run_scenario(
            assemble.simulation(sc), sc, out, flush_seconds=0.0, background=background
        )
        assert outcome.status == "completed", outcome.message
    assert len(chunk_paths(inline)) > 1
    assert folder_files(thread) == folder_files(inline)


def test_a_stopped_run_keeps_its_levels_and_resumes_identically(sc, tmp_path, monkeypatch):
    monkeypatch.setattr(results_writer, "BACKGROUND", True)
    reference, resumed = tmp_path / "reference", tmp_path / "resumed"
    assert run_scenario(assemble.simulation(sc), sc, reference).status == "completed"
    seen = []

    def stop(record):
        seen.append(record.time)
        if len(seen) == 37:
            raise RunInterrupted("SIGTERM")

    first = run_scenario(assemble.simulation(sc), sc, resumed, [stop], flush_seconds=0.0)
    assert first.status == "failed" and "interrupted by SIGTERM" in first.message
    # every level the writer was given (the writer is the first observer: the 37th too) is in
    # the folder: the thread was waited for
    rows = (resumed / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + 37
    outcome = run_scenario(assemble.simulation(sc), sc, resumed, resume=True)
    assert outcome.status == "completed", outcome.message
    assert folder_files(resumed) == folder_files(reference)


def test_a_failed_write_fails_the_run_says_why_and_the_folder_resumes(sc, tmp_path, monkeypatch):
    reference, broken = tmp_path / "reference", tmp_path / "broken"
    assert run_scenario(assemble.simulation(sc), sc, reference).status == "completed"
    original, calls = results_writer.write_states, []

    def write_states(path, blocks):
        calls.append(path)
        if len(calls) == 12:
            raise OSError(28, "No space left on device")
        original(path, blocks)

    monkeypatch.setattr(results_writer, "write_states", write_states)
    outcome = run_scenario(assemble.simulation(sc), sc, broken, flush_seconds=0.0, background=True)
    assert outcome.status == "failed"
    assert "writing the results failed (OSError: [Errno 28] No space left on device)" in (
        outcome.message
    )
    summary = json.loads((broken / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["message"] == outcome.message
    assert outcome.steps < 60  # it stopped the run, not just its last flush
    assert not any(t.name == "towflight-writer" and t.is_alive() for t in threading.enumerate())
    monkeypatch.setattr(results_writer, "write_states", original)
    resumed = run_scenario(assemble.simulation(sc), sc, broken, resume=True)
    assert resumed.status == "completed", resumed.message
    assert folder_files(broken) == folder_files(reference)
