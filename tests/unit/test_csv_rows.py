"""timeseries.csv's rows, formatted for many levels at once, are byte for byte the rows of
``repr`` (the shortest exact spelling of each double) whatever the doubles: every exponent,
subnormals, negative zero, the small numbers repr writes with an exponent, NaN and the
infinities; and the optional columns take a level's outputs (body over aircraft over air)."""

from __future__ import annotations

import math

import numpy as np

from towflight.results.csv_rows import format_rows
from towflight.results.records import StepRecord
from towflight.results.writer import stack_records

EXTRA = ("body_roll_rad", "winch_slipping", "aircraft_wind_x_m_s")


def repr_row(record: StepRecord, extra: tuple[str, ...]) -> str:
    """The reference: one level's line, each value by repr (ints by str), as the writer of
    rounds 1-3 wrote it one level at a time."""
    outputs = {**record.air_outputs, **record.aircraft_outputs, **record.body_outputs}
    values = [record.time, record.tension[-1], record.tension[0], record.cable_length]
    cells = [repr(float(v)) for v in values] + [str(record.node_count)]
    for vector in (
        record.aircraft_position,
        record.body_position,
        record.aircraft_velocity,
        record.velocity[0],
    ):
        cells += [repr(float(v)) for v in vector]
    cells += [repr(float(record.payout_speed)), str(int(record.iterations))]
    cells += [repr(float(outputs.get(key, math.nan))) for key in extra]
    return ",".join(cells) + "\n"


def random_doubles(rng: np.random.Generator, size: int) -> np.ndarray:
    """Doubles from random bit patterns (every exponent equally likely), finite ones only,
    with decimal magnitudes near repr's switch points mixed in."""
    bits = rng.integers(0, 2**63, size=size, dtype=np.int64) * rng.choice([1, -1], size=size)
    values = bits.view(np.float64)
    values = np.where(np.isfinite(values), values, 1.0)
    near = rng.uniform(0.5, 10.0, size) * 10.0 ** rng.integers(-7, 18, size)
    return np.where(rng.random(size) < 0.5, values, near * rng.choice([1, -1], size=size))


def record_from(values: np.ndarray, outputs: tuple[dict, dict, dict], nodes: int = 4):
    v = iter(values.tolist())
    tension = np.array([next(v)] + [1.0] * (nodes - 2) + [next(v)])
    velocity = np.ones((nodes, 3))
    velocity[0] = [next(v), next(v), next(v)]
    return StepRecord.from_arrays(
        time=next(v),
        arc_length=np.linspace(0.0, 1.0, nodes),
        position=np.zeros((nodes, 3)),
        tension=tension,
        azimuth=np.zeros(nodes),
        depression=np.zeros(nodes),
        velocity_tnb=np.zeros((nodes, 3)),
        velocity=velocity,
        cable_length=next(v),
        body_position=np.array([next(v), next(v), next(v)]),
        aircraft_position=np.array([next(v), next(v), next(v)]),
        aircraft_velocity=np.array([next(v), next(v), next(v)]),
        payout_speed=next(v),
        iterations=int(abs(next(v))) % 50,
        body_outputs=outputs[0],
        aircraft_outputs=outputs[1],
        air_outputs=outputs[2],
    )


def test_rows_are_repr_byte_for_byte_over_the_whole_range_of_doubles():
    rng = np.random.default_rng(13)
    records = []
    for level, values in enumerate(random_doubles(rng, 2000 * 20).reshape(2000, 20)):
        outputs = ({"body_roll_rad": float(values[17])}, {"winch_slipping": 1.0}, {})
        if level % 3:
            outputs = ({}, {"winch_slipping": float(values[18])}, {"winch_slipping": 7.0})
        records.append(record_from(values, outputs, nodes=4 + level % 3))
    expected = "".join(repr_row(r, EXTRA) for r in records).encode()
    assert format_rows(records, EXTRA) == expected
    # from the levels' stacked arrays (NaN-padded: the aircraft end is each level's last node)
    assert format_rows(records, EXTRA, stack_records(records)) == expected
    # and each value reads back to the double it came from
    first = format_rows(records[:1], EXTRA).decode().strip().split(",")
    assert float(first[5]) == records[0].aircraft_position[0]


def test_special_values_are_spelled_as_repr_spells_them():
    specials = [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308, 1e16,
                9999999999999998.0, 1e-4, 9.99e-5, 1e-5, 0.00015, 1e-7, 123.0, 0.1, 1e22,
                100.00001, -10.00003, 31.0, 2.5e-5, -1e-100]  # fmt: skip
    records = []
    for shift in range(len(specials)):
        values = np.roll(np.array(specials), shift)
        records.append(record_from(values, ({}, {}, {})))
    non_finite = np.array(specials)
    non_finite[[1, 6, 11]] = [math.nan, math.inf, -math.inf]
    records.append(record_from(non_finite, ({"body_roll_rad": math.inf}, {}, {})))
    expected = "".join(repr_row(r, EXTRA) for r in records).encode()
    assert format_rows(records, EXTRA) == expected
    assert b"null" not in format_rows(records, EXTRA)
    assert format_rows([], EXTRA) == b""


def test_an_orjson_spelling_nan_otherwise_falls_back_to_repr(monkeypatch):
    """Should an orjson write NaN otherwise than ``null``, the rows are made by repr (the
    same bytes, slower), not spliced wrongly."""
    import orjson

    from towflight.results import csv_rows

    class OtherNull:
        @staticmethod
        def dumps(value, option=None):
            return orjson.dumps(value, option=option).replace(b"null", b"NaN")

    values = np.array([math.nan, 1e-7, 2.5, 1e300] * 5)
    rolled = [np.roll(values, k) for k in range(4)]
    for row in rolled:
        row[17] = 3.0  # the iterations
    records = [record_from(row, ({}, {}, {})) for row in rolled]
    expected = "".join(repr_row(r, EXTRA) for r in records).encode()
    monkeypatch.setattr(csv_rows, "orjson", OtherNull)
    assert format_rows(records, EXTRA) == expected
