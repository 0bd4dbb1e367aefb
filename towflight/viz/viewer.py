"""Web viewer (viser) of a run: replay of a results directory, or live while the solver runs.

Open the printed URL in a browser. The scene shows the cable coloured by tension, the body (the
2.8 m module oriented by its attitude, or a sphere for a drogue), the aircraft, both trails and a
reference grid at the starting altitude; the panel has play/pause, speed, a time slider, the
camera's target, a tension plot and, for a flown aircraft, its bank, airspeed and throttle.

Positions in a run reach tens of kilometres, where the 32-bit floats of a GPU only resolve a few
millimetres and the picture jitters when zoomed in on a 2.8 m body. So the scene is drawn
*relative to the followed object* (body or aircraft), which sits at the scene origin; the grid is
shifted by whole cells so that it still appears fixed to the ground as things move over it.
Display axes are those of frames.py: x forward, y left, z up.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser
import viser.uplot

from towflight.results import RunData, StepRecord, load_run
from towflight.viz.frames import (
    DROGUE_RADIUS_M,
    MODULE_DIAMETER_M,
    MODULE_LENGTH_M,
    TENSION_COLORMAP,
    aircraft_attitude,
    attitude_from_velocity,
    attitude_to_display_wxyz,
    tension_colors,
    tension_range_for,
    tension_range_from_first,
    to_display,
)

AIRCRAFT_RGB = (70, 140, 235)
BODY_RGB = (245, 130, 30)
FRAME_PERIOD_S = 1.0 / 30.0  # redraw rate of the playback thread
MAX_TRAIL_POINTS = 2000  # trails are decimated to this many points (the line stays smooth)
GRID_CELL_M = 10.0
GRID_SECTION_M = 100.0
SPEEDS = ("0.25", "0.5", "1", "2", "5", "10", "20", "50", "100")
UNTHROTTLED = "max"


def _srgb_to_linear_table() -> np.ndarray:
    """uint8 sRGB -> uint8 linear, for the per-vertex colours of viser's line segments.

    viser 1.1 takes per-vertex line colours as linear values and converts them to sRGB when
    drawing (a single colour is taken as sRGB), which made the cable look washed out: pinkish
    instead of the colour scale's purple (checked in headless Chromium). Sending the colours
    linearised undoes that.
    """
    c = np.arange(256) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.round(linear * 255.0).astype(np.uint8)


_SRGB_TO_LINEAR = _srgb_to_linear_table()


def _box_mesh(centers: np.ndarray, half_sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of axis-aligned boxes, one mesh."""
    corners = np.array(
        [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float
    )
    # Twelve triangles over the corner numbering above (bit 2: x, bit 1: y, bit 0: z),
    # wound outwards.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    triangles = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    vertices, faces = [], []
    for k, (center, half) in enumerate(zip(centers, half_sizes, strict=True)):
        vertices.append(center + corners * half)
        faces.append(triangles + 8 * k)
    return np.concatenate(vertices), np.concatenate(faces)


def aircraft_mesh() -> tuple[np.ndarray, np.ndarray]:
    """A ~15 m aircraft of boxes (fuselage, wing, tailplane, fin), body axes forward-left-up."""
    centers = np.array([(0.0, 0.0, 0.0), (1.0, 0.0, 0.3), (-6.5, 0.0, 0.5), (-6.5, 0.0, 2.0)])
    half = np.array([(7.5, 0.9, 0.9), (1.5, 9.0, 0.15), (0.8, 3.0, 0.1), (1.0, 0.1, 1.6)])
    return _box_mesh(centers, half)


def module_mesh(segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """The towed module: a closed cylinder along body x (2.8 m x 0.2 m) with four tail fins."""
    half_length, radius = 0.5 * MODULE_LENGTH_M, 0.5 * MODULE_DIAMETER_M
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.column_stack([np.zeros(segments), radius * np.cos(angles), radius * np.sin(angles)])
    back, front = ring + [-half_length, 0, 0], ring + [half_length, 0, 0]
    caps = np.array([[-half_length, 0.0, 0.0], [half_length, 0.0, 0.0]])
    vertices = np.concatenate([back, front, caps])
    faces = []
    for i in range(segments):
        j = (i + 1) % segments
        faces += [(i, j, segments + j), (i, segments + j, segments + i)]
        faces += [(2 * segments, j, i), (2 * segments + 1, segments + i, segments + j)]
    fin_centers = np.array(
        [(-half_length + 0.2, 0.0, s * 2 * radius) for s in (-1, 1)]
        + [(-half_length + 0.2, s * 2 * radius, 0.0) for s in (-1, 1)]
    )
    fin_half = np.array([(0.2, 0.01, radius)] * 2 + [(0.2, radius, 0.01)] * 2)
    fin_vertices, fin_faces = _box_mesh(fin_centers, fin_half)
    return (
        np.concatenate([vertices, fin_vertices]),
        np.concatenate([np.array(faces), fin_faces + len(vertices)]),
    )


class _History:
    """The run so far, as growing arrays (thread-safe appends; readers take the lock)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.time: list[float] = []
        self.cable: list[np.ndarray] = []  # display coordinates, (n, 3) per level
        self.tension: list[np.ndarray] = []
        self._capacity = 0
        self.aircraft = np.empty((0, 3))  # display coordinates
        self.body = np.empty((0, 3))
        self.aircraft_wxyz = np.empty((0, 4))
        self.body_wxyz: np.ndarray | None = None
        self.tension_aircraft_end: list[float] = []
        self.tension_body_end: list[float] = []
        self.cable_length: list[float] = []
        self.bank_deg: list[float] = []
        self.airspeed: list[float] = []
        self.throttle: list[float] = []
        self.coupled = False
        self.module = False

    def __len__(self) -> int:
        return len(self.time)

    def _grow(self, needed: int) -> None:
        """Make room for ``needed`` levels in the position arrays (capacity doubles)."""
        if needed <= self._capacity:
            return
        capacity = max(needed, 2 * self._capacity, 256)
        count = len(self.time)
        for name in ("aircraft", "body", "aircraft_wxyz", "body_wxyz"):
            old = getattr(self, name)
            if old is None:
                continue
            new = np.empty((capacity, old.shape[1]))
            new[:count] = old[:count]
            setattr(self, name, new)
        self._capacity = capacity

    def extend(self, data: RunData) -> None:
        """Append the levels of ``data`` (already in arrays)."""
        display_cable = to_display(data.cable_position)
        aircraft_wxyz = attitude_to_display_wxyz(*aircraft_attitude(data).T)
        body_wxyz = (
            attitude_to_display_wxyz(*data.body_attitude.T)
            if data.body_attitude is not None
            else None
        )
        with self.lock:
            start = len(self.time)
            if start == 0:
                self.module = body_wxyz is not None
                self.coupled = data.is_coupled
                if self.module:
                    self.body_wxyz = np.empty((0, 4))
            self._grow(start + data.steps)
            stop = start + data.steps
            self.aircraft[start:stop] = to_display(data.aircraft_position)
            self.body[start:stop] = to_display(data.body_position)
            self.aircraft_wxyz[start:stop] = aircraft_wxyz
            if self.body_wxyz is not None and body_wxyz is not None:
                self.body_wxyz[start:stop] = body_wxyz
            for k in range(data.steps):
                n = int(data.node_count[k])
                self.cable.append(display_cable[k, :n])
                self.tension.append(data.cable_tension[k, :n])
            self.tension_aircraft_end.extend(data.tension_aircraft_end.tolist())
            self.tension_body_end.extend(data.tension_body_end.tolist())
            self.cable_length.extend(data.cable_length.tolist())
            if self.coupled:
                self.bank_deg.extend(np.degrees(data.aircraft_attitude[:, 0]).tolist())
                self.airspeed.extend(data.aircraft_airspeed.tolist())
                self.throttle.extend(data.aircraft_throttle.tolist())
            # Times last: a reader that sees the new length finds everything else in place.
            self.time.extend(data.time.tolist())

    def append_record(self, record: StepRecord) -> None:
        """Append one live time level.

        A per-record fast path (the loop waits for it): a handful of small array operations,
        no intermediate RunData (``extend(RunData.from_records([record]))`` costs about 20
        times as much: 1.7 ms against 74 us a level, measured on the 31-node level turn). The
        record's outputs are read as ``RunData.from_records`` reads them
        (``StepRecord.output``, ``StepRecord.attitude``).
        """
        if not self.time:
            self.extend(RunData.from_records([record]))  # the first level sets the layout
            return
        body_angles = record.attitude("body")
        aircraft_angles = record.attitude("aircraft")
        if aircraft_angles is None:
            aircraft_angles = attitude_from_velocity(record.aircraft_velocity)
        aircraft_wxyz = attitude_to_display_wxyz(*aircraft_angles)
        body_wxyz = None if body_angles is None else attitude_to_display_wxyz(*body_angles)
        cable = to_display(record.position)
        with self.lock:
            k = len(self.time)
            self._grow(k + 1)
            self.aircraft[k] = to_display(record.aircraft_position)
            self.body[k] = to_display(record.body_position)
            self.aircraft_wxyz[k] = aircraft_wxyz
            if self.body_wxyz is not None and body_wxyz is not None:
                self.body_wxyz[k] = body_wxyz
            self.cable.append(cable)
            self.tension.append(np.asarray(record.tension, dtype=float))
            self.tension_aircraft_end.append(float(record.tension[-1]))
            self.tension_body_end.append(float(record.tension[0]))
            self.cable_length.append(float(record.cable_length))
            if self.coupled:
                self.bank_deg.append(math.degrees(aircraft_angles[0]))
                self.airspeed.append(record.output("aircraft", "airspeed_m_s"))
                self.throttle.append(record.output("aircraft", "throttle"))
            self.time.append(float(record.time))


@dataclass
class _Handles:
    cable: viser.LineSegmentsHandle
    body: viser.MeshHandle
    aircraft: viser.MeshHandle
    trail_aircraft: viser.LineSegmentsHandle
    trail_body: viser.LineSegmentsHandle
    grid: viser.GridHandle


class _ViewerApp:
    """The scene and panel of one viser server over a (possibly growing) history."""

    def __init__(
        self,
        server: viser.ViserServer,
        history: _History,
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
        self._plot_length = 0
        # A reference grid a little below the lowest point of the body (display z is up), so
        # it is seen from above, like the ground.
        with history.lock:
            lowest = float(np.min(history.body[: len(history), 2])) if len(history) else 0.0
        self.grid_height = lowest - (100.0 if live else 20.0)
        server.scene.set_up_direction("+z")
        self._build_scene()
        self._build_gui(title)
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)
        self._thread = threading.Thread(target=self._loop, name="towflight-viewer", daemon=True)
        self._thread.start()

    # -- scene -----------------------------------------------------------------------------

    def _build_scene(self) -> None:
        scene = self.server.scene
        module = self.history.module
        # Two-point placeholders; replaced on the first draw.
        empty = np.zeros((1, 2, 3))
        # An infinite grid of 10 m cells and 100 m sections (a finite 20 km plane does not
        # render in viser 1.1, and coarser cells fade out before their lines are seen).
        grid = scene.add_grid(
            "/grid",
            plane="xy",
            cell_size=GRID_CELL_M,
            section_size=GRID_SECTION_M,
            cell_color=(210, 214, 222),
            section_color=(150, 160, 175),
            infinite_grid=True,
            fade_distance=3_000.0,
            shadow_opacity=0.0,
        )
        with self.history.lock:
            widest = max((len(c) for c in self.history.cable), default=2)
        # Live runs may add nodes (payout): leave room for some before a rebuild is needed.
        cable = self._cable_handle(widest - 1 + (8 if self.live else 0))
        trail_aircraft = scene.add_line_segments(
            "/trails/aircraft", points=empty, colors=AIRCRAFT_RGB, thickness=2.0
        )
        trail_body = scene.add_line_segments(
            "/trails/body", points=empty, colors=BODY_RGB, thickness=2.0
        )
        for trail in (trail_aircraft, trail_body):
            trail.thickness_units = "screen"
        vertices, faces = aircraft_mesh()
        aircraft = scene.add_mesh_simple(
            "/aircraft", vertices, faces, color=AIRCRAFT_RGB, flat_shading=True, side="double"
        )
        if module:
            vertices, faces = module_mesh()
            body = scene.add_mesh_simple(
                "/body", vertices, faces, color=BODY_RGB, flat_shading=True, side="double"
            )
        else:
            sphere = scene.add_icosphere("/body", radius=DROGUE_RADIUS_M, color=BODY_RGB)
            body = sphere  # type: ignore[assignment]
        scene.add_label("/aircraft/label", "aircraft", position=(0.0, 0.0, 4.0))
        scene.add_label("/body/label", "towed body", position=(0.0, 0.0, 0.6))
        self.handles = _Handles(cable, body, aircraft, trail_aircraft, trail_body, grid)

    def _cable_handle(self, capacity: int) -> viser.LineSegmentsHandle:
        """A cable of ``capacity`` segments (fewer are drawn by collapsing the spare ones).

        viser 1.1 does not apply new per-vertex colours to line segments whose count changed
        since they were created (the line turns grey; checked in headless Chromium), so the
        segment count stays fixed and a node count above it gets a new object.
        """
        self._cable_capacity = max(int(capacity), 1)
        handle = self.server.scene.add_line_segments(
            f"/cable_{self._cable_capacity}",
            points=np.zeros((self._cable_capacity, 2, 3)),
            colors=np.zeros((self._cable_capacity, 2, 3), dtype=np.uint8),
            thickness=3.0,
        )
        handle.thickness_units = "screen"
        return handle

    def _trail_segments(self, points: np.ndarray, origin: np.ndarray) -> np.ndarray:
        stride = max(1, int(np.ceil(len(points) / MAX_TRAIL_POINTS)))
        sampled = points[::stride]
        if len(points) and (len(points) - 1) % stride:
            sampled = np.concatenate([sampled, points[-1:]])
        if len(sampled) < 2:
            sampled = np.concatenate([sampled, sampled])[:2]
        sampled = sampled - origin
        return np.stack([sampled[:-1], sampled[1:]], axis=1)

    def _draw(self, k: int) -> None:
        """Put the scene and readouts at time level k."""
        h = self.history
        with h.lock:
            nodes = h.cable[k]
            tension = h.tension[k]
            aircraft, body = h.aircraft[k].copy(), h.body[k].copy()
            aircraft_wxyz = h.aircraft_wxyz[k].copy()
            body_wxyz = None if h.body_wxyz is None else h.body_wxyz[k].copy()
            aircraft_trail = h.aircraft[: k + 1].copy()
            body_trail = h.body[: k + 1].copy()
            t = h.time[k]
            tension_ends = (h.tension_aircraft_end[k], h.tension_body_end[k])
            length = h.cable_length[k]
            coupled = (h.bank_deg[k], h.airspeed[k], h.throttle[k]) if h.coupled else None
        origin = aircraft if self.follow.value == "aircraft" else body
        colors = tension_colors(tension, self.tension_range)
        if len(nodes) - 1 > self._cable_capacity:
            self.handles.cable.remove()
            self.handles.cable = self._cable_handle(len(nodes) - 1 + 8)
        # Spare segments collapse onto the tow point (node -1), where they draw nothing.
        spare = self._cable_capacity + 1 - len(nodes)
        padded = np.concatenate([nodes, np.repeat(nodes[-1:], spare, axis=0)])
        padded_colors = np.concatenate([colors, np.repeat(colors[-1:], spare, axis=0)])
        segments = np.stack([padded[:-1], padded[1:]], axis=1) - origin
        segment_colors = _SRGB_TO_LINEAR[np.stack([padded_colors[:-1], padded_colors[1:]], axis=1)]
        # The grid moves by whole cells only, so it looks fixed to the ground.
        snapped = np.round(origin[:2] / GRID_SECTION_M) * GRID_SECTION_M - origin[:2]
        with self.server.atomic():
            self.handles.cable.points = segments
            self.handles.cable.colors = segment_colors
            self.handles.aircraft.position = aircraft - origin
            self.handles.aircraft.wxyz = aircraft_wxyz
            self.handles.body.position = body - origin
            if body_wxyz is not None:
                self.handles.body.wxyz = body_wxyz
            self.handles.trail_aircraft.points = self._trail_segments(aircraft_trail, origin)
            self.handles.trail_body.points = self._trail_segments(body_trail, origin)
            self.handles.grid.position = (snapped[0], snapped[1], self.grid_height - origin[2])
        self.time_readout.content = (
            f"**t = {t:.1f} s** of {self.history.time[-1]:.1f} s  \n"
            f"tension: aircraft end {tension_ends[0]:,.0f} N, body end {tension_ends[1]:,.0f} N"
            f"  \ncable length {length:,.1f} m, {len(nodes)} nodes"
        )
        if coupled is not None:
            self.bank.value = round(coupled[0], 2)
            self.airspeed.value = round(coupled[1], 2)
            self.throttle.value = float(np.clip(100.0 * coupled[2], 0.0, 100.0))
        self.shown_index = k

    # -- panel -----------------------------------------------------------------------------

    def _build_gui(self, title: str) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large", dark_mode=False)
        gui.add_markdown(f"### {title}")
        with gui.add_folder("Playback"):
            self.play = gui.add_button("Pause" if self.playing else "Play", icon=None)
            self.play.on_click(self._toggle_play)
            options = list(SPEEDS) + ([UNTHROTTLED] if self.live else [])
            initial = _speed_label(self.speed)
            if initial not in options:
                options.append(initial)
            self.speed_choice = gui.add_dropdown(
                "Speed (x real time)", options, initial_value=initial
            )
            self.speed_choice.on_update(lambda _: self._set_speed())
            end = max(self.history.time[-1], 1e-3) if len(self.history) else 1.0
            step = self._time_step()
            self.slider = gui.add_slider(
                "Time (s)",
                min=self.history.time[0] if len(self.history) else 0.0,
                max=end,
                step=step,
                initial_value=self.cursor_time,
            )
            self.slider.on_update(self._on_slider)
            self.time_readout = gui.add_markdown("t = 0.0 s")
        with gui.add_folder("Camera"):
            self.follow = gui.add_dropdown("Follow", ("body", "aircraft"), initial_value="body")
            self.view = gui.add_dropdown(
                "View", ("close-up", "whole cable"), initial_value="close-up"
            )
            self.view.on_update(lambda _: self._on_follow())
            self.follow.on_update(lambda _: self._on_follow())
            self.marker_scale = gui.add_slider(
                "Enlarge body, aircraft",
                min=1.0,
                max=50.0,
                step=1.0,
                initial_value=1.0,
                hint="1 = true size (the module is 2.8 m long, the cable 2 mm thick)",
            )
            self.marker_scale.on_update(lambda _: self._on_marker_scale())
            reset = gui.add_button("Reset view")
            reset.on_click(lambda event: self._place_camera(event.client))
        with gui.add_folder("Cable tension"):
            low, high = self.tension_range
            gui.add_html(self._colour_bar_html(low, high))
            self.plot = gui.add_uplot(
                data=self._plot_data(),
                series=(
                    viser.uplot.Series(label="t (s)"),
                    viser.uplot.Series(label="aircraft end (N)", stroke="#1f5fbf", width=2),
                    viser.uplot.Series(
                        label="body end (N)", stroke="#e0701a", width=2, dash=(6.0, 4.0)
                    ),
                ),
                title="Tension at the ends",
                scales={"x": viser.uplot.Scale(time=False)},
                aspect=1.6,
            )
        self.bank = self.airspeed = self.throttle = None  # type: ignore[assignment]
        if self.history.coupled:
            with gui.add_folder("Aircraft"):
                self.bank = gui.add_number("Bank (deg)", 0.0, disabled=True)
                self.airspeed = gui.add_number("Airspeed (m/s)", 0.0, disabled=True)
                self.throttle = gui.add_slider(
                    "Throttle (%)",
                    min=0.0,
                    max=100.0,
                    step=0.1,
                    initial_value=0.0,
                    disabled=True,
                )

    @staticmethod
    def _colour_bar_html(low: float, high: float) -> str:
        from matplotlib import colormaps

        stops = ", ".join(
            "rgb({:.0f},{:.0f},{:.0f}) {:.0f}%".format(*(255 * np.array(c[:3])), 100 * f)
            for f, c in ((f, colormaps[TENSION_COLORMAP](f)) for f in np.linspace(0, 1, 9))
        )
        return (
            '<div style="padding:0 0.75em;font-size:0.8em">'
            f'<div style="height:12px;border-radius:3px;background:linear-gradient(90deg,{stops})">'
            '</div><div style="display:flex;justify-content:space-between">'
            f"<span>{low:,.0f} N</span><span>cable colour</span><span>{high:,.0f} N</span>"
            "</div></div>"
        )

    def _time_step(self) -> float:
        times = self.history.time
        return float(times[1] - times[0]) if len(times) > 1 else 0.1

    def _plot_data(self) -> tuple[np.ndarray, ...]:
        h = self.history
        with h.lock:
            n = len(h.time)
            stride = max(1, int(np.ceil(n / 2000)))  # uPlot is fast, but keep messages small
            data = (
                np.array(h.time[:n:stride]),
                np.array(h.tension_aircraft_end[:n:stride]),
                np.array(h.tension_body_end[:n:stride]),
            )
        self._plot_length = n
        return data

    def _toggle_play(self, _event: object = None) -> None:
        self.playing = not self.playing
        at_end = len(self.history) and self.cursor_time >= self.history.time[-1]
        if self.playing and not self.live and at_end:
            self.cursor_time = self.history.time[0]  # play again from the start
        self.play.label = "Pause" if self.playing else "Play"
        self._dirty = True

    def _set_speed(self) -> None:
        value = self.speed_choice.value
        self.speed = None if value == UNTHROTTLED else float(value)

    def _on_slider(self, event: viser.GuiEvent) -> None:
        if event.client is None:  # our own update from the playback loop
            return
        self.cursor_time = float(self.slider.value)
        self._dirty = True

    def _on_marker_scale(self) -> None:
        scale = float(self.marker_scale.value)
        self.handles.body.scale = scale
        self.handles.aircraft.scale = scale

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
        if self.view.value == "whole cable" and self.shown_index >= 0:
            with self.history.lock:
                k = self.shown_index
                aircraft, body = self.history.aircraft[k], self.history.body[k]
            origin = aircraft if self.follow.value == "aircraft" else body
            target = 0.5 * (aircraft + body) - origin
            span = float(np.linalg.norm(aircraft - body))
            eye = target + np.array([-0.25, 1.1, 0.3]) * max(span, 10.0)
        else:
            distance = 9.0 if self.follow.value == "body" else 60.0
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
                    if self.slider.max < end:
                        self.slider.max = end
                    self.slider.value = round(self.history.time[k], 6)
                if self.live and now - self._last_plot_update > 0.5 and count > self._plot_length:
                    self._last_plot_update = now
                    self.plot.data = self._plot_data()
            self._stop.wait(FRAME_PERIOD_S)

    def stop(self) -> None:
        self._stop.set()
        self._watched.set()  # wake the loop so that it sees the stop
        self._thread.join(timeout=2.0)


def _speed_label(speed: float | None) -> str:
    """The dropdown text of a speed-up ("max" for unthrottled)."""
    return UNTHROTTLED if speed is None else f"{speed:g}"


def _print_url(server: viser.ViserServer, stream=None) -> str:
    host = server.get_host()
    shown = "127.0.0.1" if host in ("0.0.0.0", "::", "") else host
    url = f"http://{shown}:{server.get_port()}"
    print(f"towflight viewer: {url}  (Ctrl-C to stop)", file=stream or sys.stdout, flush=True)
    return url


class ReplayViewer:
    """A running replay: ``url``, ``server`` and ``stop()``; returned by ``serve_replay``."""

    def __init__(self, server: viser.ViserServer, app: _ViewerApp, url: str) -> None:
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
    history = _History()
    history.extend(data)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    app = _ViewerApp(
        server,
        history,
        title=data.scenario_name,
        tension_range=tension_range_for(data.cable_tension),
        live=False,
    )
    viewer = ReplayViewer(server, app, _print_url(server))
    if block:
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
        finally:
            viewer.stop()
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
        self.history = _History()
        self.server: viser.ViserServer | None = None
        self.app: _ViewerApp | None = None
        self.url: str | None = None
        self._base_wall = 0.0
        self._base_sim = 0.0
        self._base_speed: float | None = None

    def _start(self, record: StepRecord) -> None:
        self.history.append_record(record)
        if self.tension_range is None:
            self.tension_range = tension_range_from_first(record.tension)
        self.server = viser.ViserServer(host=self.host, port=self.port, verbose=False)
        self.app = _ViewerApp(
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
            while not app.playing and not app._stop.is_set():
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
        self.app.live = False
        self.app.playing = False
        self.app.play.label = "Play"
        self.app.plot.data = self.app._plot_data()

    def serve_forever(self) -> None:
        """After the run: keep serving (as a replay of what was computed) until Ctrl-C."""
        if self.app is None:
            return
        self._finish()
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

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
