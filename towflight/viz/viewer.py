"""Web viewer (viser) of a run: replay of a results directory, or live while the solver runs.

Open the printed URL in a browser. The scene (viewer_scene.py) shows the cable coloured by
tension, the body, the aircraft, both trails and a reference grid; the panel (viewer_panel.py)
has play/pause, speed, a time slider, the camera's target, a tension plot and, for a flown
aircraft, its bank, airspeed and throttle. This module starts the server: ``serve_replay`` for a
finished run, ``LiveViewer`` (an observer of the loop) for a run as it is computed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import viser

from towflight.results import StepRecord, load_run
from towflight.viz.frames import tension_range_for, tension_range_from_first
from towflight.viz.viewer_app import ViewerApp
from towflight.viz.viewer_history import History


def _print_url(server: viser.ViserServer, stream=None) -> str:
    host = server.get_host()
    shown = "127.0.0.1" if host in ("0.0.0.0", "::", "") else host
    url = f"http://{shown}:{server.get_port()}"
    print(f"towflight viewer: {url}  (Ctrl-C to stop)", file=stream or sys.stdout, flush=True)
    return url


def _serve_until_interrupted(stop: Callable[[], None]) -> None:
    """Block until Ctrl-C, then ``stop`` (also on any other way out)."""
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        stop()


class ReplayViewer:
    """A running replay: ``url``, ``server`` and ``stop()``; returned by ``serve_replay``."""

    def __init__(self, server: viser.ViserServer, app: ViewerApp, url: str) -> None:
        self.server = server
        self.app = app
        self.url = url

    def stop(self) -> None:
        """Stop the playback thread and the server."""
        self.app.stop()
        self.server.stop()


def serve_replay(
    results_dir: Path, host: str = "127.0.0.1", port: int = 8080, block: bool = True
) -> ReplayViewer:
    """Serve a finished run (a results directory) in the browser and print the URL.

    With ``block`` (the default) this returns only on Ctrl-C, after stopping the server;
    otherwise it returns the running ``ReplayViewer`` at once.
    """
    data = load_run(Path(results_dir))
    history = History()
    history.extend(data)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    app = ViewerApp(
        server,
        history,
        title=data.scenario_name,
        tension_range=tension_range_for(data.cable_tension),
        live=False,
    )
    viewer = ReplayViewer(server, app, _print_url(server))
    if block:
        _serve_until_interrupted(viewer.stop)
    return viewer


class LiveViewer:
    """Observer streaming the run to a browser while the solver computes.

    Each ``__call__`` appends the level to the viewer's history and, when ``speedup`` is given,
    sleeps as needed so that simulated time runs at most ``speedup`` times real time (the solver
    is usually much faster than real time and the motion would be a blur). The browser's Pause
    button holds the solver until Play; while paused the time slider scrubs the history.

    ``close()`` (the loop's end-of-run call) stops the server, unless ``keep_open``: then the
    viewer turns into a replay of what was computed and keeps serving, and ``serve_forever()``
    (e.g. at the end of the command) blocks until Ctrl-C. ``stop()`` always stops it.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        speedup: float | None = 1.0,
        tension_range: tuple[float, float] | None = None,
        title: str = "towflight (live)",
        keep_open: bool = False,
    ) -> None:
        self.host, self.port = host, port
        self.keep_open = keep_open
        self.speedup = speedup if speedup and speedup > 0 else None
        self.tension_range = tension_range
        self.title = title
        self.history = History()
        self.server: viser.ViserServer | None = None
        self.app: ViewerApp | None = None
        self.url: str | None = None
        self._base_wall = 0.0
        self._base_sim = 0.0
        self._base_speed: float | None = None

    def _start(self, record: StepRecord) -> None:
        self.history.append_record(record)
        if self.tension_range is None:
            self.tension_range = tension_range_from_first(record.tension)
        self.server = viser.ViserServer(host=self.host, port=self.port, verbose=False)
        self.app = ViewerApp(
            self.server,
            self.history,
            self.title,
            self.tension_range,
            live=True,
            speed=self.speedup,
        )
        self.url = _print_url(self.server)
        self._rebase()

    def __call__(self, record: StepRecord) -> None:
        """Show one more time level (blocks while paused, and to hold the chosen speed)."""
        if self.app is None:
            self._start(record)
            return
        app = self.app
        if not app.playing:
            while not app.playing and not app.stopped:
                time.sleep(0.05)
            self._rebase()  # do not rush to catch up the paused time
        self.history.append_record(record)
        if app.speed != self._base_speed:
            self._rebase()
        if app.speed:
            due = self._base_wall + (float(record.time) - self._base_sim) / app.speed
            wait = due - time.perf_counter()
            if wait > 0.0:
                time.sleep(wait)

    def _rebase(self) -> None:
        """Count the pacing from now and the last level shown (after a pause or speed change)."""
        assert self.app is not None
        self._base_wall = time.perf_counter()
        self._base_sim = self.history.time[-1]
        self._base_speed = self.app.speed

    def _finish(self) -> None:
        """The run is over: from now on the viewer is a replay (paused, full tension plot)."""
        if self.app is None or not self.app.live:
            return
        self.app.finish_live()

    def serve_forever(self) -> None:
        """After the run: keep serving (as a replay of what was computed) until Ctrl-C."""
        if self.app is None:
            return
        self._finish()
        _serve_until_interrupted(self.stop)

    def close(self) -> None:
        """End of the run: stop the server, or with ``keep_open`` switch to replay and keep it."""
        if self.keep_open:
            self._finish()
        else:
            self.stop()

    def stop(self) -> None:
        """Stop the viewer and its server."""
        if self.app is not None:
            self.app.stop()
        if self.server is not None:
            self.server.stop()
        self.app = None
        self.server = None


__all__ = ["LiveViewer", "ReplayViewer", "serve_replay"]
