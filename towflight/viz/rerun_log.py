"""Rerun recordings (.rrd) of a run: in bulk from a results directory, or live from the loop.

Both paths log the same entities through the same column builders (``_send_steps``: the 3-D
entities of rerun_scene.py and the scalar series of rerun_series.py), so a live recording and a
bulk one of the same run hold the same data. Nothing here spawns or connects to a viewer:
recordings go to a file sink only (open them with ``rerun FILE.rrd``). The entities are listed
in rerun_entities.py, the layout the recording opens on is rerun_blueprint.py's.
"""

from __future__ import annotations

import time
import uuid
from pathlib import Path

import numpy as np
import rerun as rr

from towflight.results import RunData, StepRecord, iter_run
from towflight.viz.frames import tension_range_for, tension_range_from_first
from towflight.viz.rerun_blueprint import build_blueprint
from towflight.viz.rerun_entities import APPLICATION_ID, TIMELINE, log_static_scene
from towflight.viz.rerun_scene import send_scene
from towflight.viz.rerun_series import Plot, log_series_styles, plots_for, send_series


class _Recording:
    """One open recording: its stream, its plots (from the first levels) and colour scale."""

    def __init__(
        self, rrd_path: Path, first: RunData, name: str, tension_range: tuple[float, float]
    ) -> None:
        """A stream writing to ``rrd_path`` only (never a viewer), with the blueprint and
        every static entity, for a run whose first levels are ``first``."""
        rrd_path = Path(rrd_path)
        rrd_path.parent.mkdir(parents=True, exist_ok=True)
        self.plots: list[Plot] = plots_for(first)
        self.tension_range = tension_range
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid4()))
        self.rec.save(rrd_path, default_blueprint=build_blueprint(self.plots))
        self.rec.send_recording_name(name)
        log_static_scene(self.rec, first.has_body_attitude, tension_range)
        log_series_styles(self.rec, self.plots)
        self._previous: tuple[np.ndarray, np.ndarray] | None = None

    def send(self, data: RunData) -> None:
        """Log the time levels of ``data`` as columns (trails join the previous call's)."""
        # whole nanoseconds, rounded: rerun truncates float seconds (4.1 s would land on
        # 4.099999999 s, not on the level the results files hold)
        nanoseconds = np.round(np.asarray(data.time, dtype=float) * 1e9).astype("timedelta64[ns]")
        times = [rr.TimeColumn(TIMELINE, duration=nanoseconds)]
        self._previous = send_scene(self.rec, data, times, self.tension_range, self._previous)
        send_series(self.rec, data, times, self.plots)

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()


def write_recording(
    results_dir: Path, rrd_path: Path, tension_range: tuple[float, float] | None = None
) -> None:
    """Log a finished run (a results directory) to ``rrd_path`` in bulk with ``send_columns``,
    one chunk of levels at a time (memory bounded by a chunk, whatever the run's length).

    ``tension_range`` fixes the cable colour scale (N); by default it spans the run's tensions.
    """
    results_dir = Path(results_dir)
    pieces = iter_run(results_dir)
    first = next(pieces, None)
    if first is None:
        raise ValueError(f"{results_dir}: no time level to record")
    if tension_range is None:
        low, high = np.inf, -np.inf
        for piece in iter_run(results_dir):  # a first pass, chunk by chunk
            finite = piece.cable_tension[np.isfinite(piece.cable_tension)]
            if finite.size:
                low, high = min(low, float(finite.min())), max(high, float(finite.max()))
        tension_range = tension_range_for(np.array([low, high]))
    recording = _Recording(rrd_path, first, first.scenario_name, tension_range)
    recording.send(first)
    for piece in pieces:
        recording.send(piece)
    recording.close()


def write_run_data(
    data: RunData, rrd_path: Path, tension_range: tuple[float, float] | None = None
) -> None:
    """Log a whole run already in memory to ``rrd_path`` (what ``write_recording`` does)."""
    scale = tension_range if tension_range is not None else tension_range_for(data.cable_tension)
    recording = _Recording(rrd_path, data, data.scenario_name, scale)
    recording.send(data)
    recording.close()


class LiveRecording:
    """Observer writing a recording while the simulation runs (``__call__`` once per level).

    Step records are kept and logged in columns every ``flush_every`` levels, every
    ``flush_seconds`` of wall time and at ``close()``: per step this costs a list append,
    plus a share of one flush (a few ms for hundreds of levels); a failed run, or a killed
    one, leaves the levels flushed so far in the file.

    The cable colour scale must be fixed before the first flush: pass ``tension_range`` (N), or
    it is taken from the first level (``tension_range_from_first``).
    """

    def __init__(
        self,
        rrd_path: Path,
        tension_range: tuple[float, float] | None = None,
        flush_every: int = 500,
        scenario_name: str = "towflight run",
        flush_seconds: float = 1.0,
    ) -> None:
        self.rrd_path = Path(rrd_path)
        self.tension_range = tension_range
        self.flush_every = max(1, int(flush_every))
        self.flush_seconds = float(flush_seconds)
        self._last_flush = time.perf_counter()
        self.scenario_name = scenario_name
        self._pending: list[StepRecord] = []
        self._recording: _Recording | None = None
        self.steps_logged = 0
        #: wall time spent inside __call__ and flushes, s (for the overhead report)
        self.time_spent_s = 0.0

    def __call__(self, record: StepRecord) -> None:
        """Keep one time level; log the kept ones when ``flush_every`` have gathered."""
        started = time.perf_counter()
        # Kept by reference: a StepRecord is never changed once made and the loop builds fresh
        # arrays for every level, so nothing here changes after the call.
        self._pending.append(record)
        if (
            len(self._pending) >= self.flush_every
            or started - self._last_flush >= self.flush_seconds
        ):
            self.flush()
        self.time_spent_s += time.perf_counter() - started

    def flush(self) -> None:
        """Log the kept time levels now."""
        if not self._pending:
            return
        data = RunData.from_records(self._pending, self.scenario_name)
        if self._recording is None:
            if self.tension_range is None:
                self.tension_range = tension_range_from_first(data.cable_tension[0])
            self._recording = _Recording(
                self.rrd_path, data, self.scenario_name, self.tension_range
            )
        self._recording.send(data)
        self.steps_logged += data.steps
        self._pending = []
        self._recording.rec.flush()  # on disk now: a kill keeps the recording up to here
        self._last_flush = time.perf_counter()

    def close(self) -> None:
        """Log what is left and close the file."""
        started = time.perf_counter()
        self.flush()
        if self._recording is not None:
            self._recording.close()
            self._recording = None
        self.time_spent_s += time.perf_counter() - started

    def __enter__(self) -> LiveRecording:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
