"""The rows of timeseries.csv for many output levels in one call (docs/results-format.md).

Each float is written in its shortest exact form, the one ``repr`` gives (it reads back to
the same double), each integer (node count, solver iterations) as an integer. ``repr`` one
float at a time costs about 1 us, some 30 ms per 1500 levels of 19 columns; here the values
of all the levels of a flush are gathered into columns by numpy and turned into text by
orjson (compiled; its floats are the same shortest digits), whose spelling differs from
``repr``'s in two ways only, put right afterwards on the few numbers concerned:

- the exponent: orjson writes ``1e-7`` and ``1e16`` where ``repr`` writes ``1e-07`` and
  ``1e+16``;
- the small numbers 1e-5 <= |x| < 1e-4: orjson writes them ``0.0000...``, ``repr`` with an
  exponent.

Non-finite values (orjson writes ``null`` for NaN and the infinities) are written as
``repr`` writes them (``nan``, ``inf``, ``-inf``). The result is byte for byte what
``",".join(repr(v) ...)`` gives (tests/unit/test_csv_rows.py checks it over the whole range
of doubles).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np
import orjson

from towflight.results.layout import CONTRACT_COLUMNS
from towflight.results.records import StepRecord

#: a number orjson spells otherwise than repr: with an exponent, or 1e-5 <= |x| < 1e-4
_RESPELL = re.compile(rb"(?<![0-9.])-?(?:[0-9.]+e[-+]?[0-9]+|0\.0000[0-9]+)")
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


def _repr_spelling(match: re.Match[bytes]) -> bytes:
    return repr(float(match.group())).encode()


def format_rows(records: Sequence[StepRecord], extra: Sequence[str]) -> bytes:
    """The lines of timeseries.csv (each with its newline) of ``records``, in order; the
    optional columns ``extra`` from the levels' outputs (NaN where a level has none)."""
    if not records:
        return b""
    ends = np.array(
        [(r.time, r.tension[-1], r.tension[0], r.cable_length, r.payout_speed) for r in records],
        dtype=float,
    )
    vectors = np.concatenate(
        (
            np.array([r.aircraft_position for r in records], dtype=float),
            np.array([r.body_position for r in records], dtype=float),
            np.array([r.aircraft_velocity for r in records], dtype=float),
            np.array([r.velocity[0] for r in records], dtype=float),
        ),
        axis=1,
    )
    nan = float("nan")
    optional = np.array(
        [
            [
                r.body_outputs.get(key, r.aircraft_outputs.get(key, r.air_outputs.get(key, nan)))
                for key in extra
            ]
            for r in records
        ],
        dtype=float,
    ).reshape(len(records), len(extra))
    end_columns = ends.T.tolist()
    columns = [
        *end_columns[:4],
        [r.node_count for r in records],
        *vectors.T.tolist(),
        end_columns[4],
        [int(r.iterations) for r in records],
        *optional.T.tolist(),
    ]
    text = orjson.dumps(list(zip(*columns, strict=True)))[2:-2].replace(b"],[", b"\n") + b"\n"
    text = _RESPELL.sub(_repr_spelling, text)
    finite = np.isfinite(ends).all() and np.isfinite(vectors).all() and np.isfinite(optional).all()
    if not finite:  # orjson's nulls, in row order, are the non-finite values in row order
        table = np.array(list(zip(*columns, strict=True)), dtype=float)
        spelled = iter([repr(v).encode() for v in table[~np.isfinite(table)].tolist()])
        text = re.sub(rb"null", lambda _: next(spelled), text)
    return text
