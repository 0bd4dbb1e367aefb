"""The .rrd recordings, read back with rerun's own reader, hold what the results files hold."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rrd_content import read_recording

from towflight.results import load_run
from towflight.viz import rerun_entities as ent
from towflight.viz import rerun_log as rl
from towflight.viz.frames import (
    attitude_to_display_wxyz,
    tension_colors,
    to_display,
    wxyz_to_xyzw,
)

# Rerun stores positions, translations and quaternions as float32 (24-bit mantissa, relative
# spacing 6e-8). A relative tolerance of 1e-6 is 16 float32 steps: loose enough for the
# rounding, tight enough that any real error (a wrong node, a sign, a frame swap) fails. The
# absolute 0.1 mm only matters for coordinates near zero.
F32_RTOL = 1e-6

TEMPORAL_ENTITIES = [
    ent.CABLE,
    ent.CABLE_NODES,
    ent.BODY,
    ent.AIRCRAFT,
    ent.TRAIL_AIRCRAFT,
    ent.TRAIL_BODY,
    ent.TENSION_AIRCRAFT,
    ent.TENSION_BODY,
    ent.CABLE_LENGTH,
    ent.NODE_COUNT,
]


def _ns(seconds: np.ndarray) -> list[int]:
    return [int(round(t * 1e9)) for t in seconds]


@pytest.fixture(scope="module")
def bulk(drogue_results_dir: Path, tmp_path_factory: pytest.TempPathFactory):
    """The drogue run's recording: what every run draws."""
    path = tmp_path_factory.mktemp("rrd") / "bulk.rrd"
    rl.write_recording(drogue_results_dir, path)
    return read_recording(path)


@pytest.fixture(scope="module")
def bulk_coupled(coupled_results_dir: Path, tmp_path_factory: pytest.TempPathFactory):
    """The coupled module run's recording: the attitudes and the aircraft's state besides."""
    path = tmp_path_factory.mktemp("rrd") / "coupled.rrd"
    rl.write_recording(coupled_results_dir, path)
    return read_recording(path)


def _assert_every_step(content, results_dir: Path, entities: list[str]) -> None:
    times = set(_ns(load_run(results_dir).time))
    for entity in entities:
        assert entity in content, entity
        logged = {t for component in content[entity].values() for t in component if t >= 0}
        assert logged == times, entity


def test_every_entity_has_every_step(bulk, drogue_results_dir: Path) -> None:
    _assert_every_step(bulk, drogue_results_dir, TEMPORAL_ENTITIES)


def test_every_attitude_plot_has_every_step(bulk_coupled, coupled_results_dir: Path) -> None:
    optional = [ent.BODY_ROLL, ent.AIRCRAFT_BANK, ent.AIRCRAFT_THROTTLE]
    _assert_every_step(bulk_coupled, coupled_results_dir, TEMPORAL_ENTITIES + optional)


def test_cable_geometry_and_tension_match_the_results(bulk, drogue_results_dir: Path) -> None:
    data = load_run(drogue_results_dir)
    for k, t in enumerate(_ns(data.time)):
        n = data.node_count[k]
        nodes = to_display(data.cable_position[k, :n])
        strips = np.array(bulk[ent.CABLE]["LineStrips3D:strips"][t])
        assert strips.shape == (n - 1, 2, 3)
        np.testing.assert_allclose(strips[:, 0], nodes[:-1], rtol=F32_RTOL, atol=1e-4)
        np.testing.assert_allclose(strips[:, 1], nodes[1:], rtol=F32_RTOL, atol=1e-4)
        points = np.array(bulk[ent.CABLE_NODES]["Points3D:positions"][t])
        np.testing.assert_allclose(points, nodes, rtol=F32_RTOL, atol=1e-4)
        # The tension values ride along unrounded (float64).
        np.testing.assert_array_equal(
            bulk[ent.CABLE_NODES]["tension_N"][t], data.cable_tension[k, :n]
        )


def test_cable_colours_follow_the_tension(bulk, drogue_results_dir: Path) -> None:
    data = load_run(drogue_results_dir)
    from towflight.viz.frames import tension_range_for

    scale = tension_range_for(data.cable_tension)
    k = data.steps - 1
    n = data.node_count[k]
    tension = data.cable_tension[k, :n]
    rgb = tension_colors(0.5 * (tension[:-1] + tension[1:]), scale).astype(np.uint32)
    packed = (rgb[:, 0] << 24) | (rgb[:, 1] << 16) | (rgb[:, 2] << 8) | 0xFF
    logged = bulk[ent.CABLE]["LineStrips3D:colors"][_ns(data.time)[k]]
    assert logged == packed.tolist()
    assert len(set(logged)) > 1  # the cable's tension varies along it


def test_body_and_aircraft_poses_match_the_results(bulk_coupled, coupled_results_dir: Path) -> None:
    bulk = bulk_coupled
    data = load_run(coupled_results_dir)
    times = _ns(data.time)
    body_q = wxyz_to_xyzw(attitude_to_display_wxyz(*data.body_attitude.T))
    aircraft_q = wxyz_to_xyzw(attitude_to_display_wxyz(*data.aircraft_attitude.T))
    for k, t in enumerate(times):
        np.testing.assert_allclose(
            bulk[ent.BODY]["Transform3D:translation"][t][0],
            to_display(data.body_position[k]),
            rtol=F32_RTOL,
            atol=1e-4,
        )
        np.testing.assert_allclose(
            bulk[ent.AIRCRAFT]["Transform3D:translation"][t][0],
            to_display(data.aircraft_position[k]),
            rtol=F32_RTOL,
            atol=1e-4,
        )
        np.testing.assert_allclose(
            bulk[ent.BODY]["Transform3D:quaternion"][t][0], body_q[k], atol=1e-6
        )
        np.testing.assert_allclose(
            bulk[ent.AIRCRAFT]["Transform3D:quaternion"][t][0], aircraft_q[k], atol=1e-6
        )
    # The trail segment of level k joins the positions of levels k - 1 and k.
    segment = np.array(bulk[ent.TRAIL_BODY]["LineStrips3D:strips"][times[10]])[0]
    np.testing.assert_allclose(segment[0], to_display(data.body_position[9]), rtol=F32_RTOL)
    np.testing.assert_allclose(segment[1], to_display(data.body_position[10]), rtol=F32_RTOL)


def test_scalars_match_the_timeseries(bulk_coupled, coupled_results_dir: Path) -> None:
    bulk = bulk_coupled
    data = load_run(coupled_results_dir)
    times = _ns(data.time)
    expected = {
        ent.TENSION_AIRCRAFT: data.tension_aircraft_end,
        ent.TENSION_BODY: data.tension_body_end,
        ent.CABLE_LENGTH: data.cable_length,
        ent.NODE_COUNT: data.node_count.astype(float),
        ent.BODY_ROLL: np.degrees(data.body_attitude[:, 0]),
        ent.AIRCRAFT_BANK: np.degrees(data.aircraft_attitude[:, 0]),
        ent.AIRCRAFT_AIRSPEED: data.aircraft_airspeed,
        ent.AIRCRAFT_THROTTLE: 100 * data.aircraft_throttle,
    }
    for entity, values in expected.items():
        logged = [bulk[entity]["Scalars:scalars"][t][0] for t in times]
        np.testing.assert_array_equal(logged, values, err_msg=entity)


def test_static_shapes(bulk_coupled) -> None:
    bulk = bulk_coupled
    assert bulk[ent.BODY_SHAPE]["Cylinders3D:lengths"][-1] == [pytest.approx(2.8)]
    assert bulk[ent.BODY_SHAPE]["Cylinders3D:radii"][-1] == [pytest.approx(0.1)]
    assert len(bulk[ent.AIRCRAFT_SHAPE]["Boxes3D:half_sizes"][-1]) == 4
    assert "Image:buffer" in bulk[ent.LEGEND]


def test_drogue_run_is_a_sphere_with_no_attitude_plots(
    drogue_results_dir: Path, tmp_path: Path
) -> None:
    path = tmp_path / "drogue.rrd"
    rl.write_recording(drogue_results_dir, path)
    content = read_recording(path)
    assert "Ellipsoids3D:half_sizes" in content[ent.BODY_SHAPE]
    assert "Transform3D:quaternion" not in content[ent.BODY]
    # The aircraft still gets an attitude, from its velocity (heading = turn rate * t).
    assert "Transform3D:quaternion" in content[ent.AIRCRAFT]
    assert ent.BODY_ROLL not in content and ent.AIRCRAFT_BANK not in content


def _temporal(content):
    return {
        (entity, component): values
        for entity, components in content.items()
        for component, values in components.items()
        if any(t >= 0 for t in values)
    }


def test_live_recording_equals_bulk(
    drogue_records, drogue_results_dir: Path, tmp_path: Path
) -> None:
    scale = (2000.0, 5000.0)
    rl.write_recording(drogue_results_dir, tmp_path / "bulk.rrd", tension_range=scale)
    # flush_every=7 splits the 50 levels into 8 flushes: the trails must join across them.
    live = rl.LiveRecording(tmp_path / "live.rrd", tension_range=scale, flush_every=7)
    for record in drogue_records:
        live(record)
    live.close()
    bulk = _temporal(read_recording(tmp_path / "bulk.rrd"))
    streamed = _temporal(read_recording(tmp_path / "live.rrd"))
    assert streamed.keys() == bulk.keys()
    for key, values in bulk.items():
        assert streamed[key] == values, key


def test_live_recording_buffers_instead_of_sending_each_step(
    drogue_records, tmp_path: Path
) -> None:
    """Live logging must cost only a few per cent of a solver step: so each call only keeps
    the record, and rerun is reached once per ``flush_every`` levels (the cost itself is
    measured in benchmarks/run.py, not asserted here)."""
    live = rl.LiveRecording(tmp_path / "live.rrd", flush_every=25)
    flushes = []
    original = live.flush

    def counting_flush() -> None:
        flushes.append(len(live._pending))
        original()

    live.flush = counting_flush
    for record in drogue_records:
        live(record)
    live.close()
    # 61 levels in chunks of 25: two full flushes from the calls, the rest at close
    assert flushes[:2] == [25, 25]
    assert sum(flushes) == len(drogue_records)
    assert len(flushes) <= 3
