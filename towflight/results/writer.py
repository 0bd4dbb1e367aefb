"""The results folder, written while the run goes (docs/results-format.md).

``ResultsWriter`` is the first observer of a run. It keeps each output level's record;
at the first level and then every second of wall time it flushes: the levels new since the
last flush are written as one part of the open chunk, ``cable/open/chunk-K-S.bin`` (chunk
K, from its level S on; format 2, results/states.py: the levels' node states joined, one
copy), atomically (a temporary file, then ``os.replace``), their rows of
``timeseries.csv`` formatted at once (the body end's values by one compiled call over the
levels) and appended in one ``write``; then the checkpoint (checkpoint.py) is replaced
atomically. A flush's cost is that of the levels it adds, not of the chunk so far. When a
chunk fills (or the run ends) its levels are written once as the whole chunk file
``cable/chunk-K.bin`` and its parts removed (the reader takes a whole file over parts); its
rows go with the next flush. Memory holds at most one chunk of levels, whatever the run's
length. Records made with their node tables (not the loop's), and a chunk of format 1 left
open by an older towflight and resumed, are written as before: the tables split into the
open chunk's arrays and written as .npz files.

Chunk k holds levels ``[k * chunk_levels, (k + 1) * chunk_levels)``: the layout depends on the
scenario only, never on the wall clock, so an interrupted and resumed run ends with the same
files, byte for byte, as an uninterrupted one (a chunk file's bytes are a function of its
levels: the .npz files are zip archives written with a fixed timestamp).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import time
import zipfile
from collections.abc import Callable
from functools import partial
from operator import attrgetter
from pathlib import Path
from typing import Any

import numpy as np
import numpy.lib.format as npy
import tomli_w

from towflight.results.background import FileWorker, ResultsWriteError
from towflight.results.csv_rows import FIXED_COLUMNS, format_rows, row_columns
from towflight.results.deferred import Levels
from towflight.results.layout import (
    CABLE_ARRAYS,
    CABLE_DIR,
    CHECKPOINT_DIR,
    CONTRACT_COLUMNS,
    OPEN_DIR,
    RUN_FILES,
    VECTOR_ARRAYS,
    chunk_format_of,
    chunk_path,
    chunk_paths,
    part_path,
    part_paths,
    part_position,
    whole_chunk,
)
from towflight.results.reader import read_chunk_levels
from towflight.results.records import NODE_COLUMNS, VALUES_PER_NODE, StepRecord
from towflight.results.states import StatesBlock, read_states, write_states
from towflight.results.states import join_parts as join_state_parts

#: wall time between flushes, s
FLUSH_SECONDS = 1.0
#: the flushes' file work on a thread of its own by default (runner.run_scenario)
BACKGROUND = False
#: bytes of per-node data a chunk aims at (a few MB: one chunk in memory at a time)
CHUNK_BYTES = 4_000_000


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
    """An .npz (``numpy.load`` reads it) with a fixed timestamp, written atomically by
    ``zipfile``: the same arrays give the same bytes. Each member is the .npy format 1.0
    header and the array's bytes, handed to the archive as they lie in memory (what
    ``numpy.lib.format.write_array`` writes for these arrays, without its copy)."""
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            # contiguous first: a view of the chunk's tables gives the same bytes
            value = np.ascontiguousarray(value)
            with archive.open(info, "w", force_zip64=True) as member:
                npy.write_array_header_1_0(member, npy.header_data_from_array_1_0(value))
                member.write(value.reshape(-1).view(np.uint8))
    os.replace(tmp, path)


#: the node-table columns (records.NODE_COLUMNS) of each per-node array of cable/
TABLE_COLUMNS = {
    "arc_length_m": NODE_COLUMNS["arc_length"],
    "position_m": NODE_COLUMNS["position"],
    "tension_N": NODE_COLUMNS["tension"],
    "azimuth_rad": NODE_COLUMNS["azimuth"],
    "depression_rad": NODE_COLUMNS["depression"],
    "velocity_tnb_m_s": NODE_COLUMNS["velocity_tnb"],
    "velocity_m_s": NODE_COLUMNS["velocity"],
}


def stack_records(records: list[StepRecord]) -> dict[str, np.ndarray]:
    """Levels' arrays stacked, by their cable/ names, NaN-padded to the largest node count."""
    counts = np.array([r.node_count for r in records], dtype=np.int64)
    tables = np.full((len(records), int(counts.max(initial=0)), VALUES_PER_NODE), np.nan)
    for k, r in enumerate(records):
        tables[k, : r.node_count] = r.nodes
    arrays = {"time_s": np.array([r.time for r in records], dtype=float), "node_count": counts}
    for name, columns in TABLE_COLUMNS.items():
        arrays[name] = tables[:, :, columns]
    return arrays


class ResultsWriter:
    """Streams a run's output levels into its results folder; see the module docstring.

    Attributes:
        out: the results folder.
        chunk_levels: levels per chunk file.
        levels: output levels written or pending (rows of timeseries.csv after a flush).
        csv_bytes: length of timeseries.csv after the last flush.
    """

    def __init__(
        self,
        out: Path,
        chunk_levels: int,
        flush_seconds: float = FLUSH_SECONDS,
        background: bool = False,
    ):
        """``background``: the file work of the flushes on a thread of its own
        (results/background.py), in the same order; else in the loop's thread."""
        self.out = Path(out)
        self.chunk_levels = int(chunk_levels)
        self.flush_seconds = float(flush_seconds)
        self.columns: list[str] | None = None
        self.levels = 0
        self.csv_bytes = 0
        self._header = b""  # the header line, until the first flush writes it
        self._rows: list[bytes] = []  # rows of levels in a part or chunk, not yet in the csv
        self._unwritten: list[StepRecord] = []  # levels of the open chunk in no part yet
        # their states and tow point values (``Levels.pull``), taken as each came (its
        # objects in the caches then: at the flush, a chunk of levels later, each read
        # missed them); None once a record is not the loop's
        self._pulled: tuple[list[tuple], list[tuple]] | None = ([], [])
        # the open chunk's levels as cable/'s arrays, (chunk levels, width[, 3]) each: a
        # level's node table is split into them once, at the flush that writes it (NaN past
        # its node count); its parts and its whole file are written from them, without a copy
        # while the levels are as wide as they (widened when a level has more nodes)
        self._width = 0
        self._arrays: dict[str, np.ndarray] = {}
        self._scratch = np.empty(0)  # the node tables of a flush, stacked
        self._time = np.empty(self.chunk_levels)
        self._counts = np.zeros(self.chunk_levels, dtype=np.int64)
        self._filled = 0  # levels of the open chunk in its arrays (or its blocks)
        self._written = 0  # of them, on disk (in its parts)
        # the open chunk's format: 2 (the node states, results/states.py) for the loop's
        # records, 1 (the node tables) for records made with their tables and for a chunk a
        # folder of format 1 left open (resumed); None until its first levels
        self._format: int | None = None
        self._blocks: list[StatesBlock] = []  # the open chunk's levels in format 2
        self._last_flush = time.monotonic()
        self._worker = FileWorker() if background else None
        #: a flush is due (``due``), as of the last level given
        self.flush_due = False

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
            whole = whole_chunk(self.out, index)
            parts = [p for p in part_paths(self.out) if part_position(p)[0] == index]
            found = whole or (parts[0] if parts else None)
            assert found is not None, "checkpoint past cable/"
            if chunk_format_of(found) == 2:
                self._resume_states(index, kept, whole, parts)
            else:
                self._resume_tables(index, kept, whole)
            self._written = kept
        for path in chunk_paths(self.out):
            if int(path.stem.split("-")[1]) >= index:
                path.unlink()  # written after the checkpoint (or just turned into a part)
        for path in part_paths(self.out):
            number, start = part_position(path)
            if number != index or start >= kept:
                path.unlink()  # after the checkpoint, or left by a kill as its chunk closed

    def _resume_states(self, index: int, kept: int, whole: Path | None, parts: list[Path]) -> None:
        """The open chunk's first ``kept`` levels back as a block of format 2."""
        if whole is not None:
            block = read_states(whole)
        else:
            block = join_state_parts([(part_position(p)[1], read_states(p)) for p in parts])
        assert block is not None and block.levels >= kept, "checkpoint past cable/"
        block = block.levels_between(0, kept)
        if whole is not None:  # closed by the failed run's end, or filled after the checkpoint
            # first: a kill in between keeps the whole file
            path = part_path(self.out, index, 0, 2)
            path.parent.mkdir(exist_ok=True)
            write_states(path, [block])
            whole.unlink()
        self._blocks, self._filled, self._format = [block], kept, 2

    def _resume_tables(self, index: int, kept: int, whole: Path | None) -> None:
        """The open chunk's first ``kept`` levels back into its arrays (format 1: a folder
        written before round 7, or of records made with their tables)."""
        chunk = read_chunk_levels(self.out, index)
        assert chunk is not None and chunk["time_s"].size >= kept, "checkpoint past cable/"
        # the kept levels, as wide as they need (parts a kill left may hold wider levels
        # after the checkpoint)
        width = int(chunk["node_count"][:kept].max())
        self._widen(width)
        for name in CABLE_ARRAYS:
            self._arrays[name][:kept, :width] = chunk[name][:kept, :width]
        self._time[:kept] = chunk["time_s"][:kept]
        self._counts[:kept] = chunk["node_count"][:kept]
        self._filled, self._format = kept, 1
        if whole is not None:  # closed by the failed run's end, or filled after the checkpoint
            # first: a kill in between keeps the whole file
            self._write_block(part_path(self.out, index, 0), self._block(0, kept))
            whole.unlink()

    # --- the observer -------------------------------------------------------------------
    def __call__(self, record: StepRecord) -> None:
        # kept, not copied: a StepRecord and its arrays are never changed once made (the
        # loop makes fresh ones each level); nothing else a level: in a run each level's
        # numpy call is paid cold, between two solves, so the levels are gathered at the
        # flush, many in one call
        if self.columns is None:
            self.columns = row_columns(record)
            self._header = (",".join(self.columns) + "\n").encode()
        self._unwritten.append(record)
        if self._pulled is not None:
            try:
                state, tow = Levels.pull(record)
            except AttributeError:  # a record made with its tables
                self._pulled = None
            else:
                self._pulled[0].append(state)
                self._pulled[1].append(tow)
        self.levels += 1
        if self.levels % self.chunk_levels == 0:
            self._hand_over(close=True)
        # what ``due`` says, for the runner's hook at the same level (no call a level)
        self.flush_due = (
            self.levels == 1 or time.monotonic() - self._last_flush >= self.flush_seconds
        )

    # --- handing the levels over: the rest runs in order, here or on the worker's thread --
    def _submit(self, job: Callable[[], None]) -> None:
        if self._worker is None:
            job()
        else:
            self._worker.submit(job)

    def _hand_over(self, close: bool) -> None:
        """The levels in no part yet to be written: as a part of the open chunk, or with
        ``close`` the chunk whole (its parts then removed)."""
        records, first = self._unwritten, self.levels - len(self._unwritten)
        self._submit(partial(self._write_levels, records, first, close, self._pulled))
        self._unwritten, self._pulled = [], ([], [])

    def _write_levels(
        self,
        records: list[StepRecord],
        first: int,
        close: bool,
        pulled: tuple[list[tuple], list[tuple]] | None = None,
    ) -> None:
        """(The writing side.) ``records``, levels ``first``..., into the open chunk's arrays
        (format 1) or blocks (format 2) and their rows; then the part, or the whole chunk.
        ``pulled``: their ``Levels.pull``s (None: not all the loop's records)."""
        index, start = divmod(first, self.chunk_levels)
        block = None
        if records:
            assert start == self._filled, "levels handed over out of order"
            assert self.columns is not None
            levels = None
            if pulled is not None:
                try:
                    levels = Levels(records, pulled)  # type: ignore[arg-type]
                except TypeError:  # the levels of more than one run
                    levels = None
            if self._format is None:
                self._format = 1 if levels is None else 2
            if self._format == 2:
                assert levels is not None, "records of both kinds in one chunk"
                block, rows = self._gather_states(levels, records)
                self._blocks.append(block)
                self._filled += block.levels
            else:
                rows = self._gather(records, levels)
                block = self._block(self._written, self._filled)
                rows = {**block, **rows}
            self._rows.append(format_rows(records, self.columns[FIXED_COLUMNS:], rows))
        if close:
            if self._format == 2:
                write_states(chunk_path(self.out, index, 2), self._blocks)
            else:
                write_npz(chunk_path(self.out, index), self._block(0, self._filled))
            for path in part_paths(self.out):  # after the whole file: a kill keeps one or other
                if part_position(path)[0] == index:
                    path.unlink()
            self._filled = self._written = 0
            self._format, self._blocks = None, []
        elif block is not None:
            path = part_path(self.out, index, self._written, self._format or 1)
            path.parent.mkdir(exist_ok=True)
            if self._format == 2:
                write_states(path, [block])
            else:
                write_npz(path, block)
            self._written = self._filled

    def _gather_states(
        self, levels: Levels, records: list[StepRecord]
    ) -> tuple[StatesBlock, dict[str, np.ndarray]]:
        """The levels as a block of format 2 (their states joined: one copy) and their rows'
        values: the body end's position and velocity from one compiled call over the levels
        (``CableTables.ends``, the node tables' row 0 bit for bit), the rest from the
        states and the records' pass (``Levels.row_values``)."""
        context = levels.context
        tables = context.tables
        n_body = context.n_body
        unknowns = levels.unknowns if n_body == 0 else [x[n_body:] for x in levels.unknowns]
        flat = tables.join(levels.arc_lengths, unknowns, 0, levels.strains,
                           levels.aircraft_positions)  # fmt: skip
        ends = tables.ends(flat)
        rows = levels.row_values(flat.arc_lengths[flat.offsets[1:] - 1])
        block = StatesBlock(
            rows["time_s"],
            flat.counts,
            flat.aircraft_positions,
            flat.damped,
            flat.arc_lengths,
            flat.unknowns,
            flat.strains,
            tables.compliance,
        )
        tension = flat.unknowns[::6]
        rows["node_count"] = flat.counts
        rows["tension_body_end_N"] = tension[flat.offsets[:-1]]
        rows["tension_aircraft_end_N"] = tension[flat.offsets[1:] - 1]
        rows["body_velocity_m_s"] = ends[:, 3:]
        if context.body_at_end:  # a point body: its centre is the end node
            rows["body_position_m"] = ends[:, :3]
        else:
            rows["body_position_m"] = np.array(
                [r.body_position_at(e) for r, e in zip(records, ends[:, :3], strict=True)]
            )
        return block, rows

    def _append_rows(self, header: bytes) -> None:
        """(The writing side.) The pending rows appended to timeseries.csv (one write, whole
        rows), after the header if it is not there yet."""
        if self._rows or header:
            data = header + b"".join(self._rows)
            append_bytes(self.out / "timeseries.csv", data)
            self.csv_bytes += len(data)
            self._rows = []

    def then(self, action: Callable[[int], None]) -> None:
        """``action(csv_bytes)`` once everything handed over so far is written (the
        checkpoint of a flush: csv_bytes, timeseries.csv's length then)."""
        self._submit(lambda: action(self.csv_bytes))

    def _gather(self, records: list[StepRecord], levels: Levels | None) -> dict[str, np.ndarray]:
        """Put the node tables of ``records`` into the open chunk's arrays, with their times
        and node counts: derived all at once from the levels' states when the records are the
        loop's (deferred.py: one pass over the records, one compiled call), else the records'
        tables joined by one ``np.concatenate`` and split (one copy an array). Returns the
        rows' other values when derived with them (``Levels.row_values``), else {}."""
        start, stop = self._filled, self._filled + len(records)
        if levels is None:
            counts = np.fromiter(map(attrgetter("node_count"), records), np.int64, stop - start)
        else:
            counts = levels.counts
        width = int(counts.max())
        if width > self._width:
            self._widen(width)
        rows: dict[str, np.ndarray] = {}
        if levels is not None:
            levels.tables_into(tuple(self._arrays[name] for name in CABLE_ARRAYS), start)
            rows = levels.row_values()
            self._time[start:stop] = rows["time_s"]
            ends = self._arrays["position_m"][start:stop, 0]
            if levels.context.body_at_end:  # a point body: its centre is the end node
                rows["body_position_m"] = ends
            else:
                rows["body_position_m"] = np.array(
                    [r.body_position_at(e) for r, e in zip(records, ends, strict=True)]
                )
        else:
            self._split_tables(records, start, counts)
            self._time[start:stop] = np.fromiter(
                map(attrgetter("time"), records), float, stop - start
            )
        self._counts[start:stop] = counts
        self._filled = stop
        return rows

    def _split_tables(self, records: list[StepRecord], start: int, counts: np.ndarray) -> None:
        """The records' own node tables split into the open chunk's arrays from ``start``."""
        stop, width = start + len(records), int(counts.max())
        nodes = list(map(attrgetter("nodes"), records))
        arrays = self._arrays
        if int(counts.min()) == width:
            # stacked in the scratch buffer (a fresh array's first touch of its pages costs), by
            # concatenate: no Python a level (np.stack makes a view of each)
            rows = self._scratch[: (stop - start) * width * VALUES_PER_NODE]
            np.concatenate(nodes, out=rows.reshape(-1, VALUES_PER_NODE))
            tables = rows.reshape(stop - start, width, VALUES_PER_NODE)
            for name, columns in TABLE_COLUMNS.items():
                arrays[name][start:stop, :width] = tables[:, :, columns]
                if width < self._width:
                    arrays[name][start:stop, width:] = np.nan
        else:  # a payout or a reel-in between two flushes: NaN past each level's nodes
            for level, table in enumerate(nodes, start):
                count = table.shape[0]
                for name, columns in TABLE_COLUMNS.items():
                    arrays[name][level, :count] = table[:, columns]
                    arrays[name][level, count:] = np.nan

    def _widen(self, width: int) -> None:
        """The open chunk's arrays widened to ``width`` nodes (NaN-padded)."""
        for name in CABLE_ARRAYS:
            trailing = (3,) if name in VECTOR_ARRAYS else ()
            wider = np.full((self.chunk_levels, width, *trailing), np.nan)
            if name in self._arrays:
                wider[: self._filled, : self._width] = self._arrays[name][: self._filled]
            self._arrays[name] = wider
        self._width = width
        self._scratch = np.empty(self.chunk_levels * width * VALUES_PER_NODE)

    def due(self) -> bool:
        """Is a flush due (a second since the last, or the first level)? A chunk that fills
        is written whole at once (``__call__``); its rows and the checkpoint go with the
        next flush, within the second (a flush and a checkpoint cost ~1.5 ms: at every
        chunk they were a third of the flushes of a run at 81 nodes). ``flush_due`` holds
        the answer as of the last level."""
        return self.levels == 1 or time.monotonic() - self._last_flush >= self.flush_seconds

    # --- flushing -----------------------------------------------------------------------
    def _block(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """The open chunk's levels [start, stop) as cable/'s arrays, as wide as their
        largest node count (views of the chunk's arrays, contiguous when as wide)."""
        counts = self._counts[start:stop]
        width = int(counts.max())
        block = {"time_s": self._time[start:stop], "node_count": counts}
        for name in CABLE_ARRAYS:
            block[name] = self._arrays[name][start:stop, :width]
        return block

    def _write_block(self, path: Path, block: dict[str, np.ndarray]) -> None:
        path.parent.mkdir(exist_ok=True)
        write_npz(path, block)

    def flush(self) -> None:
        """Write the open chunk's new levels and append the pending rows (one write, whole
        rows)."""
        if self._unwritten:
            self._hand_over(close=False)
        header, self._header = self._header, b""
        self._submit(partial(self._append_rows, header))
        self._last_flush = time.monotonic()
        self.flush_due = False

    def write_summary(self, summary: dict[str, Any]) -> None:
        atomic_write_bytes(
            self.out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode()
        )

    def finish(self, summary: dict[str, Any]) -> None:
        """Flush the rest and write the final summary.json (a header-only timeseries.csv if
        the run never reached its first level); with a worker, wait for it and stop it.
        Raises ``ResultsWriteError`` if a write on the worker's thread failed (then nothing
        more is written: ``abandon``)."""
        if self._worker is not None:
            self._worker.check()
        if self.columns is None and self.levels == 0:
            self.columns = list(CONTRACT_COLUMNS)
            self._header = (",".join(CONTRACT_COLUMNS) + "\n").encode()
            (self.out / "timeseries.csv").unlink(missing_ok=True)
            self.csv_bytes = 0
        if self.levels % self.chunk_levels:
            self._hand_over(close=True)  # the last chunk, short: whole, like the others
        self.flush()
        self._submit(self._end)
        self._submit(partial(self.write_summary, summary))
        self.close()

    def _end(self) -> None:
        with contextlib.suppress(OSError):
            (self.out / CABLE_DIR / OPEN_DIR).rmdir()  # empty now

    def close(self) -> None:
        """Wait for the writing thread, if any, and stop it (raises its failure)."""
        if self._worker is not None:
            self._worker.close()

    def abandon(self) -> None:
        """Stop the writing thread after a failure, without raising it again."""
        with contextlib.suppress(ResultsWriteError):
            self.close()
