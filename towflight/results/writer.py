"""The results folder, written while the run goes (docs/results-format.md).

``ResultsWriter`` is the first observer of a run. It formats each output level's row of
``timeseries.csv`` and keeps the level's per-node arrays for the open chunk of ``cable/``;
every second of wall time, and whenever a chunk fills, it flushes: the levels of the open
chunk new since the last flush are written as one part, ``cable/open/chunk-K-S.npz`` (chunk K,
from its level S on), atomically (a temporary file, then ``os.replace``); the pending rows are
appended to ``timeseries.csv`` in one ``write``, and then the checkpoint (checkpoint.py) is
replaced atomically. A flush's cost is that of the levels it adds, not of the chunk so far.
When a chunk fills (or the run ends) its levels are written once as the whole chunk file
``cable/chunk-K.npz`` and its parts removed (the reader takes a whole file over parts). Memory
holds at most one chunk of levels, whatever the run's length.

Chunk k holds levels ``[k * chunk_levels, (k + 1) * chunk_levels)``: the layout depends on the
scenario only, never on the wall clock, so an interrupted and resumed run ends with the same
files, byte for byte, as an uninterrupted one (the chunk files are zip archives written with a
fixed timestamp).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from towflight.results.layout import (
    CABLE_ARRAYS,
    CABLE_DIR,
    CHECKPOINT_DIR,
    CONTRACT_COLUMNS,
    OPEN_DIR,
    RUN_FILES,
    VECTOR_ARRAYS,
    chunk_path,
    chunk_paths,
    part_path,
    part_paths,
    part_position,
)
from towflight.results.reader import read_chunk_levels
from towflight.results.records import StepRecord

#: wall time between flushes, s
FLUSH_SECONDS = 1.0
#: bytes of per-node data a chunk aims at (a few MB: one chunk in memory at a time)
CHUNK_BYTES = 4_000_000
#: per-node float64 values of one level: arc length, position (3), tension, azimuth,
#: depression, velocity_tnb (3), velocity (3)
VALUES_PER_NODE = 13


def chunk_levels_for(nodes: int) -> int:
    """Levels per chunk for a run starting with ``nodes`` nodes (a pure function of it)."""
    return int(max(4, min(4096, CHUNK_BYTES // (8 * VALUES_PER_NODE * max(nodes, 1)))))


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Replace ``path`` by ``data`` so that a reader (or a kill) sees the old or the new file."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as out:
        out.write(data)
    os.replace(tmp, path)


def append_bytes(path: Path, data: bytes) -> None:
    """Append ``data`` to ``path`` with unbuffered writes: what is on disk is always a prefix
    of what was asked (a kill can cut it, never interleave it)."""
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
    finally:
        os.close(fd)


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """An .npz (``numpy.load`` reads it) with a fixed timestamp, written atomically: the same
    arrays give the same bytes."""
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)
    os.replace(tmp, path)


def _exact(value: float) -> str:
    # repr of a Python float is the shortest string that reads back to the same double
    return repr(float(value))


def row_columns(record: StepRecord) -> list[str]:
    """The timeseries.csv header a run whose first level is ``record`` writes."""
    names = list(CONTRACT_COLUMNS)
    names += [f"aircraft_v{a}_m_s" for a in "xyz"] + [f"body_v{a}_m_s" for a in "xyz"]
    names += ["payout_speed_m_s", "solver_iterations"]
    for key in (*record.body_outputs, *record.aircraft_outputs, *record.air_outputs):
        if key not in names:
            names.append(key)
    return names


def format_row(record: StepRecord, extra: list[str]) -> str:
    """One line of timeseries.csv (docs/results-format.md), floats in their exact form."""
    # one numpy call and builtins only: this runs at every output level
    vectors = np.concatenate(
        (
            record.aircraft_position,
            record.body_position,
            record.aircraft_velocity,
            record.velocity[0],
        )
    ).tolist()
    ends = [record.time, record.tension[-1], record.tension[0], record.cable_length]
    values = [
        *map(repr, map(float, ends)),
        str(record.node_count),
        *map(repr, map(float, vectors)),
        repr(float(record.payout_speed)),
        str(int(record.iterations)),
    ]
    outputs = {**record.air_outputs, **record.aircraft_outputs, **record.body_outputs}
    for key in extra:
        values.append(_exact(outputs.get(key, np.nan)))
    return ",".join(values) + "\n"


def level_arrays(record: StepRecord) -> dict[str, np.ndarray]:
    """The per-node arrays of one level, by their cable/ names."""
    return {
        "arc_length_m": record.arc_length,
        "position_m": record.position,
        "tension_N": record.tension,
        "azimuth_rad": record.azimuth,
        "depression_rad": record.depression,
        "velocity_tnb_m_s": record.velocity_tnb,
        "velocity_m_s": record.velocity,
    }


def stack_levels(times: list[float], levels: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """A chunk's arrays: the levels stacked, NaN-padded to the chunk's largest node count."""
    counts = [int(level["tension_N"].shape[0]) for level in levels]
    width = max(counts, default=0)
    out: dict[str, np.ndarray] = {
        "time_s": np.array(times, dtype=float),
        "node_count": np.array(counts, dtype=np.int64),
    }
    for name in CABLE_ARRAYS:
        trailing = (3,) if name in VECTOR_ARRAYS else ()
        block = np.full((len(levels), width, *trailing), np.nan)
        if levels and min(counts) == width:  # no padding: one call, not one per level
            np.stack([level[name] for level in levels], out=block)
        else:
            for k, level in enumerate(levels):
                values = level[name]
                block[k, : values.shape[0]] = values
        out[name] = block
    return out


class ResultsWriter:
    """Streams a run's output levels into its results folder; see the module docstring.

    Attributes:
        out: the results folder.
        chunk_levels: levels per chunk file.
        levels: output levels written or pending (rows of timeseries.csv after a flush).
        csv_bytes: length of timeseries.csv after the last flush.
    """

    def __init__(self, out: Path, chunk_levels: int, flush_seconds: float = FLUSH_SECONDS):
        self.out = Path(out)
        self.chunk_levels = int(chunk_levels)
        self.flush_seconds = float(flush_seconds)
        self.columns: list[str] | None = None
        self.levels = 0
        self.csv_bytes = 0
        self._rows: list[str] = []
        self._times: list[float] = []  # of the open chunk
        self._chunk: list[dict[str, np.ndarray]] = []
        self._written = 0  # levels of the open chunk already on disk (in its parts)
        self._last_flush = time.monotonic()

    # --- starting -----------------------------------------------------------------------
    def start_fresh(self, scenario: dict[str, Any], summary: dict[str, Any]) -> None:
        """Clear what an earlier run left in the folder and write scenario.toml and a
        "running" summary.json."""
        self.out.mkdir(parents=True, exist_ok=True)
        for name in (*RUN_FILES, "cable.npz"):
            (self.out / name).unlink(missing_ok=True)
        for name in (CABLE_DIR, CHECKPOINT_DIR):
            shutil.rmtree(self.out / name, ignore_errors=True)
        (self.out / CABLE_DIR).mkdir()
        atomic_write_bytes(self.out / "scenario.toml", tomli_w.dumps(scenario).encode())
        self.write_summary(summary)

    def start_resumed(self, levels: int, csv_bytes: int, columns: list[str] | None) -> None:
        """Continue a folder whose last checkpoint had ``levels`` levels and ``csv_bytes``
        bytes of timeseries.csv: drop whatever was written after it, reload the open chunk."""
        csv = self.out / "timeseries.csv"
        with open(csv, "r+b") as handle:
            handle.truncate(csv_bytes)
        self.csv_bytes, self.levels, self.columns = csv_bytes, levels, columns
        index, kept = divmod(levels, self.chunk_levels)
        if kept:
            chunk = read_chunk_levels(self.out, index)
            assert chunk is not None and chunk["time_s"].size >= kept, "checkpoint past cable/"
            for k in range(kept):
                n = int(chunk["node_count"][k])
                self._times.append(float(chunk["time_s"][k]))
                self._chunk.append({name: chunk[name][k, :n] for name in CABLE_ARRAYS})
            whole = chunk_path(self.out, index)
            if whole.is_file():  # closed by the failed run's end, or filled after the checkpoint
                self._write_part(index, 0)  # first: a kill in between keeps the whole file
                whole.unlink()
            self._written = kept
        for path in chunk_paths(self.out):
            if int(path.stem.split("-")[1]) >= index:
                path.unlink()  # written after the checkpoint (or just turned into a part)
        for path in part_paths(self.out):
            number, start = part_position(path)
            if number != index or start >= kept:
                path.unlink()  # after the checkpoint, or left by a kill as its chunk closed

    # --- the observer -------------------------------------------------------------------
    def __call__(self, record: StepRecord) -> None:
        if self.columns is None:
            self.columns = row_columns(record)
            self._rows.append(",".join(self.columns) + "\n")
        self._rows.append(format_row(record, self.columns[len(CONTRACT_COLUMNS) + 8 :]))
        self._times.append(float(record.time))
        self._chunk.append(level_arrays(record))
        self.levels += 1
        if len(self._chunk) == self.chunk_levels:
            self._close_chunk()

    def due(self) -> bool:
        """Is a flush due (a second since the last, a chunk just filled, or the first level)?"""
        return (
            time.monotonic() - self._last_flush >= self.flush_seconds
            or self.levels % self.chunk_levels == 0
            or self.levels == 1  # the start at once: a kill in the first second keeps it
        )

    # --- flushing -----------------------------------------------------------------------
    def _open_index(self) -> int:
        return (self.levels - len(self._chunk)) // self.chunk_levels

    def _write_part(self, index: int, start: int) -> None:
        """The open chunk's levels from ``start`` on, as one part file."""
        path = part_path(self.out, index, start)
        path.parent.mkdir(exist_ok=True)
        write_npz(path, stack_levels(self._times[start:], self._chunk[start:]))

    def _close_chunk(self) -> None:
        """Write the open chunk whole (once), remove its parts and let its levels go."""
        index = self._open_index()
        write_npz(chunk_path(self.out, index), stack_levels(self._times, self._chunk))
        for path in part_paths(self.out):  # after the whole file: a kill keeps one or the other
            if part_position(path)[0] == index:
                path.unlink()
        self._times, self._chunk, self._written = [], [], 0

    def flush(self) -> None:
        """Write the open chunk's new levels and append the pending rows (one write, whole
        rows)."""
        if len(self._chunk) > self._written:
            self._write_part(self._open_index(), self._written)
            self._written = len(self._chunk)
        if self._rows:
            data = "".join(self._rows).encode()
            append_bytes(self.out / "timeseries.csv", data)
            self.csv_bytes += len(data)
            self._rows = []
        self._last_flush = time.monotonic()

    def write_summary(self, summary: dict[str, Any]) -> None:
        atomic_write_bytes(
            self.out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode()
        )

    def finish(self, summary: dict[str, Any]) -> None:
        """Flush the rest and write the final summary.json (a header-only timeseries.csv if
        the run never reached its first level)."""
        if self.columns is None and self.levels == 0:
            self._rows = [",".join(CONTRACT_COLUMNS) + "\n"]
            (self.out / "timeseries.csv").unlink(missing_ok=True)
            self.csv_bytes = 0
        if self._chunk:
            self._close_chunk()  # the last chunk, short: whole, like the others
        with contextlib.suppress(OSError):
            (self.out / CABLE_DIR / OPEN_DIR).rmdir()  # empty now
        self.flush()
        self.write_summary(summary)
