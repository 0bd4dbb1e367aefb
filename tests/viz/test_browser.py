"""End to end in headless Chromium: the replay viewer renders, plays, and is photographed.

Uses the system Chromium (/usr/bin/chromium) through Playwright; ``playwright install`` is
never needed. The first launch on a machine can take tens of seconds, hence the long waits.
"""

from __future__ import annotations

import io
import re
import socket
import time
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from towflight.viz.viewer import serve_replay

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
READOUT = re.compile(r"t = (\d+\.\d) s of")

pytestmark = pytest.mark.browser


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _pixels(png: bytes) -> np.ndarray:
    return imread(io.BytesIO(png), format="png")[..., :3]


def _readout(page) -> float:
    match = READOUT.search(page.inner_text("body"))
    assert match, "no time readout on the page"
    return float(match.group(1))


def test_replay_renders_plays_and_is_photographed(drogue_results_dir: Path) -> None:
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip("no system Chromium")
    viewer = serve_replay(drogue_results_dir, port=_free_port(), block=False)
    out = REPO / "test-output"
    out.mkdir(exist_ok=True)
    try:
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
            page = browser.new_page(viewport={"width": 1400, "height": 850})
            # software WebGL on a loaded 2-core machine: a screenshot can take tens of seconds
            page.set_default_timeout(90_000)
            page.goto(viewer.url)
            canvas = page.locator("canvas").first
            canvas.wait_for(timeout=90_000)

            # The scene is drawn once the cable, body and grid show: the canvas stops being
            # one flat colour. A blank canvas has a pixel standard deviation of 0; the drawn
            # scene (white sky, grey grid lines, the coloured cable and body) is well above
            # 0.02 on the 0..1 scale, and the many distinct colours rule out a flat fill.
            deadline = time.monotonic() + 90.0
            while True:
                pixels = _pixels(canvas.screenshot())
                colours = len(np.unique((pixels * 255).astype(np.uint8).reshape(-1, 3), axis=0))
                if (pixels.std() > 0.02 and colours > 50) or time.monotonic() > deadline:
                    break
                time.sleep(1.0)
            assert pixels.std() > 0.02, f"canvas looks blank (std {pixels.std():.4f})"
            assert colours > 50, f"canvas has only {colours} colours"

            before = _readout(page)
            assert before == 0.0  # a replay opens at the start, paused
            page.get_by_role("button", name="Play").click()
            deadline = time.monotonic() + 20.0
            while _readout(page) <= before and time.monotonic() < deadline:
                time.sleep(0.2)
            after = _readout(page)
            assert after > before, "time did not advance after Play"
            assert viewer.app.playing or viewer.app.cursor_time > 0.0

            # Let it play a little further, dismiss viser's software-rendering notice, and
            # photograph the page for the README.
            time.sleep(1.5)
            viewer.app.panel.view.value = "whole cable"  # the README picture shows the whole system
            time.sleep(1.0)
            close = page.locator("button.mantine-Notification-closeButton")
            if close.count():
                close.first.click()
                time.sleep(0.5)
            shot = out / "viewer.png"
            page.screenshot(path=str(shot))
            browser.close()
        assert _pixels(shot.read_bytes()).std() > 0.02
    finally:
        viewer.stop()
