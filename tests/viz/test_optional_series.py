"""The optional series (the winch, the wind): drawn when their columns are there, only then.

The winch's columns come from a real motor-winch run (conftest.winch_run). The wind's columns
are not yet written by the loop: a copy of the drogue run with wind columns appended (known
values, names from results/layout.py) stands in for a run through a wind field.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from rrd_content import read_recording
from test_viewer import free_port

from towflight.results import RunData, load_run, load_timeseries
from towflight.results.layout import (
    PAYOUT_SPEED,
    WINCH_COLUMNS,
    WINCH_TENSION,
    WINCH_TORQUE_LIMITED,
    WIND_AIRCRAFT_COLUMNS,
    WIND_BODY_COLUMNS,
)
from towflight.viz import rerun_log as rl
from towflight.viz.plots import write_figures
from towflight.viz.series import WINCH, WIND
from towflight.viz.series_figures import draw_group, state_intervals
from towflight.viz.viewer import LiveViewer, serve_replay
from towflight.winch.base import WinchState

ALWAYS = ["path_xy.png", "tension.png", "path_detail.png", "cable_length.png", "altitude.png"]


def _ns(seconds: np.ndarray) -> list[int]:
    return [int(round(t * 1e9)) for t in seconds]


@pytest.fixture(scope="module")
def wind_results_dir(drogue_results_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The drogue run with the wind at the aircraft and at the body appended to its columns."""
    out = tmp_path_factory.mktemp("wind") / "drogue-wind"
    shutil.copytree(drogue_results_dir, out)
    path = out / "timeseries.csv"
    lines = path.read_text(encoding="utf-8").splitlines()
    time = load_timeseries(path)["time_s"]
    values = np.column_stack(
        [5.0 + time, np.full_like(time, -2.0), 0.5 * np.sin(time)]
        + [4.0 + time, np.full_like(time, -1.5), 0.2 * np.cos(time)]
    )
    header = ",".join([lines[0], *WIND_AIRCRAFT_COLUMNS, *WIND_BODY_COLUMNS])
    rows = [
        ",".join([line, *(repr(float(v)) for v in row)])
        for line, row in zip(lines[1:], values, strict=True)
    ]
    path.write_text("\n".join([header, *rows]) + "\n", encoding="utf-8")
    return out


def test_the_winch_columns_are_the_winch_models_outputs() -> None:
    # results/layout.py spells the columns that winch/base.py writes: one list, checked here
    state = WinchState(time=0.0, payout_speed=0.0, paid_out=0.0, drum_speed=0.0,
                       motor_torque=0.0, tension=0.0)  # fmt: skip
    assert tuple(state.outputs()) == WINCH_COLUMNS


def test_state_intervals_cover_the_levels_that_are_on() -> None:
    time = np.arange(8) * 0.5
    on = np.array([1, 1, 0, 0, 1, 0, 1, 1], dtype=bool)
    # half a step either side of each run of levels, clipped at the run's ends
    assert state_intervals(time, on) == [(0.0, 0.75), (1.75, 2.25), (2.75, 3.5)]
    assert state_intervals(time, np.zeros(8, dtype=bool)) == []
    assert state_intervals(time, np.ones(8, dtype=bool)) == [(0.0, 3.5)]


def test_records_and_files_carry_the_same_winch_columns(winch_records, winch_results_dir) -> None:
    disk = load_run(winch_results_dir).extra
    memory = RunData.from_records(winch_records).extra
    for name in (*WINCH_COLUMNS, PAYOUT_SPEED):
        np.testing.assert_array_equal(memory[name], disk[name], err_msg=name)
    # the run is worth drawing: the motor reaches its torque limit for part of it, not all
    limited = disk[WINCH_TORQUE_LIMITED] > 0.5
    assert 0 < limited.sum() < limited.size


def test_motor_winch_run_gets_the_winch_figure(winch_results_dir: Path, tmp_path: Path) -> None:
    written = write_figures(winch_results_dir, tmp_path)
    assert [p.name for p in written] == ALWAYS + ["winch.png"]
    pixels = imread(written[-1])[..., :3]
    assert pixels.std() > 0.05 and pixels.shape[0] > 600
    data = load_run(winch_results_dir)
    figure = draw_group(data, WINCH)
    axes = figure.axes
    assert [a.get_ylabel() for a in axes] == [
        "payout speed u_c (m/s)",
        "drum speed (rad/s)",
        "tension at the winch (N)",
        "motor torque (N m)",
    ]
    np.testing.assert_array_equal(axes[2].lines[0].get_ydata(), data.extra[WINCH_TENSION])
    # the torque limit shaded in every panel, one band per run of limited levels
    bands = state_intervals(data.time, data.extra[WINCH_TORQUE_LIMITED] > 0.5)
    assert bands
    for axis in axes:
        spans = [p.get_x() for p in axis.patches]
        np.testing.assert_allclose(sorted(spans), [begin for begin, _ in bands])


def test_run_with_wind_gets_the_wind_figure(wind_results_dir: Path, tmp_path: Path) -> None:
    written = write_figures(wind_results_dir, tmp_path)
    assert [p.name for p in written] == ALWAYS + ["wind.png"]
    data = load_run(wind_results_dir)
    axes = draw_group(data, WIND).axes
    assert [a.get_ylabel() for a in axes] == [
        "wind x, forward (m/s)",
        "wind y, right (m/s)",
        "wind z, down (m/s)",
    ]
    for axis, aircraft, body in zip(axes, WIND_AIRCRAFT_COLUMNS, WIND_BODY_COLUMNS, strict=True):
        np.testing.assert_array_equal(axis.lines[0].get_ydata(), data.extra[aircraft])
        np.testing.assert_array_equal(axis.lines[1].get_ydata(), data.extra[body])


WINCH_ENTITIES = {
    "plots/winch/payout": PAYOUT_SPEED,
    "plots/winch/drum_speed": "winch_drum_speed_rad_s",
    "plots/winch/tension": "winch_tension_N",
    "plots/winch/torque": "winch_motor_torque_N_m",
    "plots/winch/states/slipping": "winch_slipping",
    "plots/winch/states/torque_limited": "winch_torque_limited",
    "plots/winch/states/speed_limited": "winch_speed_limited",
}


def _assert_series(content, data: RunData, entities: dict[str, str]) -> None:
    for entity, column in entities.items():
        assert entity in content, entity
        logged = content[entity]["Scalars:scalars"]
        times = _ns(data.time)
        assert sorted(t for t in logged if t >= 0) == times, entity
        np.testing.assert_allclose(
            [logged[t][0] for t in times], data.extra[column], rtol=1e-12, err_msg=entity
        )


def test_winch_series_in_the_recording(winch_records, winch_results_dir, tmp_path) -> None:
    rl.write_recording(winch_results_dir, tmp_path / "bulk.rrd")
    bulk = read_recording(tmp_path / "bulk.rrd")
    _assert_series(bulk, load_run(winch_results_dir), WINCH_ENTITIES)
    assert bulk["plots/winch/states/torque_limited"]["SeriesLines:names"][-1] == [
        "motor at its torque limit"
    ]
    # live, from the records (RunData.from_records): the same series
    live = rl.LiveRecording(tmp_path / "live.rrd", flush_every=7)
    for record in winch_records:
        live(record)
    live.close()
    streamed = read_recording(tmp_path / "live.rrd")
    _assert_series(streamed, load_run(winch_results_dir), WINCH_ENTITIES)
    assert not any(entity.startswith("plots/wind") for entity in bulk)


def test_wind_series_in_the_recording(wind_results_dir: Path, tmp_path: Path) -> None:
    rl.write_recording(wind_results_dir, tmp_path / "wind.rrd")
    content = read_recording(tmp_path / "wind.rrd")
    entities = {}
    for axis, aircraft, body in zip("xyz", WIND_AIRCRAFT_COLUMNS, WIND_BODY_COLUMNS, strict=True):
        entities[f"plots/wind/{axis}/aircraft"] = aircraft
        entities[f"plots/wind/{axis}/body"] = body
    _assert_series(content, load_run(wind_results_dir), entities)
    assert not any(entity.startswith("plots/winch") for entity in content)


def test_run_without_winch_or_wind_has_none_of_their_series(
    drogue_results_dir: Path, tmp_path: Path
) -> None:
    rl.write_recording(drogue_results_dir, tmp_path / "drogue.rrd")
    content = read_recording(tmp_path / "drogue.rrd")
    assert not any(e.startswith(("plots/winch", "plots/wind")) for e in content)
    viewer = serve_replay(drogue_results_dir, port=free_port(), block=False)
    try:
        assert viewer.app.panel.group_plots == {} and viewer.app.history.series == {}
    finally:
        viewer.stop()


def test_viewer_has_a_winch_panel(winch_records, winch_results_dir: Path) -> None:
    data = load_run(winch_results_dir)
    viewer = serve_replay(winch_results_dir, port=free_port(), block=False)
    try:
        panel = viewer.app.panel
        assert list(panel.group_plots) == ["winch"]
        charts = panel.group_plots["winch"]
        assert [chart.key for chart, _ in charts] == ["payout", "drum_speed", "tension", "torque"]
        tension = dict((chart.key, handle) for chart, handle in charts)["tension"]
        np.testing.assert_array_equal(tension.data[0], data.time)
        np.testing.assert_array_equal(tension.data[1], data.extra[WINCH_TENSION])
        limited = np.flatnonzero(data.extra[WINCH_TORQUE_LIMITED] > 0.5)
        viewer.app._draw(int(limited[0]))
        assert "motor at its torque limit: **on**" in panel.group_states["winch"].content
        viewer.app._draw(0)
        assert "motor at its torque limit: off" in panel.group_states["winch"].content
    finally:
        viewer.stop()
    # live: the records fill the same series
    live = LiveViewer(port=free_port(), speedup=None)
    try:
        for record in winch_records:
            live(record)
        for name in WINCH_COLUMNS:
            np.testing.assert_array_equal(live.history.series[name], data.extra[name], name)
    finally:
        live.stop()


def test_viewer_has_a_wind_panel(wind_results_dir: Path) -> None:
    data = load_run(wind_results_dir)
    viewer = serve_replay(wind_results_dir, port=free_port(), block=False)
    try:
        charts = viewer.app.panel.group_plots["wind"]
        assert [chart.key for chart, _ in charts] == ["x", "y", "z"]
        for (_chart, handle), aircraft, body in zip(
            charts, WIND_AIRCRAFT_COLUMNS, WIND_BODY_COLUMNS, strict=True
        ):
            np.testing.assert_array_equal(handle.data[1], data.extra[aircraft])
            np.testing.assert_array_equal(handle.data[2], data.extra[body])
        assert "winch" not in viewer.app.panel.group_plots
    finally:
        viewer.stop()
