"""The viewer's 3-D scene: its shapes, its objects, and drawing one time level.

The scene shows the cable coloured by tension, the body (the 2.8 m module oriented by its
attitude, or a sphere for a drogue), the aircraft, both trails and a reference grid at the
starting altitude.

Positions in a run reach tens of kilometres, where the 32-bit floats of a GPU only resolve a few
millimetres and the picture jitters when zoomed in on a 2.8 m body. So the scene is drawn
*relative to the followed object* (body or aircraft), which sits at the scene origin; the grid is
shifted by whole cells so that it still appears fixed to the ground as things move over it.
Display axes are those of frames.py: x forward, y left, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from towflight.viz.frames import (
    DROGUE_RADIUS_M,
    MODULE_DIAMETER_M,
    MODULE_LENGTH_M,
    tension_colors,
)
from towflight.viz.viewer_history import Level

AIRCRAFT_RGB = (70, 140, 235)
BODY_RGB = (245, 130, 30)
MAX_TRAIL_POINTS = 2000  # trails are decimated to this many points (the line stays smooth)
GRID_CELL_M = 10.0
GRID_SECTION_M = 100.0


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


def trail_segments(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """A trail (k, 3) as at most MAX_TRAIL_POINTS - 1 segments relative to ``origin``."""
    stride = max(1, int(np.ceil(len(points) / MAX_TRAIL_POINTS)))
    sampled = points[::stride]
    if len(points) and (len(points) - 1) % stride:
        sampled = np.concatenate([sampled, points[-1:]])
    if len(sampled) < 2:
        sampled = np.concatenate([sampled, sampled])[:2]
    sampled = sampled - origin
    return np.stack([sampled[:-1], sampled[1:]], axis=1)


@dataclass
class SceneHandles:
    cable: viser.LineSegmentsHandle
    body: viser.MeshHandle
    aircraft: viser.MeshHandle
    trail_aircraft: viser.LineSegmentsHandle
    trail_body: viser.LineSegmentsHandle
    grid: viser.GridHandle


class Scene:
    """The scene's objects on one viser server, drawn one level at a time (``draw``)."""

    def __init__(
        self,
        server: viser.ViserServer,
        module: bool,
        widest: int,
        live: bool,
        grid_height: float,
        tension_range: tuple[float, float],
    ) -> None:
        """``widest``: the largest node count so far; ``grid_height``: display z of the grid."""
        self.server = server
        self.grid_height = grid_height
        self.tension_range = tension_range
        scene = server.scene
        scene.set_up_direction("+z")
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
        # Live runs may add nodes (payout): leave room for some before a rebuild is needed.
        cable = self._cable_handle(widest - 1 + (8 if live else 0))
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
        self.handles = SceneHandles(cable, body, aircraft, trail_aircraft, trail_body, grid)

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

    def set_marker_scale(self, scale: float) -> None:
        """Enlarge the body and the aircraft (1 = true size)."""
        self.handles.body.scale = scale
        self.handles.aircraft.scale = scale

    def draw(self, level: Level, origin: np.ndarray) -> None:
        """Put the scene at ``level``, drawn relative to ``origin`` (display coordinates)."""
        nodes = level.nodes
        colors = tension_colors(level.tension, self.tension_range)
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
            self.handles.aircraft.position = level.aircraft - origin
            self.handles.aircraft.wxyz = level.aircraft_wxyz
            self.handles.body.position = level.body - origin
            if level.body_wxyz is not None:
                self.handles.body.wxyz = level.body_wxyz
            self.handles.trail_aircraft.points = trail_segments(level.aircraft_trail, origin)
            self.handles.trail_body.points = trail_segments(level.body_trail, origin)
            self.handles.grid.position = (snapped[0], snapped[1], self.grid_height - origin[2])
