"""The viewer's playback: a clock thread that moves the time cursor and draws, and the controls.

One ``ViewerApp`` per viser server joins the scene (viewer_scene.py) and the panel
(viewer_panel.py) over a history (viewer_history.py): a replay waits for Play and then runs at
the chosen speed-up of real time; a live run follows the solver. The camera is aimed close on
the followed object or at the whole cable.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import viser

from towflight.viz.viewer_history import History
from towflight.viz.viewer_panel import UNTHROTTLED, Panel
from towflight.viz.viewer_scene import Scene

FRAME_PERIOD_S = 1.0 / 30.0  # redraw rate of the playback thread
PLOT_PERIOD_S = 0.5  # refresh of a live run's plots


class ViewerApp:
    """The scene and panel of one viser server over a (possibly growing) history."""

    def __init__(
        self,
        server: viser.ViserServer,
        history: History,
        title: str,
        tension_range: tuple[float, float],
        live: bool,
        speed: float | None = 1.0,
    ) -> None:
        self.server = server
        self.history = history
        self.tension_range = tension_range
        self.live = live
        self.playing = live  # a live run plays as it comes; a replay waits for Play
        #: speed-up of real time; None: as fast as the solver goes (live only)
        self.speed = speed
        self.cursor_time = history.time[0] if len(history) else 0.0
        self.shown_index = -1
        self._dirty = True
        self._stop = threading.Event()
        self._watched = threading.Event()  # set while at least one client is connected
        self._last_plot_update = 0.0
        # A reference grid a little below the lowest point of the body (display z is up), so
        # it is seen from above, like the ground.
        with history.lock:
            lowest = float(np.min(history.body[: len(history), 2])) if len(history) else 0.0
            widest = max((len(c) for c in history.cable), default=2)
        self.scene = Scene(
            server,
            history.module,
            widest,
            live,
            grid_height=lowest - (100.0 if live else 20.0),
            tension_range=tension_range,
        )
        self.panel = Panel(
            server.gui,
            history,
            title,
            tension_range,
            live,
            self.playing,
            speed,
            self.cursor_time,
        )
        self._bind_controls()
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)
        self._thread = threading.Thread(target=self._loop, name="towflight-viewer", daemon=True)
        self._thread.start()

    # -- controls --------------------------------------------------------------------------

    def _bind_controls(self) -> None:
        panel = self.panel
        panel.play.on_click(self._toggle_play)
        panel.speed_choice.on_update(lambda _: self._set_speed())
        panel.slider.on_update(self._on_slider)
        panel.view.on_update(lambda _: self._on_follow())
        panel.follow.on_update(lambda _: self._on_follow())
        panel.marker_scale.on_update(
            lambda _: self.scene.set_marker_scale(float(panel.marker_scale.value))
        )
        panel.reset.on_click(lambda event: self._place_camera(event.client))

    def _toggle_play(self, _event: object = None) -> None:
        self.playing = not self.playing
        at_end = len(self.history) and self.cursor_time >= self.history.time[-1]
        if self.playing and not self.live and at_end:
            self.cursor_time = self.history.time[0]  # play again from the start
        self.panel.play.label = "Pause" if self.playing else "Play"
        self._dirty = True

    def _set_speed(self) -> None:
        value = self.panel.speed_choice.value
        self.speed = None if value == UNTHROTTLED else float(value)

    def _on_slider(self, event: viser.GuiEvent) -> None:
        if event.client is None:  # our own update from the playback loop
            return
        self.cursor_time = float(self.panel.slider.value)
        self._dirty = True

    def _on_follow(self) -> None:
        self._dirty = True
        for client in self.server.get_clients().values():
            self._place_camera(client)

    def _place_camera(self, client: viser.ClientHandle | None) -> None:
        """Aim a client's camera: close on the followed object, or at the whole cable.

        Close-up: behind and to the left of the followed object. Whole cable: from the left of
        the cable's middle, far enough to see body and aircraft together. Both look at points
        near the scene origin, which is the followed object.
        """
        if client is None:
            return
        target = np.zeros(3)
        follow = self.panel.follow.value
        if self.panel.view.value == "whole cable" and self.shown_index >= 0:
            with self.history.lock:
                k = self.shown_index
                aircraft, body = self.history.aircraft[k], self.history.body[k]
            origin = aircraft if follow == "aircraft" else body
            target = 0.5 * (aircraft + body) - origin
            span = float(np.linalg.norm(aircraft - body))
            eye = target + np.array([-0.25, 1.1, 0.3]) * max(span, 10.0)
        else:
            distance = 9.0 if follow == "body" else 60.0
            eye = np.array([-0.6, 1.0, 0.35]) * distance
        # Far enough for the trails, near enough for the body; the ratio stays moderate so the
        # depth buffer keeps its precision.
        client.camera.far = 30_000.0
        client.camera.near = 0.2
        client.camera.up_direction = (0.0, 0.0, 1.0)
        # Order matters: viser moves look_at along with a new position, so set it last.
        client.camera.position = tuple(eye)
        client.camera.look_at = tuple(target)

    def _on_connect(self, client: viser.ClientHandle) -> None:
        self._place_camera(client)
        self._dirty = True
        self._watched.set()

    def _on_disconnect(self, _client: viser.ClientHandle) -> None:
        if not self.server.get_clients():
            self._watched.clear()

    # -- playback --------------------------------------------------------------------------

    def _draw(self, k: int) -> None:
        """Put the scene and readouts at time level k."""
        level = self.history.level(k)
        origin = level.aircraft if self.panel.follow.value == "aircraft" else level.body
        self.scene.draw(level, origin)
        self.panel.show(level)
        self.shown_index = k

    def _index_at(self, t: float) -> int:
        times = self.history.time
        k = int(np.searchsorted(times, t + 1e-9, side="right")) - 1
        return min(max(k, 0), len(times) - 1)

    def _loop(self) -> None:
        last = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            elapsed, last = now - last, now
            count = len(self.history)
            if not self.server.get_clients():
                # Nobody is watching: keep the clock, draw nothing, and sleep until a client
                # connects rather than waking 30 times a second. Each wake-up makes the
                # solver's thread hand over the interpreter lock, which cost ~15 % of its
                # speed in a live run (measured); the first client to connect gets a full draw.
                if count and self.playing and not self.live:
                    speed = self.speed if self.speed is not None else 1.0
                    self.cursor_time = min(
                        self.cursor_time + elapsed * speed, self.history.time[-1]
                    )
                self._dirty = True
                self._watched.wait(timeout=1.0)
                continue
            if count:
                end = self.history.time[count - 1]
                if self.live and self.playing:
                    self.cursor_time = end  # follow the solver
                elif self.playing:
                    speed = self.speed if self.speed is not None else 1.0
                    self.cursor_time = min(self.cursor_time + elapsed * speed, end)
                    if self.cursor_time >= end:
                        self._toggle_play()
                k = self._index_at(self.cursor_time)
                if k != self.shown_index or self._dirty:
                    self._dirty = False
                    self._draw(k)
                    slider = self.panel.slider
                    if slider.max < end:
                        slider.max = end
                    slider.value = round(self.history.time[k], 6)
                if (
                    self.live
                    and now - self._last_plot_update > PLOT_PERIOD_S
                    and count > self.panel.plot_length
                ):
                    self._last_plot_update = now
                    self.panel.refresh_plots()
            self._stop.wait(FRAME_PERIOD_S)

    def finish_live(self) -> None:
        """The run is over: from now on a replay (paused, full plots)."""
        self.live = False
        self.playing = False
        self.panel.play.label = "Play"
        self.panel.refresh_plots()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def stop(self) -> None:
        self._stop.set()
        self._watched.set()  # wake the loop so that it sees the stop
        self._thread.join(timeout=2.0)
