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

from collections.abc import Mapping, Sequence
from operator import attrgetter

import numpy as np
import orjson

from towflight.results.layout import CONTRACT_COLUMNS
from towflight.results.records import StepRecord

#: the scalars of a level read from its record (map and attrgetter: the per-level work in C)
_SCALARS = attrgetter("cable_length", "payout_speed", "iterations")
#: the columns before the optional ones: the contract's, six velocities, payout, iterations
FIXED_COLUMNS = len(CONTRACT_COLUMNS) + 8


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
    ``stacked``: the same levels' cable/ arrays (``writer.stack_records``), if made already:
    the time, node count, end tensions and the body end's velocity are read from them."""
    if not records:
        return b""
    nan = float("nan")
    if stacked is None:
        counts = np.array([r.node_count for r in records])
        ends = np.array([(r.time, r.tension[-1], r.tension[0]) for r in records], dtype=float)
        body_velocity = np.array([r.velocity[0] for r in records], dtype=float)
    else:
        counts = stacked["node_count"]
        tension = stacked["tension_N"]  # NaN-padded past each level's node count
        aircraft_end = tension[np.arange(len(records)), counts - 1]
        ends = np.column_stack((stacked["time_s"], aircraft_end, tension[:, 0]))
        body_velocity = stacked["velocity_m_s"][:, 0]
    scalars = np.array(list(map(_SCALARS, records)), dtype=float)
    optional = np.empty((len(records), 0))
    if extra:
        optional = np.array(
            [
                [
                    r.body_outputs.get(
                        key, r.aircraft_outputs.get(key, r.air_outputs.get(key, nan))
                    )
                    for key in extra
                ]
                for r in records
            ],
            dtype=float,
        ).reshape(len(records), len(extra))
    floats = np.concatenate(
        (
            ends,
            scalars[:, :1],
            np.array(list(map(attrgetter("aircraft_position"), records)), dtype=float),
            np.array(list(map(attrgetter("body_position"), records)), dtype=float),
            np.array(list(map(attrgetter("aircraft_velocity"), records)), dtype=float),
            body_velocity,
            scalars[:, 1:2],
            optional,
        ),
        axis=1,
    )
    magnitude = np.abs(floats)
    # spelled otherwise by orjson (NaN fails both comparisons, so it is among them)
    respell = ~(magnitude >= 1e-4) | (magnitude >= 1e16)
    respell &= floats != 0.0
    columns = np.where(respell, nan, floats).T.tolist()
    columns.insert(4, counts.tolist())  # after cable_length_m
    columns.insert(18, scalars[:, 2].astype(np.int64).tolist())  # after payout_speed_m_s
    text = orjson.dumps(list(zip(*columns, strict=True)))[2:-2].replace(b"],[", b"\n") + b"\n"
    spelled = [repr(value).encode() for value in floats[respell].tolist()]  # in row order
    if not spelled:
        return text
    pieces = text.split(b"null")
    if len(pieces) != len(spelled) + 1:  # an orjson that spells otherwise: repr, slowly
        return _repr_lines(floats, columns[4], columns[18])
    joined: list[bytes] = [b""] * (2 * len(pieces) - 1)
    joined[0::2], joined[1::2] = pieces, spelled
    return b"".join(joined)


def _repr_lines(floats: np.ndarray, counts: list[int], iterations: list[int]) -> bytes:
    """The same lines, each value by ``repr`` (ints by ``str``): the reference spelling."""
    lines = []
    for values, count, iteration in zip(floats.tolist(), counts, iterations, strict=True):
        cells = list(map(repr, values))
        cells.insert(4, str(count))  # after cable_length_m
        cells.insert(18, str(iteration))  # after payout_speed_m_s
        lines.append(",".join(cells) + "\n")
    return "".join(lines).encode()
