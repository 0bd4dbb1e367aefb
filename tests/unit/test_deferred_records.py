"""The loop's deferred records and the writer's tables of a whole flush, bit for bit.

A run's records keep the level's state and derive their values when read
(results/deferred.py); the results writer derives a flush's node tables in one compiled call
(cable/node_tables.py). Checked here against the per-level ``box_scheme.node_table`` (the
arithmetic the records were made with before), through payout (node counts changing within
a flush), the damped strain and the 6-DOF module; and what an observer reads during the run
against what the folder holds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cable.box_scheme import node_table
from towflight.cable.node_tables import node_tables
from towflight.errors import TowflightError
from towflight.results import load_run, load_timeseries
from towflight.results.deferred import DeferredRecord, Levels
from towflight.results.layout import CABLE_ARRAYS
from towflight.results.reader import read_chunk
from towflight.results.records import NODE_COLUMNS, RunData
from towflight.results.states import StatesBlock, write_states
from towflight.results.writer import write_npz
from towflight.runner import run_scenario
from towflight.simulation import simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
#: paper 1, shortened: the turn entry and the start of the payout (two node insertions)
PAYOUT = [
    "duration_s=6",
    "tow.payout_speed_m_s={times_s=[0.5, 1.5], values=[0.0, 10.0], interp='cosine'}",
    "tow.turn_rate_rad_s={times_s=[1.0, 1.0], values=[0.0, 0.0748]}",
]
CASES = {
    "payout": ("paper-1-circle-payout", PAYOUT),
    "damped": (
        "level-turn",
        [
            "duration_s=2",
            "cable.nodes=11",
            'solver.time_scheme="generalized_alpha"',
            "cable.axial_damping_N_s=4500.0",
        ],
    ),
    "module": (
        "straight-tow",
        ["duration_s=2", "cable.nodes=11", 'body.model="module"', "body.attachment_x_m=0.4"],
    ),
}
#: the seven per-node arrays, in cable/'s order, as columns of a node table
COLUMNS = ("arc_length", "position", "tension", "azimuth", "depression", "velocity_tnb", "velocity")


def _records(case: str) -> tuple[dict, list[DeferredRecord]]:
    name, overrides = CASES[case]
    sc = scenario_io.load(SCENARIOS / f"{name}.toml", overrides)
    outcome = simulate(assemble.simulation(sc))
    assert outcome.status == "completed", outcome.message
    assert outcome.records is not None
    assert all(isinstance(r, DeferredRecord) for r in outcome.records)
    return sc, outcome.records


def _eager_table(record: DeferredRecord) -> np.ndarray:
    """The table as the loop made it at every level before (StepSystem.node_table)."""
    state = record.node_state
    return node_table(
        state.arc_length,
        state.states,
        np.diff(state.arc_length),
        record.context.tables.compliance,
        np.asarray(state.aircraft_position, float),
        state.strain,
    )


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_flushs_tables_are_each_levels_own_bit_for_bit(case):
    _, records = _records(case)
    counts = [r.node_count for r in records]
    if case == "payout":
        assert len(set(counts)) > 1  # nodes inserted within the levels of one call
    if case == "damped":
        assert any(r.node_state.strain is not None for r in records)
    rows, width = len(records) + 2, max(counts) + 1  # a row before, a node past each
    columns = tuple(
        np.full((rows, width, 3) if name in ("position", "velocity_tnb", "velocity") else
                (rows, width), 7.0)
        for name in COLUMNS
    )  # fmt: skip
    Levels(records).tables_into(columns, 1)
    for k, record in enumerate(records, 1):
        table, count = _eager_table(record), record.node_count
        for name, column in zip(COLUMNS, columns, strict=True):
            assert np.array_equal(column[k, :count], table[:, NODE_COLUMNS[name]]), (k, name)
            assert np.isnan(column[k, count:]).all()
        # what an observer reads: the record's own table, the same
        assert np.array_equal(record.nodes, table)
    for column in columns:  # the rows around untouched
        assert (column[0] == 7.0).all() and (column[-1] == 7.0).all()
    # the rows' other values, pulled out in one pass, are the records' fields
    values = Levels(records).row_values()
    for name, field in (
        ("time_s", "time"),
        ("cable_length_m", "cable_length"),
        ("payout_speed_m_s", "payout_speed"),
        ("solver_iterations", "iterations"),
        ("aircraft_position_m", "aircraft_position"),
        ("aircraft_velocity_m_s", "aircraft_velocity"),
    ):
        assert np.array_equal(values[name], np.array([getattr(r, field) for r in records]))


def test_the_tables_call_refuses_inconsistent_levels():
    arc = np.linspace(0.0, 10.0, 4)
    columns = tuple(np.zeros((2, 4, 3) if k in (1, 5, 6) else (2, 4)) for k in range(7))
    one = np.zeros(3)
    with pytest.raises(ValueError, match="levels"):  # an unknown short
        node_tables([arc], [np.ones(26)], 3, [None], 1e-6, [one], columns, 0)
    with pytest.raises(ValueError, match="levels"):  # past the last row
        node_tables([arc], [np.ones(27)], 3, [None], 1e-6, [one], columns, 2)
    with pytest.raises(ValueError, match="levels"):  # wider than the arrays
        node_tables([np.linspace(0, 1, 5)], [np.ones(33)], 3, [None], 1e-6, [one], columns, 0)


@pytest.mark.parametrize("case", ["payout", "module"])
def test_observers_read_what_the_folder_holds(case, tmp_path):
    """During the run an observer reads each record's values (derived then, level by level);
    the folder's were derived at the flushes, many levels at once: the same bits."""
    name, overrides = CASES[case]
    sc = scenario_io.load(SCENARIOS / f"{name}.toml", overrides)
    seen: list[tuple] = []

    def observer(record):
        seen.append(
            (
                record.time,
                record.position.copy(),
                record.tension.copy(),
                record.body_position.copy(),
                record.aircraft_position.copy(),
                dict(record.body_outputs),
                record.payout_speed,
                record.cable_length,
            )
        )

    outcome = run_scenario(
        assemble.simulation(sc), sc, tmp_path / "run", [observer], keep_records=True
    )
    assert outcome.status == "completed", outcome.message
    folder = load_run(tmp_path / "run")
    assert [s[0] for s in seen] == folder.time.tolist()
    for k, (_, position, tension, body, aircraft, body_outputs, payout, length) in enumerate(seen):
        count = int(folder.node_count[k])
        assert np.array_equal(folder.cable_position[k, :count], position)
        assert np.array_equal(folder.cable_tension[k, :count], tension)
        assert np.array_equal(folder.body_position[k], body)
        assert np.array_equal(folder.aircraft_position[k], aircraft)
        assert folder.cable_length[k] == length
        assert folder.extra["payout_speed_m_s"][k] == payout
        for key, value in body_outputs.items():
            assert folder.extra[key][k] == value
    if case == "module":  # the body's centre is not its attachment point
        assert not np.array_equal(folder.body_position, folder.cable_position[:, 0])
        assert "body_roll_rad" in load_timeseries(tmp_path / "run")
    # and the records kept in memory gather to the same arrays
    kept = RunData.from_records(outcome.records or [])
    assert np.array_equal(kept.cable_position, folder.cable_position, equal_nan=True)
    assert np.array_equal(kept.body_position, folder.body_position)


def test_npz_members_are_numpys_own_bytes(tmp_path):
    """``write_npz`` hands the arrays' memory to the archive: the bytes numpy's
    ``write_array`` writes, for every shape and type the files hold (and empty ones)."""
    import zipfile

    rng = np.random.default_rng(3)
    arrays = {
        "empty": np.empty((0, 31)),
        "counts": np.arange(5, dtype=np.int64),
        "view": rng.normal(size=(4, 5, 3))[:, :2],  # not contiguous: copied first
        "flags": np.array([True, False]),
        "scalar": np.ones(()),
    }
    write_npz(tmp_path / "ours.npz", arrays)
    with zipfile.ZipFile(tmp_path / "numpy.npz", "w", compression=zipfile.ZIP_STORED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.ascontiguousarray(value), allow_pickle=False)
    assert (tmp_path / "ours.npz").read_bytes() == (tmp_path / "numpy.npz").read_bytes()
    with np.load(tmp_path / "ours.npz") as loaded:
        for name, value in arrays.items():
            assert np.array_equal(loaded[name], np.ascontiguousarray(value))


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_ends_rows_and_the_states_files_tables_are_the_levels_own(case, tmp_path):
    """Format 2 (results/states.py): the writer derives only the body end's row of each
    level (``node_ends``, for timeseries.csv), the reader the whole tables from the states
    in the file; both are the per-level ``node_table``'s bit for bit (payout: counts
    changing within a block; the damped strain; the module's body unknowns before the
    cable's)."""
    _, records = _records(case)
    levels = Levels(records)
    tables, n_body = levels.context.tables, levels.context.n_body
    unknowns = [x[n_body:] for x in levels.unknowns]
    flat = tables.join(levels.arc_lengths, unknowns, 0, levels.strains, levels.aircraft_positions)
    # the ends, also from the unknowns whole (the body's first): the kernel skips them
    whole = tables.join(
        levels.arc_lengths, levels.unknowns, n_body, levels.strains, levels.aircraft_positions
    )
    eager = [_eager_table(r) for r in records]
    for ends in (tables.ends(flat), tables.ends(whole)):
        for k, table in enumerate(eager):
            assert np.array_equal(ends[k, :3], table[0, 1:4]), k
            assert np.array_equal(ends[k, 3:], table[0, 10:13]), k
    # a block written in three pieces (writev of each) and read back
    block = StatesBlock(
        levels.row_values()["time_s"], flat.counts, flat.aircraft_positions, flat.damped,
        flat.arc_lengths, flat.unknowns, flat.strains, tables.compliance,
    )  # fmt: skip
    third = block.levels // 3
    pieces = [block.levels_between(0, third), block.levels_between(third, 2 * third),
              block.levels_between(2 * third, block.levels)]  # fmt: skip
    write_states(tmp_path / "chunk.bin", pieces)
    read = read_chunk(tmp_path / "chunk.bin")
    width = max(r.node_count for r in records)
    assert read["tension_N"].shape == (len(records), width)
    assert np.array_equal(read["time_s"], [r.time for r in records])
    assert np.array_equal(read["node_count"], [r.node_count for r in records])
    for k, (record, table) in enumerate(zip(records, eager, strict=True)):
        count = record.node_count
        for name, array in zip(COLUMNS, CABLE_ARRAYS, strict=True):
            assert np.array_equal(read[array][k, :count], table[:, NODE_COLUMNS[name]]), (k, name)
            assert np.isnan(read[array][k, count:]).all()
    # the bytes a whole block gives are those of its pieces
    write_states(tmp_path / "one.bin", [block])
    assert (tmp_path / "one.bin").read_bytes() == (tmp_path / "chunk.bin").read_bytes()


def test_a_states_file_of_another_format_is_refused(tmp_path):
    path = tmp_path / "chunk-000000.bin"
    path.write_bytes(b'{"format": 3, "arrays": {}}\n')
    with pytest.raises(TowflightError, match="chunk format 3; this towflight reads formats 1, 2: "):
        read_chunk(path)
    path.write_bytes(b"PK\x03\x04 not a header")
    with pytest.raises(TowflightError, match="not a cable/ chunk file"):
        read_chunk(path)
