"""The one reader of a results folder (docs/results-format.md).

``load_timeseries`` (timeseries.csv as columns), ``load_cable`` (the per-node chunks of
cable/, concatenated; the open chunk from its parts in cable/open/), ``load_run`` (both, as a
``RunData``) and ``iter_run`` (the same one chunk at a time, in bounded memory). Each
reads a folder at any moment of a run, up to its last flush, and after a kill.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from towflight.errors import TowflightError
from towflight.results.layout import (
    CABLE_ARRAYS,
    CABLE_DIR,
    VECTOR_ARRAYS,
    chunk_format_of,
    part_paths,
    part_position,
    whole_chunk,
)
from towflight.results.records import ATTITUDE, RunData
from towflight.results.states import read_tables


def read_chunk(path: Path) -> dict[str, np.ndarray]:
    """One chunk file (or part): time_s, node_count and the per-node arrays of its levels,
    of either format (1: the arrays themselves in an .npz; 2: derived from the levels'
    states, results/states.py, the same values bit for bit)."""
    if chunk_format_of(Path(path)) == 2:
        return read_tables(path)
    with np.load(path, allow_pickle=False) as chunk:
        return {name: chunk[name] for name in chunk.files}


def concatenate_levels(chunks: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Chunks' (or parts') levels one after the other, NaN-padded to the largest node count."""
    width = max((c["tension_N"].shape[1] for c in chunks), default=0)
    out: dict[str, np.ndarray] = {
        "time_s": np.concatenate([c["time_s"] for c in chunks] or [np.zeros(0)]),
        "node_count": np.concatenate(
            [c["node_count"] for c in chunks] or [np.zeros(0, dtype=np.int64)]
        ),
    }
    levels = int(out["time_s"].size)
    for name in CABLE_ARRAYS:
        trailing = (3,) if name in VECTOR_ARRAYS else ()
        # one array filled in place: the levels copied once (a closing chunk's 4 MB)
        joined = np.full((levels, width, *trailing), np.nan)
        start = 0
        for c in chunks:
            block = c[name]
            joined[start : start + block.shape[0], : block.shape[1]] = block
            start += block.shape[0]
        out[name] = joined
    return out


def join_parts(parts: list[tuple[int, dict[str, np.ndarray]]]) -> dict[str, np.ndarray]:
    """The open chunk from its parts, ``(start level, part)`` in order of start. Parts may
    overlap (a resume after a kill keeps a part that runs past the checkpoint and writes the
    levels after it again, identical): each level is taken once, from the first part holding
    it; a gap ends the chunk."""
    pieces, covered = [], 0
    for start, part in parts:
        if start > covered:
            break
        if part["time_s"].size > covered - start:
            pieces.append({name: values[covered - start :] for name, values in part.items()})
            covered = start + part["time_s"].size
    return concatenate_levels(pieces)


def read_chunk_levels(results_dir: Path | str, index: int) -> dict[str, np.ndarray] | None:
    """Chunk ``index``: its file once whole, else its parts (the open chunk) joined; None if
    the run has not reached it."""
    whole = whole_chunk(results_dir, index)
    if whole is not None:
        return read_chunk(whole)
    try:
        parts = [
            (part_position(path)[1], read_chunk(path))
            for path in part_paths(results_dir)
            if part_position(path)[0] == index
        ]
    except FileNotFoundError:
        parts = []  # the writer closed the chunk meanwhile: its whole file is there now
    if not parts:
        whole = whole_chunk(results_dir, index)
        return read_chunk(whole) if whole is not None else None
    return join_parts(parts)


def iter_chunks(results_dir: Path | str) -> Iterator[dict[str, np.ndarray]]:
    """The chunks of cable/ in time order, the open one last (one in memory at a time)."""
    index = 0
    while (chunk := read_chunk_levels(results_dir, index)) is not None:
        yield chunk
        index += 1


def load_cable(results_dir: Path | str, max_levels: int | None = None) -> dict[str, np.ndarray]:
    """The per-node arrays of a results folder (cable/ chunks, concatenated), NaN-padded to
    the largest node count: shapes (S,), (S, N) or (S, N, 3), S levels. Readable at any
    moment of a run (up to its last flush) and after a kill.

    ``max_levels`` keeps the first levels only (to match a timeseries.csv read earlier).
    """
    chunks = list(iter_chunks(results_dir))
    if not chunks and not (Path(results_dir) / CABLE_DIR).is_dir():
        raise FileNotFoundError(f"{results_dir}: no {CABLE_DIR}/ folder of per-node chunks")
    out = concatenate_levels(chunks)
    if max_levels is not None:
        out = {name: value[:max_levels] for name, value in out.items()}
    return out


def load_timeseries(path: Path | str) -> dict[str, np.ndarray]:
    """timeseries.csv (of a results folder, or the file itself) as a dict of columns.

    ``pandas.read_csv`` reads the file just as well. A last line without its newline (a run
    killed inside the write of a flush) is left out.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "timeseries.csv"
    with open(path, encoding="utf-8") as handle:
        text = handle.read()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise ValueError(f"{path}: empty, no header line")
    names = [name.strip() for name in lines[0].split(",")]
    if len(set(names)) != len(names) or not all(names):
        raise ValueError(f"{path}: the header line {lines[0][:80]!r} is not a list of names")
    rows = [line.split(",") for line in lines[1:] if line.strip()]
    for k, row in enumerate(rows):
        if len(row) != len(names):
            raise ValueError(f"{path}: line {k + 2} has {len(row)} values for {len(names)} columns")
    try:
        table = np.array(rows, dtype=float).reshape(len(rows), len(names))
    except ValueError as exc:
        raise ValueError(f"{path}: a value is not a number ({exc})") from None
    return {name: table[:, j] for j, name in enumerate(names)}


def load_summary(results_dir: Path | str) -> dict[str, Any]:
    """summary.json: status, message, wall time, steps, solver statistics."""
    path = Path(results_dir) / "summary.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise TowflightError(f"{path}: unreadable ({exc})") from None


def load_scenario_file(results_dir: Path | str) -> dict[str, Any]:
    """scenario.toml: the scenario as run, every default filled in."""
    path = Path(results_dir) / "scenario.toml"
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise TowflightError(f"{path}: unreadable ({exc})") from None


def scenario_name_of(results_dir: Path) -> str:
    """The scenario's name from summary.json or scenario.toml, else the directory's name."""
    for load, key in ((load_summary, "scenario"), (load_scenario_file, "name")):
        try:
            name = load(results_dir).get(key)
        except TowflightError:
            continue
        if name:
            return str(name)
    return results_dir.resolve().name


def load_run(results_dir: Path) -> RunData:
    """Read a results directory (timeseries.csv and the cable/ chunks) into a RunData.

    At any moment of a run, or after a kill: the levels both files hold so far.
    """
    results_dir = Path(results_dir)
    columns = load_timeseries(results_dir / "timeseries.csv")
    cable = load_cable(results_dir)
    return _run_data(results_dir, columns, cable)


def iter_run(results_dir: Path) -> Iterator[RunData]:
    """The run of a results directory one chunk of levels at a time (bounded memory)."""
    results_dir = Path(results_dir)
    columns = load_timeseries(results_dir / "timeseries.csv")
    rows = columns["time_s"].size
    start = 0
    for chunk in iter_chunks(results_dir):
        stop = min(start + chunk["time_s"].size, rows)
        if stop <= start:
            return
        piece = {name: values[start:stop] for name, values in columns.items()}
        cut = {name: values[: stop - start] for name, values in chunk.items()}
        yield _run_data(results_dir, piece, cut)
        start = stop


def _run_data(
    results_dir: Path, columns: dict[str, np.ndarray], cable: dict[str, np.ndarray]
) -> RunData:
    """The columns of timeseries.csv and the per-node arrays of cable/ as a RunData (the
    levels both hold)."""
    levels = min(columns["time_s"].size, cable["time_s"].size)
    columns = {name: values[:levels] for name, values in columns.items()}
    cable_position = np.asarray(cable["position_m"][:levels], dtype=float)
    cable_tension = np.asarray(cable["tension_N"][:levels], dtype=float)
    node_count = np.asarray(cable["node_count"][:levels]).astype(int)

    def vector(template: str) -> np.ndarray | None:
        names = [template.format(axis) for axis in ("x", "y", "z")]
        if all(n in columns for n in names):
            return np.stack([columns[n] for n in names], axis=-1)
        return None

    def angles(prefix: str) -> np.ndarray | None:
        names = [f"{prefix}_{name}" for name in ATTITUDE]
        if all(n in columns for n in names):
            return np.stack([columns[n] for n in names], axis=-1)
        return None

    aircraft_position = vector("aircraft_{}_m")
    body_position = vector("body_{}_m")
    if aircraft_position is None or body_position is None:
        raise ValueError(f"{results_dir / 'timeseries.csv'} lacks the position columns")
    known = {"time_s", "tension_aircraft_end_N", "tension_body_end_N", "cable_length_m"}
    return RunData(
        time=columns["time_s"],
        node_count=node_count,
        cable_position=cable_position,
        cable_tension=cable_tension,
        tension_aircraft_end=columns["tension_aircraft_end_N"],
        tension_body_end=columns["tension_body_end_N"],
        cable_length=columns["cable_length_m"],
        aircraft_position=aircraft_position,
        body_position=body_position,
        aircraft_velocity=vector("aircraft_v{}_m_s"),
        body_attitude=angles("body"),
        aircraft_attitude=angles("aircraft"),
        aircraft_airspeed=columns.get("aircraft_airspeed_m_s"),
        aircraft_throttle=columns.get("aircraft_throttle"),
        scenario_name=scenario_name_of(results_dir),
        extra={k: v for k, v in columns.items() if k not in known},
    )
