"""Static figures: files of the expected names, real pictures, the cross-track sign."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.image import imread

from towflight.results import RunData
from towflight.viz.plots import cross_track_offset, write_figures

ALWAYS = ["path_xy.png", "tension.png", "path_detail.png", "cable_length.png", "altitude.png"]


def _check_png(path: Path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    pixels = imread(path)[..., :3]
    # A figure with axes, lines and text: far from one flat colour (a blank figure has std 0;
    # the sparsest of ours, mostly white, still exceeds 0.05 on the 0..1 scale).
    assert pixels.std() > 0.05, path
    assert pixels.shape[0] > 300 and pixels.shape[1] > 600, path


def test_coupled_module_run_gets_every_figure(coupled_results_dir: Path, tmp_path: Path) -> None:
    written = write_figures(coupled_results_dir, tmp_path / "figures")
    names = [p.name for p in written]
    assert names == ALWAYS + ["body_attitude.png", "aircraft_state.png"]
    for path in written:
        assert path.parent == tmp_path / "figures"
        _check_png(path)


def test_drogue_run_gets_no_attitude_figures(drogue_results_dir: Path) -> None:
    written = write_figures(drogue_results_dir)  # default: next to the results
    assert [p.name for p in written] == ALWAYS
    assert all(p.parent == drogue_results_dir / "figures" for p in written)
    for path in written:
        _check_png(path)


def test_cross_track_offset_is_positive_to_the_right() -> None:
    steps = 20
    time = np.arange(steps) * 0.1
    aircraft = np.column_stack([150.0 * time, np.zeros(steps), np.zeros(steps)])
    side = np.where(np.arange(steps) < 10, 5.0, -3.0)  # right of the path, then left
    body = np.column_stack([150.0 * time - 100.0, side, np.full(steps, 50.0)])
    data = RunData(
        time=time,
        node_count=np.full(steps, 2),
        cable_position=np.stack([body, aircraft], axis=1),
        cable_tension=np.full((steps, 2), 1000.0),
        tension_aircraft_end=np.full(steps, 1000.0),
        tension_body_end=np.full(steps, 1000.0),
        cable_length=np.full(steps, 120.0),
        aircraft_position=aircraft,
        body_position=body,
    )
    # From step 7 on (x >= 5 m) the body, 100 m behind, is beside the path flown so far.
    offsets = cross_track_offset(data, slice(7, steps))
    np.testing.assert_allclose(offsets, side[7:], atol=1e-9)
