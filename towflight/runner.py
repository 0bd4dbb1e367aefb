"""Run a simulation into its results folder (the glue between the loop, the files and signals).

The folder is written while the run goes (results/writer.py) with a checkpoint at every flush
(checkpoint.py); SIGINT, SIGTERM and SIGHUP stop the run at the end of the step in progress,
so that what was computed is flushed and summary.json says which signal stopped it and when
(a second signal stops it at once). ``resume=True`` continues a folder from its checkpoint.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from towflight import __version__
from towflight import checkpoint as checkpoint_io
from towflight.errors import RunInterrupted, TowflightError
from towflight.results import StepObserver, load_scenario_file
from towflight.results import writer as results_writer
from towflight.results.background import ResultsWriteError
from towflight.results.writer import ResultsWriter, chunk_levels_for
from towflight.simulation import LoopState, Run, RunOutcome, Simulation

#: the signals that stop a run cleanly (SIGHUP: the terminal closed)
STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)


def summary(
    outcome: RunOutcome | None, scenario_name: str, wall_before: float = 0.0
) -> dict[str, Any]:
    """summary.json (docs/results-format.md); ``outcome`` None while the run goes."""
    if outcome is None:
        return {
            "status": "running",
            "message": "the run is in progress, or was killed: see timeseries.csv for how far "
            "it got; `towflight run SCENARIO --out DIR --resume` continues it",
            "scenario": scenario_name,
            "towflight_version": __version__,
        }
    return {
        "status": outcome.status,
        "message": outcome.message,
        "wall_time_s": round(wall_before + outcome.wall_time, 4),
        "steps": outcome.steps,
        "simulated_time_s": outcome.simulated_time,
        "solver_iterations_mean": outcome.iterations_mean,
        "solver_iterations_max": outcome.iterations_max,
        "jacobian_evaluations": outcome.jacobians,
        **outcome.fallbacks.summary(),
        "scenario": scenario_name,
        "towflight_version": __version__,
        **({"traceback": outcome.traceback} if outcome.traceback else {}),
    }


@contextlib.contextmanager
def stop_on_signals(run: Run) -> Iterator[None]:
    """While the run goes: the first SIGINT/SIGTERM/SIGHUP asks it to stop after the step in
    progress (``Run.stop_requested``), a second one stops it at once."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers can only be set from the main thread
        return

    def handler(number: int, _frame: object) -> None:
        name = signal.Signals(number).name
        if run.stop_requested:
            raise RunInterrupted(f"{name} (a second signal)")
        run.stop_requested = name

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, old in previous.items():
            signal.signal(s, old)


def _resume_point(
    out: Path, scenario: dict[str, Any], writer: ResultsWriter
) -> tuple[tuple[LoopState, Any, dict], dict[str, Any]]:
    """Check that ``out`` holds an interrupted run of ``scenario`` and set the writer back to
    its checkpoint; returns the loop's resume arguments and the checkpoint's file info."""
    recorded = out / "scenario.toml"
    if not recorded.is_file():
        raise TowflightError(f"{out}: no scenario.toml, not the folder of a run to resume")
    previous = _without_neutral_keys(load_scenario_file(out))
    now = _without_neutral_keys(scenario)
    if tomli_w.dumps(previous) != tomli_w.dumps(now):
        key, then, value_now = _first_difference(previous, now)
        # a key left at its default differs when the default changed between versions
        hint = (
            f" (--set {key}={then!r})"
            if key and then is not None and not isinstance(then, dict)
            else ""
        )
        raise TowflightError(
            f"--resume: the scenario differs from the one {out} was run with "
            f"({key or 'the scenario'}: {then!r} then, {value_now!r} now); resume with the "
            f"scenario and --set options it was run with{hint}, or start a new run without "
            "--resume"
        )
    state, forces, solver_state, files = checkpoint_io.load(out)
    writer.start_resumed(files["levels"], files["csv_bytes"], files["columns"])
    return (state, forces, solver_state), files


#: keys that say where a run computes, not what: its results are the same bit for bit
#: whatever their value (tests/scenario/test_coupled_process.py), so a folder may be resumed
#: with another value, or from before the key existed
RESULT_NEUTRAL_KEYS = (("tow", "jsbsim_process"),)


def _without_neutral_keys(scenario: dict[str, Any]) -> dict[str, Any]:
    kept = {section: dict(keys) if isinstance(keys, dict) else keys
            for section, keys in scenario.items()}  # fmt: skip
    for section, key in RESULT_NEUTRAL_KEYS:
        if isinstance(kept.get(section), dict):
            kept[section].pop(key, None)
    return kept


def _first_difference(a: Any, b: Any, where: str = "") -> tuple[str, Any, Any]:
    """The dotted key of the first difference between two scenarios, its value in ``a`` and
    in ``b`` ("" for the whole scenario)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if a.get(key) != b.get(key):
                return _first_difference(a.get(key), b.get(key), f"{where}.{key}".lstrip("."))
    return where, a, b


def run_scenario(
    sim: Simulation,
    scenario: dict[str, Any],
    out_dir: Path | str,
    observers: Sequence[StepObserver] = (),
    quiet: bool = True,
    keep_records: bool = False,
    resume: bool = False,
    flush_seconds: float | None = None,
    background: bool | None = None,
) -> RunOutcome:
    """Simulate into ``out_dir``: timeseries.csv, cable/, scenario.toml, summary.json.

    The files are streamed while the run goes and complete whether it completes or fails
    part-way (flushed every ``flush_seconds`` of wall time, default
    ``results.writer.FLUSH_SECONDS``, and at the first level). ``keep_records`` also keeps
    every output level in the outcome (memory grows with the run: for short runs only).
    ``resume`` continues the folder's last checkpoint. ``background`` (default
    ``results.writer.BACKGROUND``): the flushes' file work on a thread of its own
    (results/background.py); a failure there fails the run, saying so.
    """
    out = Path(out_dir)
    if flush_seconds is None:
        flush_seconds = results_writer.FLUSH_SECONDS
    if background is None:
        background = results_writer.BACKGROUND
    writer = ResultsWriter(
        out, chunk_levels_for(len(sim.arc_length)), flush_seconds, background=background
    )
    wall_before = 0.0
    resume_args = None
    if resume:
        resume_args, files = _resume_point(out, scenario, writer)
        wall_before = float(files.get("wall_time_s", 0.0))
        writer.write_summary(summary(None, scenario["name"]))
        checkpointer = checkpoint_io.Checkpointer(out)
        checkpointer.resume_from(resume_args[0].step)
    else:
        writer.start_fresh(scenario, summary(None, scenario["name"]))
        checkpointer = checkpoint_io.Checkpointer(out)
    observers = [writer, *observers]
    if not quiet:
        from towflight.progress import Progress  # tqdm: only for a bar

        observers.append(Progress(sim.duration))
    started = _now()

    def on_output(run: Run) -> None:
        if not writer.flush_due:  # the writer has just been given the level
            return
        writer.flush()
        assert run.solver is not None
        # taken now, saved once the flush's files are written (on the writer's thread, if
        # it has one): copies, as the loop goes on meanwhile
        state = run.loop_state()
        solver_state = {k: np.array(v) for k, v in run.solver.save_state().items()}
        forces = list(run.tow_forces)
        levels, columns = writer.levels, writer.columns
        wall = wall_before + _now() - started

        def save(csv_bytes: int) -> None:
            files = {
                "levels": levels,
                "csv_bytes": csv_bytes,
                "columns": columns,
                "wall_time_s": wall,
            }
            checkpointer.save(state, forces, solver_state, files)

        writer.then(save)
        run.tow_forces.clear()

    run = Run(sim, observers, on_output=on_output, keep_records=keep_records)
    with stop_on_signals(run):
        outcome = run.run(resume_args)
        for observer in observers[1:]:
            close = getattr(observer, "close", None)
            if close is not None:
                close()
        summary_data = summary(outcome, scenario["name"], wall_before)
        saturations = autopilot_saturations(sim)
        if saturations is not None:
            summary_data["autopilot_saturation"] = [s.as_dict() for s in saturations]
        try:
            writer.finish(summary_data)
        except ResultsWriteError as exc:  # the writer's thread failed: say so, keep the rest
            writer.abandon()
            if outcome.status == "completed":
                outcome.status, outcome.message = "failed", str(exc)
            with contextlib.suppress(OSError):
                writer.write_summary(summary(outcome, scenario["name"], wall_before))
    if outcome.status == "completed":
        checkpointer.remove()
    return outcome


def autopilot_saturations(sim: Simulation) -> list[Any] | None:
    """The flown aircraft's autopilot saturations (``Saturation``), None without an autopilot."""
    return getattr(sim.tow_point, "saturations", None)


def _now() -> float:
    return time.perf_counter()
