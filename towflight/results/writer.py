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
from operator import attrgetter
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from towflight.results.csv_rows import FIXED_COLUMNS, format_rows, row_columns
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
#: the per-level arrays of a chunk besides the per-node ones
CHUNK_COUNTS = ("time_s", "node_count")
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


def write_chunk(path: Path, blocks: list[dict[str, np.ndarray]]) -> None:
    """The levels of ``blocks`` one after the other as one .npz, NaN-padded to the widest:
    the bytes of ``write_npz(path, concatenate_levels(blocks))``, written block by block
    without joining the levels in memory first (a narrower block is padded alone)."""
    width = max(block["tension_N"].shape[1] for block in blocks)
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as archive:
        for name in blocks[0]:
            parts = []
            for block in blocks:
                part = np.ascontiguousarray(block[name])
                if part.ndim > 1 and part.shape[1] < width:
                    padded = np.full((part.shape[0], width, *part.shape[2:]), np.nan)
                    padded[:, : part.shape[1]] = part
                    part = padded
                parts.append(part)
            header = {
                "descr": np.lib.format.dtype_to_descr(parts[0].dtype),
                "fortran_order": False,
                "shape": (sum(part.shape[0] for part in parts), *parts[0].shape[1:]),
            }
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array_header_1_0(member, header)
                for part in parts:
                    member.write(part.data)
    os.replace(tmp, path)


#: the StepRecord field of each per-node array of cable/
RECORD_FIELDS = {
    "arc_length_m": "arc_length",
    "position_m": "position",
    "tension_N": "tension",
    "azimuth_rad": "azimuth",
    "depression_rad": "depression",
    "velocity_tnb_m_s": "velocity_tnb",
    "velocity_m_s": "velocity",
}


def stack_records(records: list[StepRecord]) -> dict[str, np.ndarray]:
    """Levels' arrays stacked, by their cable/ names, NaN-padded to the largest node count."""
    # map and attrgetter: the per-level work in C (a list comprehension costs twice as much)
    counts = list(map(len, map(attrgetter("arc_length"), records)))
    width = max(counts, default=0)
    out: dict[str, np.ndarray] = {
        "time_s": np.array(list(map(attrgetter("time"), records)), dtype=float),
        "node_count": np.array(counts, dtype=np.int64),
    }
    for name in CABLE_ARRAYS:
        values = list(map(attrgetter(RECORD_FIELDS[name]), records))
        if records and min(counts) == width:  # no padding: one call, not one per level
            out[name] = np.array(values, dtype=float)
            continue
        trailing = (3,) if name in VECTOR_ARRAYS else ()
        block = np.full((len(records), width, *trailing), np.nan)
        for k, value in enumerate(values):
            block[k, : value.shape[0]] = value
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
        self._header = b""  # the header line, until the first flush writes it
        self._rows: list[bytes] = []  # rows of stacked levels not yet in timeseries.csv
        self._unwritten: list[StepRecord] = []  # levels of the open chunk in no part yet
        self._blocks: list[dict[str, np.ndarray]] = []  # the open chunk's parts, as written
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
            # the kept levels as one block, as wide as they need (parts a kill left may
            # hold wider levels after the checkpoint)
            width = int(chunk["node_count"][:kept].max())
            block = {name: np.ascontiguousarray(chunk[name][:kept]) for name in CHUNK_COUNTS}
            for name in CABLE_ARRAYS:
                block[name] = np.ascontiguousarray(chunk[name][:kept, :width])
            self._blocks = [block]
            whole = chunk_path(self.out, index)
            if whole.is_file():  # closed by the failed run's end, or filled after the checkpoint
                # first: a kill in between keeps the whole file
                self._write_block(part_path(self.out, index, 0), block)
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
        # kept, not copied: a StepRecord and its arrays are never changed once made (the
        # loop makes fresh ones each level; simulate()'s kept records rely on it too)
        if self.columns is None:
            self.columns = row_columns(record)
            self._header = (",".join(self.columns) + "\n").encode()
        self._unwritten.append(record)
        self.levels += 1
        if self.levels % self.chunk_levels == 0:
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
        return (self.levels - self._written - len(self._unwritten)) // self.chunk_levels

    def _write_block(self, path: Path, block: dict[str, np.ndarray]) -> None:
        path.parent.mkdir(exist_ok=True)
        write_npz(path, block)

    def _stack_unwritten(self) -> dict[str, np.ndarray]:
        """The levels in no part yet, stacked (their rows of timeseries.csv made from them)."""
        assert self.columns is not None
        block = stack_records(self._unwritten)
        self._rows.append(format_rows(self._unwritten, self.columns[FIXED_COLUMNS:], block))
        return block

    def _write_part(self) -> None:
        """The open chunk's levels in no part yet, as one part file (kept in memory for the
        chunk's whole file)."""
        block = self._stack_unwritten()
        self._write_block(part_path(self.out, self._open_index(), self._written), block)
        self._blocks.append(block)
        self._written += len(self._unwritten)
        self._unwritten = []

    def _close_chunk(self) -> None:
        """Write the open chunk whole (once), remove its parts and let its levels go."""
        index = self._open_index()
        blocks = self._blocks
        if self._unwritten:
            blocks = [*blocks, self._stack_unwritten()]
        write_chunk(chunk_path(self.out, index), blocks)
        for path in part_paths(self.out):  # after the whole file: a kill keeps one or the other
            if part_position(path)[0] == index:
                path.unlink()
        self._unwritten, self._blocks, self._written = [], [], 0

    def flush(self) -> None:
        """Write the open chunk's new levels and append the pending rows (one write, whole
        rows)."""
        if self._unwritten:
            self._write_part()
        if self._rows or self._header:
            data = self._header + b"".join(self._rows)
            append_bytes(self.out / "timeseries.csv", data)
            self.csv_bytes += len(data)
            self._header, self._rows = b"", []
        self._last_flush = time.monotonic()

    def write_summary(self, summary: dict[str, Any]) -> None:
        atomic_write_bytes(
            self.out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode()
        )

    def finish(self, summary: dict[str, Any]) -> None:
        """Flush the rest and write the final summary.json (a header-only timeseries.csv if
        the run never reached its first level)."""
        if self.columns is None and self.levels == 0:
            self.columns = list(CONTRACT_COLUMNS)
            self._header = (",".join(CONTRACT_COLUMNS) + "\n").encode()
            (self.out / "timeseries.csv").unlink(missing_ok=True)
            self.csv_bytes = 0
        if self._unwritten or self._blocks:
            self._close_chunk()  # the last chunk, short: whole, like the others
        with contextlib.suppress(OSError):
            (self.out / CABLE_DIR / OPEN_DIR).rmdir()  # empty now
        self.flush()
        self.write_summary(summary)
