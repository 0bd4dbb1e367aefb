"""The rows of timeseries.csv for many output levels in one call (docs/results-format.md).

Each float is written in its shortest exact form, the one ``repr`` gives (it reads back to
the same double), each integer (node count, solver iterations) as an integer. ``repr`` one
float at a time costs about 1 us, some 30 ms per 1500 levels of 19 columns; here the values
of all the levels of a flush are gathered into columns by numpy and turned into text by
orjson (compiled), whose floats are the same shortest digits, spelled as ``repr`` spells
them for 1e-4 <= |x| < 1e16 and for zeros. The others (an exponent: ``repr`` writes
``1e-07``, ``1e+16``, orjson ``1e-7``, ``1e16``; 1e-5 <= |x| < 1e-4, which orjson writes
``0.0000...``; NaN and the infinities, which orjson writes ``null``) are handed to orjson as
NaN and each ``null`` replaced by the value's ``repr``. The result is byte for byte
``",".join(repr(v) ...)`` (tests/unit/test_csv_rows.py checks it over the whole range of
doubles).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from operator import attrgetter

import numpy as np
import orjson

from towflight.results.layout import CONTRACT_COLUMNS
from towflight.results.records import StepRecord

#: the scalars of a level read from its record (map and attrgetter: the per-level work in C)
_SCALARS = ("cable_length", "payout_speed", "iterations")
#: the tow point's two vectors of a level's row and their first columns (the body's
#: position, columns 8-10, is derived from the cable's end)
_VECTORS = (("aircraft_position", 5), ("aircraft_velocity", 11))
#: the columns before the optional ones: the contract's, six velocities, payout, iterations
FIXED_COLUMNS = len(CONTRACT_COLUMNS) + 8
#: the integer columns (node count, solver iterations), written by str, not as floats
COUNT_COLUMN, ITERATIONS_COLUMN = 4, 18
#: orjson writes a C-contiguous float64 array directly (no Python float per value)
_NUMPY = orjson.OPT_SERIALIZE_NUMPY
#: the spelling of the integers 0, 1, ... (bytes objects), extended when a larger one comes
_integers = np.array([b"%d" % k for k in range(1024)], dtype=object)


def _spelled_integers(values: np.ndarray) -> np.ndarray:
    """The decimal spelling (bytes) of each of the non-negative integers ``values``."""
    global _integers
    largest = int(values.max(initial=0))
    if largest >= _integers.size:
        _integers = np.array([b"%d" % k for k in range(2 * largest + 1)], dtype=object)
    return _integers[values]


def _stacked(vectors: Iterable[np.ndarray], levels: int) -> np.ndarray:
    """(levels, 3) from ``levels`` vectors of 3 (joined by one call)."""
    return np.concatenate(list(vectors)).reshape(levels, 3)


def row_columns(record: StepRecord) -> list[str]:
    """The timeseries.csv header a run whose first level is ``record`` writes."""
    names = list(CONTRACT_COLUMNS)
    names += [f"aircraft_v{a}_m_s" for a in "xyz"] + [f"body_v{a}_m_s" for a in "xyz"]
    names += ["payout_speed_m_s", "solver_iterations"]
    for key in (*record.body_outputs, *record.aircraft_outputs, *record.air_outputs):
        if key not in names:
            names.append(key)
    return names


def format_rows(
    records: Sequence[StepRecord],
    extra: Sequence[str],
    stacked: Mapping[str, np.ndarray] | None = None,
) -> bytes:
    """The lines of timeseries.csv (each with its newline) of ``records``, in order; the
    optional columns ``extra`` from the levels' outputs (NaN where a level has none).
    ``stacked``: the same levels' cable/ arrays (``writer.stack_records``, or views of the
    writer's tables), if made already: the time, node count, end tensions and the body end's
    velocity are read from them, and, when it has them (``deferred.Levels.row_values``, the
    body's positions), the other per-level values; or, instead of the tables, the end
    tensions and the body end's velocity and the body's position (``tension_body_end_N``,
    ``tension_aircraft_end_N``, ``body_velocity_m_s``, ``body_position_m``)."""
    if not records:
        return b""
    nan = float("nan")
    levels = len(records)
    values = np.empty((levels, FIXED_COLUMNS + len(extra)))
    if stacked is None:
        counts = np.array([r.node_count for r in records], dtype=np.int64)
        values[:, :3] = [(r.time, r.tension[-1], r.tension[0]) for r in records]
        values[:, 8:11] = [r.body_position for r in records]
        values[:, 14:17] = [r.velocity[0] for r in records]
    elif "tension_body_end_N" in stacked:  # the ends' values only (writer._gather_states)
        counts = np.asarray(stacked["node_count"], dtype=np.int64)
        values[:, 0] = stacked["time_s"]
        values[:, 1] = stacked["tension_aircraft_end_N"]
        values[:, 2] = stacked["tension_body_end_N"]
        values[:, 8:11] = stacked["body_position_m"]
        values[:, 14:17] = stacked["body_velocity_m_s"]
    else:
        counts = np.asarray(stacked["node_count"], dtype=np.int64)
        tension = stacked["tension_N"]  # NaN-padded past each level's node count
        values[:, 0] = stacked["time_s"]
        values[:, 1] = tension[np.arange(levels), counts - 1]
        values[:, 2] = tension[:, 0]
        ends = stacked["position_m"][:, 0]
        if "body_position_m" in stacked:
            values[:, 8:11] = stacked["body_position_m"]
        elif all(map(attrgetter("body_at_end"), records)):  # a drogue: no call a level
            values[:, 8:11] = ends
        else:
            at = (r.body_position_at(end) for r, end in zip(records, ends, strict=True))
            values[:, 8:11] = _stacked(at, levels)
        values[:, 14:17] = stacked["velocity_m_s"][:, 0]
    if stacked is not None and "cable_length_m" in stacked:  # derived with the tables
        length, payout = stacked["cable_length_m"], stacked["payout_speed_m_s"]
        iterations = stacked["solver_iterations"]
        values[:, 5:8] = stacked["aircraft_position_m"]
        values[:, 11:14] = stacked["aircraft_velocity_m_s"]
    else:
        length, payout, iterations = (
            np.fromiter(map(attrgetter(name), records), float, levels) for name in _SCALARS
        )
        for name, first in _VECTORS:  # one call each: a list of (3,) arrays
            values[:, first : first + 3] = _stacked(map(attrgetter(name), records), levels)
    values[:, 3] = length
    values[:, 17] = payout
    if extra:
        values[:, FIXED_COLUMNS:] = [
            [
                r.body_outputs.get(key, r.aircraft_outputs.get(key, r.air_outputs.get(key, nan)))
                for key in extra
            ]
            for r in records
        ]
    values[:, COUNT_COLUMN] = nan  # spelled as integers below
    values[:, ITERATIONS_COLUMN] = nan
    magnitude = np.abs(values)
    # spelled otherwise by orjson (NaN fails both comparisons, so it is among them, and so
    # are the integer columns)
    respell = ~(magnitude >= 1e-4) | (magnitude >= 1e16)
    respell &= values != 0.0
    # their spellings in row order, the order of orjson's nulls: every row's two integers,
    # and repr of the few floats among them
    where = np.flatnonzero(respell)
    column = where % values.shape[1]
    spelling = np.empty(where.size, dtype=object)
    spelling[column == COUNT_COLUMN] = _spelled_integers(counts)
    spelling[column == ITERATIONS_COLUMN] = _spelled_integers(iterations.astype(np.int64))
    floats = (column != COUNT_COLUMN) & (column != ITERATIONS_COLUMN)
    if floats.any():
        spelling[floats] = [repr(v).encode() for v in values.ravel()[where[floats]].tolist()]
    spelled = spelling.tolist()
    text = orjson.dumps(np.where(respell, nan, values), option=_NUMPY)
    text = text[2:-2].replace(b"],[", b"\n") + b"\n"
    pieces = text.split(b"null")
    if len(pieces) != len(spelled) + 1:  # an orjson that spells otherwise: repr, slowly
        return _repr_lines(values, counts.tolist(), iterations.astype(np.int64).tolist())
    joined: list[bytes] = [b""] * (2 * len(pieces) - 1)
    joined[0::2], joined[1::2] = pieces, spelled
    return b"".join(joined)


def _repr_lines(values: np.ndarray, counts: list[int], iterations: list[int]) -> bytes:
    """The same lines, each value by ``repr`` (ints by ``str``): the reference spelling."""
    lines = []
    for row, count, iteration in zip(values.tolist(), counts, iterations, strict=True):
        cells = list(map(repr, row))
        cells[COUNT_COLUMN] = str(count)
        cells[ITERATIONS_COLUMN] = str(iteration)
        lines.append(",".join(cells) + "\n")
    return "".join(lines).encode()
