"""The viser viewer serves its page; the live viewer takes records and holds its pace."""

from __future__ import annotations

import socket
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from towflight.results import load_run
from towflight.viz.viewer import LiveViewer, serve_replay


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url: str, timeout_s: float = 10.0) -> tuple[int, str]:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2.0) as response:
                return response.status, response.read().decode("utf-8", "replace")
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)


def test_replay_serves_its_page_on_localhost(drogue_results_dir: Path, capsys) -> None:
    port = free_port()
    viewer = serve_replay(drogue_results_dir, port=port, block=False)
    try:
        status, body = get(f"http://127.0.0.1:{port}/")
        assert status == 200
        assert "<html" in body.lower()
        assert f"http://127.0.0.1:{port}" in capsys.readouterr().out  # the URL is printed
        assert viewer.server.get_host() == "127.0.0.1"
        assert len(viewer.app.history) == load_run(drogue_results_dir).steps
    finally:
        viewer.stop()


def test_replay_draws_the_chosen_time(drogue_results_dir: Path) -> None:
    viewer = serve_replay(drogue_results_dir, port=free_port(), block=False)
    try:
        app = viewer.app
        app._draw(40)
        assert app.shown_index == 40
        # Following the body: the body is at the scene origin, the aircraft ~470 m ahead.
        assert tuple(app.scene.handles.body.position) == (0.0, 0.0, 0.0)
        assert app.scene.handles.aircraft.position[0] > 400.0
        assert "t = 4.0 s" in app.panel.time_readout.content

        def drawn_segments() -> int:
            points = app.scene.handles.cable.points
            return int(np.count_nonzero(np.linalg.norm(points[:, 1] - points[:, 0], axis=1)))

        # A fixed-size segment buffer (see _cable_handle); the spare ones have zero length.
        assert drawn_segments() == 31  # 32 nodes at step 40
        app._draw(10)
        assert drawn_segments() == 30  # 31 nodes at step 10
        assert app.scene.handles.cable.points.shape == (31, 2, 3)
    finally:
        viewer.stop()


@pytest.mark.parametrize("speedup", [None, 20.0])
def test_live_viewer_takes_records_at_the_chosen_pace(drogue_records, speedup) -> None:
    port = free_port()
    live = LiveViewer(port=port, speedup=speedup)
    try:
        live(drogue_records[0])  # starts the server (not part of the pacing)
        started = time.perf_counter()
        for record in drogue_records[1:]:
            live(record)
        elapsed = time.perf_counter() - started
        status, _ = get(f"http://127.0.0.1:{port}/")
        assert status == 200
        assert len(live.history) == len(drogue_records)
    finally:
        live.close()
    assert live.server is None  # close() stopped it
    simulated = drogue_records[-1].time - drogue_records[0].time
    if speedup is None:
        # Unthrottled: 49 appends take milliseconds; a quarter of the 20x case's 0.245 s
        # leaves room for a loaded machine.
        assert elapsed < simulated / 20.0 / 4.0
    else:
        # 4.9 s at 20x is 0.245 s at least; the upper bound only guards against a stuck loop.
        assert simulated / speedup * 0.95 <= elapsed < simulated / speedup + 5.0


def test_live_viewer_kept_open_becomes_a_replay(drogue_records) -> None:
    port = free_port()
    live = LiveViewer(port=port, speedup=None, keep_open=True)
    try:
        for record in drogue_records:
            live(record)
        live.close()
        assert live.app is not None and not live.app.live and not live.app.playing
        status, _ = get(f"http://127.0.0.1:{port}/")
        assert status == 200
    finally:
        live.stop()
