"""cable/'s chunk files of format 2: the levels' node states as the solver has them.

A level's node table (s, positions, T, theta, phi, u_t, u_n, u_b, velocities: 13 values a
node) follows from the mesh, the node states (T, theta, phi, u_t, u_n, u_b), the strain of
a damped cable (eT otherwise: ``compliance`` times T) and the tow point, by the compiled
``shape_kernels.node_tables`` (cable/node_tables.py). A chunk file of format 2 holds those
(7 values a node, 8 when damped, and 4 a level) and the reader derives the tables from them
with the same kernel, so ``load_cable`` gives the values of format 1 (the tables
themselves, in an .npz) bit for bit, and the writer neither derives the tables nor pays
the zip's CRC-32 for them (docs/results-format.md, docs/performance.md's round 7).

The file: one line of JSON, ``{"format": 2, "arrays": {name: [dtype, shape, offset]}}``,
padded with spaces to a multiple of 8 bytes (offsets from the end of that line, each a
multiple of 8, little-endian, C order), then the arrays' bytes:

- ``time_s`` (L,), ``node_count`` (L,) int64, ``aircraft_position_m`` (L, 3), ``damped``
  (L,) bool: the levels whose strain is stored (a damped cable);
- ``arc_length_m`` (n,), ``states`` (n, 6) (T, theta, phi, u_t, u_n, u_b a node) and
  ``strain`` (n, or 0 when no level is damped): the levels' nodes one after the other,
  n = sum(node_count), no padding;
- ``compliance`` (): the cable's 1/EA, for eT.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from towflight.cable.node_tables import FlatLevels, flat_tables
from towflight.errors import TowflightError
from towflight.results.layout import CABLE_ARRAYS, VECTOR_ARRAYS

#: the format this module writes and reads (1: the node tables in an .npz, results/writer.py)
FORMAT = 2
#: the arrays of a block, in the order the file holds them
PER_LEVEL = ("time_s", "node_count", "aircraft_position_m", "damped")
PER_NODE = ("arc_length_m", "states", "strain")
#: buffers a ``writev`` takes at most (POSIX's IOV_MAX on Linux)
_IOV_MAX = 1024


class StatesBlock:
    """Consecutive levels of one run as format 2 stores them (see the module docstring);
    ``strain`` is empty when no level of the block is damped."""

    __slots__ = (
        "aircraft_position_m",
        "arc_length_m",
        "compliance",
        "damped",
        "node_count",
        "offsets",
        "states",
        "strain",
        "time_s",
    )

    def __init__(  # noqa: PLR0913
        self,
        time_s: np.ndarray,
        node_count: np.ndarray,
        aircraft_position_m: np.ndarray,
        damped: np.ndarray,
        arc_length_m: np.ndarray,
        states: np.ndarray,
        strain: np.ndarray,
        compliance: float,
    ) -> None:
        self.time_s = np.asarray(time_s, dtype=float)
        self.node_count = np.asarray(node_count, dtype=np.int64)
        self.aircraft_position_m = np.asarray(aircraft_position_m, dtype=float).reshape(-1, 3)
        self.damped = np.asarray(damped, dtype=np.bool_)
        self.arc_length_m = np.asarray(arc_length_m, dtype=float)
        self.states = np.asarray(states, dtype=float).reshape(-1, 6)
        self.strain = np.asarray(strain, dtype=float)
        self.compliance = float(compliance)
        self.offsets = np.zeros(self.node_count.size + 1, dtype=np.int64)
        np.cumsum(self.node_count, out=self.offsets[1:])

    @property
    def levels(self) -> int:
        return int(self.time_s.size)

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            **{name: getattr(self, name) for name in (*PER_LEVEL, *PER_NODE)},
            "compliance": np.array(self.compliance),
        }

    def levels_between(self, start: int, stop: int) -> StatesBlock:
        """Its levels [start, stop) (views)."""
        first, last = int(self.offsets[start]), int(self.offsets[stop])
        return StatesBlock(
            self.time_s[start:stop],
            self.node_count[start:stop],
            self.aircraft_position_m[start:stop],
            self.damped[start:stop],
            self.arc_length_m[first:last],
            self.states[first:last],
            self.strain[first:last] if self.strain.size else self.strain,
            self.compliance,
        )

    def tables(self) -> dict[str, np.ndarray]:
        """time_s, node_count and cable/'s seven per-node arrays of its levels, NaN-padded
        to its largest node count: format 1's arrays, bit for bit (``flat_tables``)."""
        levels = self.levels
        width = int(self.node_count.max(initial=0))
        out: dict[str, np.ndarray] = {"time_s": self.time_s, "node_count": self.node_count}
        for name in CABLE_ARRAYS:
            trailing = (3,) if name in VECTOR_ARRAYS else ()
            out[name] = np.empty((levels, width, *trailing))
        if levels:
            flat = FlatLevels.joined(
                self.node_count,
                self.arc_length_m,
                self.states,
                self.strain,
                self.damped,
                self.aircraft_position_m,
            )
            flat_tables(flat, self.compliance, tuple(out[name] for name in CABLE_ARRAYS), 0)
        return out


def write_states(path: Path, blocks: Sequence[StatesBlock]) -> None:
    """``blocks`` (consecutive levels of one run) as one file of format 2, written
    atomically (a temporary file, then ``os.replace``) from the blocks' own memory by
    ``writev``: one copy, into the page cache, and no checksum."""
    if not blocks:
        raise ValueError("no levels to write")
    damped = any(b.strain.size for b in blocks)
    index, buffers, offset = {}, [], 0
    for name in (*PER_LEVEL, *PER_NODE, "compliance"):
        pieces = [_little(_array_of(b, name, damped)) for b in blocks]
        if name == "compliance":
            pieces = pieces[:1]
        shape = list(pieces[0].shape)
        if name != "compliance":
            shape[0] = sum(p.shape[0] for p in pieces)
        if offset % 8:  # each array aligned for the compiled reader (zero bytes between)
            buffers.append(memoryview(bytes(8 - offset % 8)))
            offset += 8 - offset % 8
        index[name] = [pieces[0].dtype.str, shape, offset]
        for piece in pieces:
            if piece.nbytes:
                buffers.append(memoryview(piece.reshape(-1)).cast("B"))
                offset += piece.nbytes
    line = json.dumps({"format": FORMAT, "arrays": index}).encode()
    # padded to a multiple of 8 bytes: the arrays lie aligned in the file, and so in the
    # reader's buffer (an unaligned array would be a kernel specialization of its own)
    line += b" " * (-(len(line) + 1) % 8) + b"\n"
    tmp = path.with_name(path.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        _write_all(fd, [memoryview(line), *buffers])
    finally:
        os.close(fd)
    os.replace(tmp, path)


def _array_of(block: StatesBlock, name: str, damped: bool) -> np.ndarray:
    if name == "compliance":
        return np.array(block.compliance)
    if name == "strain" and damped and not block.strain.size:
        return np.zeros(block.arc_length_m.size)  # its levels are not damped (eT)
    return np.ascontiguousarray(getattr(block, name))


def _little(value: np.ndarray) -> np.ndarray:
    return value.astype(value.dtype.newbyteorder("<"), copy=False)


def _write_all(fd: int, buffers: list[memoryview]) -> None:
    """All of ``buffers`` to ``fd`` in order, ``IOV_MAX`` at a time, short writes resumed."""
    while buffers:
        batch, buffers = buffers[:_IOV_MAX], buffers[_IOV_MAX:]
        written = os.writev(fd, batch)
        for k, buffer in enumerate(batch):
            if written < buffer.nbytes:
                buffers = [buffer[written:], *batch[k + 1 :], *buffers]
                break
            written -= buffer.nbytes


def read_states(path: Path) -> StatesBlock:
    """A file of format 2 (``write_states``); refuses another format with a message."""
    data = Path(path).read_bytes()
    end = data.find(b"\n") + 1
    try:
        header = json.loads(data[:end])
        version = header.get("format")
        index = header["arrays"] if version == FORMAT else None
    except (ValueError, AttributeError, KeyError) as exc:
        raise TowflightError(f"{path}: not a cable/ chunk file ({exc})") from None
    if index is None:
        raise TowflightError(
            f"{path}: cable/ chunk format {version!r}; this towflight reads formats 1, "
            f"{FORMAT}: read it with the towflight that wrote it"
        )
    arrays = {}
    for name, (dtype, shape, offset) in index.items():
        count = int(np.prod(shape, dtype=np.int64))
        values = np.frombuffer(data, dtype=dtype, count=count, offset=end + offset)
        arrays[name] = values.reshape(shape).astype(np.dtype(dtype).newbyteorder("="), copy=False)
    return StatesBlock(**{name: arrays[name] for name in (*PER_LEVEL, *PER_NODE)},
                       compliance=float(arrays["compliance"]))  # fmt: skip


def read_tables(path: Path) -> dict[str, np.ndarray]:
    """A file of format 2 as format 1's arrays (``StatesBlock.tables``)."""
    return read_states(path).tables()


def join_blocks(blocks: Sequence[StatesBlock]) -> StatesBlock:
    """Consecutive blocks as one (copies)."""
    damped = any(b.strain.size for b in blocks)
    return StatesBlock(
        *(np.concatenate([_array_of(b, name, damped) for b in blocks])
          for name in (*PER_LEVEL, *PER_NODE)),
        compliance=blocks[0].compliance,
    )  # fmt: skip


def join_parts(parts: Sequence[tuple[int, StatesBlock]]) -> StatesBlock | None:
    """The open chunk's levels from its parts of format 2, ``(start level, block)`` in order
    of start, by ``reader.join_parts``'s rule (each level from the first part holding it; a
    gap ends the chunk); None without a level."""
    pieces, covered = [], 0
    for start, block in parts:
        if start > covered:
            break
        if block.levels > covered - start:
            pieces.append(block.levels_between(covered - start, block.levels))
            covered = start + block.levels
    return join_blocks(pieces) if pieces else None
