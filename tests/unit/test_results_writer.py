"""The streaming results writer: a flush's work is the levels it adds, not the chunk so far;
what a reader sees while the run goes, after it ends and after a resume."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from towflight.results import load_cable
from towflight.results import writer as results_writer
from towflight.results.layout import CABLE_DIR, chunk_path, part_path, part_paths
from towflight.results.reader import read_chunk
from towflight.results.records import StepRecord
from towflight.results.writer import ResultsWriter, stack_records, write_npz

NODES = 31


def record(level: int, nodes: int = NODES) -> StepRecord:
    """A synthetic output level whose every value depends on ``level`` (deterministic)."""
    rng = np.random.default_rng(level)
    return StepRecord.from_arrays(
        time=0.1 * level,
        arc_length=np.linspace(0.0, 500.0, nodes),
        position=rng.normal(size=(nodes, 3)),
        tension=rng.normal(size=nodes),
        azimuth=rng.normal(size=nodes),
        depression=rng.normal(size=nodes),
        velocity_tnb=rng.normal(size=(nodes, 3)),
        velocity=rng.normal(size=(nodes, 3)),
        cable_length=500.0,
        body_position=rng.normal(size=3),
        aircraft_position=rng.normal(size=3),
        aircraft_velocity=rng.normal(size=3),
        payout_speed=0.0,
        iterations=3,
    )


def fresh_writer(out: Path, chunk_levels: int) -> ResultsWriter:
    writer = ResultsWriter(out, chunk_levels, flush_seconds=1e9)
    writer.start_fresh({"name": "synthetic"}, {"status": "running"})
    return writer


@pytest.fixture
def cable_writes(monkeypatch):
    """Every npz the writer writes: (file name, levels stacked, bytes)."""
    writes: list[tuple[str, int, int]] = []

    def counting(path: Path, arrays: dict[str, np.ndarray]) -> None:
        write_npz(path, arrays)
        writes.append((path.name, int(arrays["time_s"].size), path.stat().st_size))

    monkeypatch.setattr(results_writer, "write_npz", counting)
    return writes


def test_a_flush_writes_only_the_levels_added_since_the_last(tmp_path, cable_writes):
    """30 flushes of 10 levels each into one open chunk of 1000 levels: every flush stacks
    and writes 10 levels, the same bytes, whether the chunk holds 0 or 290 levels before it
    (rewriting the open chunk whole would write 10, 20, ... 300 levels). The reader sees
    every flushed level at once, exactly."""
    out = tmp_path / "run"
    writer = fresh_writer(out, 1000)
    for flush in range(30):
        for level in range(10 * flush, 10 * flush + 10):
            writer(record(level))
        writer.flush()
        assert load_cable(out)["time_s"].size == 10 * flush + 10
    assert [levels for _, levels, _ in cable_writes] == [10] * 30
    assert len({size for _, _, size in cable_writes}) == 1
    cable = load_cable(out)
    assert np.array_equal(cable["tension_N"][123], record(123).tension)
    assert np.array_equal(cable["position_m"][299], record(299).position)


def test_the_closed_chunk_is_written_once_whole_and_its_parts_removed(tmp_path, cable_writes):
    out = tmp_path / "run"
    writer = fresh_writer(out, 40)
    for level in range(100):  # chunks of 40, 40 and 20 levels
        writer(record(level, NODES + level // 30))  # the payout adds nodes: padded with NaN
        if level % 7 == 0:
            writer.flush()
    writer.finish({"status": "completed"})
    wholes = [(name, levels) for name, levels, _ in cable_writes if "-" not in name[6:]]
    assert wholes == [("chunk-000000.npz", 40), ("chunk-000001.npz", 40), ("chunk-000002.npz", 20)]
    assert not part_paths(out) and not (out / CABLE_DIR / "open").exists()
    levels = [record(level, NODES + level // 30) for level in range(80, 100)]
    expected = stack_records(levels)
    last = read_chunk(chunk_path(out, 2))
    assert expected.keys() == last.keys()
    for name, values in expected.items():
        np.testing.assert_array_equal(last[name], values)


def test_a_resumed_writer_ends_with_the_same_files_byte_for_byte(tmp_path):
    """Killed after a part was written but before its checkpoint (the part is dropped); then
    resumed, ended early (its short last chunk closed whole) and resumed again from the same
    checkpoint: the folder ends equal to the uninterrupted one."""
    reference = tmp_path / "reference"
    writer = fresh_writer(reference, 40)
    for level in range(100):
        writer(record(level))
        if level % 9 == 0:
            writer.flush()
    writer.finish({"status": "completed"})

    killed = tmp_path / "killed"
    writer = fresh_writer(killed, 40)
    for level in range(50):
        writer(record(level))
        if level == 45:
            writer.flush()
            checkpoint = (writer.levels, writer.csv_bytes, writer.columns)
    writer.flush()  # levels 46-49 on disk, then a kill before their checkpoint
    assert load_cable(killed)["time_s"].size == 50
    for ended_early in (True, False):
        writer = ResultsWriter(killed, 40, flush_seconds=1e9)
        writer.start_resumed(*checkpoint)
        assert load_cable(killed)["time_s"].size == 46
        for level in range(46, 60 if ended_early else 100):
            writer(record(level))
            if level % 5 == 0:
                writer.flush()
        writer.finish({"status": "completed"})
    files = {p.relative_to(killed): p.read_bytes() for p in killed.rglob("*") if p.is_file()}
    assert files == {
        p.relative_to(reference): p.read_bytes() for p in reference.rglob("*") if p.is_file()
    }


def test_the_reader_joins_overlapping_parts_and_prefers_the_whole_chunk(tmp_path):
    """Parts that overlap (a resume's rewritten first part beside a part a kill left) give
    each level once; a whole chunk file, once there, is read instead of any parts."""
    levels = [record(level) for level in range(12)]
    times = [r.time for r in levels]
    (tmp_path / CABLE_DIR / "open").mkdir(parents=True)
    write_npz(part_path(tmp_path, 0, 0), stack_records(levels[:8]))
    write_npz(part_path(tmp_path, 0, 5), stack_records(levels[5:12]))
    cable = load_cable(tmp_path)
    np.testing.assert_array_equal(cable["time_s"], times)
    np.testing.assert_array_equal(cable["velocity_m_s"][9], levels[9].velocity)
    write_npz(chunk_path(tmp_path, 0), stack_records(levels[:4]))
    np.testing.assert_array_equal(load_cable(tmp_path)["time_s"], times[:4])


def reference_arrays(levels: list[StepRecord]) -> dict[str, np.ndarray]:
    """cable/'s arrays of ``levels`` built from each record's seven per-node arrays, NaN past
    each level's node count (independent of the writer's node tables)."""
    width = max(r.node_count for r in levels)
    arrays = {
        "time_s": np.array([r.time for r in levels]),
        "node_count": np.array([r.node_count for r in levels], dtype=np.int64),
    }
    for name, field in (
        ("arc_length_m", "arc_length"),
        ("position_m", "position"),
        ("tension_N", "tension"),
        ("azimuth_rad", "azimuth"),
        ("depression_rad", "depression"),
        ("velocity_tnb_m_s", "velocity_tnb"),
        ("velocity_m_s", "velocity"),
    ):
        trailing = getattr(levels[0], field).shape[1:]
        values = np.full((len(levels), width, *trailing), np.nan)
        for k, r in enumerate(levels):
            values[k, : r.node_count] = getattr(r, field)
        arrays[name] = values
    return arrays


def test_chunk_files_and_parts_hold_each_levels_values_and_nan_past_its_node_count(tmp_path):
    """Node counts that grow and shrink within and across chunks (payout, then reel-in, with
    flushes between): every part and chunk file has the bytes of ``write_npz`` of its levels
    laid out from the records one by one (the format of round 3); a narrower level after a
    wider one, in the same slot of the writer's tables, is NaN past its nodes."""
    counts = [NODES] * 5 + [NODES + 3] * 4 + [NODES - 2] * 9 + [NODES + 1] * 3 + [NODES - 4] * 6
    levels = [record(k, n) for k, n in enumerate(counts)]
    out = tmp_path / "run"
    writer = fresh_writer(out, 10)
    for k, level in enumerate(levels):
        writer(level)
        if k in (3, 6, 12, 15):
            writer.flush()
            if k == 12:  # the open chunk (levels 10-19) as parts: 10-12
                part = part_path(out, 1, 0)
                write_npz(tmp_path / "expected.npz", reference_arrays(levels[10:13]))
                assert part.read_bytes() == (tmp_path / "expected.npz").read_bytes()
    writer.finish({"status": "completed"})
    for index in range(3):
        write_npz(tmp_path / "expected.npz", reference_arrays(levels[10 * index : 10 * index + 10]))
        got = chunk_path(out, index).read_bytes()
        assert got == (tmp_path / "expected.npz").read_bytes()
    cable = load_cable(out)
    assert np.isnan(cable["tension_N"][9, NODES - 2 :]).all()  # after 4 wider levels
    np.testing.assert_array_equal(cable["velocity_m_s"][26, : NODES - 4], levels[26].velocity)
