"""The entities of a rerun recording, their colours, and what of them does not change in time.

Entities (display frame: x forward, y left, z up; see frames.py), all on the ``sim_time``
timeline (a duration, seconds):

- ``world/cable``: the cable as one two-point strip per element, coloured by the element's mean
  tension; ``world/cable/nodes``: the nodes, coloured by their tension, carrying the tension
  values themselves (``tension_N``) for the selection panel;
- ``world/body`` (transform) with ``world/body/shape`` (a 2.8 m x 0.2 m cylinder for the module,
  oriented by its attitude; a sphere for a drogue);
- ``world/aircraft`` (transform, attitude recorded or from the velocity) with a box model;
- ``world/trails/aircraft``, ``world/trails/body``: one segment per step, drawn accumulated up to
  the time cursor by the blueprint's visible time range (linear in the run's length, unlike a
  whole polyline per step);
- ``plots/...``: the scalar series (rerun_series.py): the two end tensions, cable length, node
  count, and when present the body attitude, the aircraft's bank, airspeed and throttle, the
  winch (``plots/winch/...``) and the wind (``plots/wind/...``);
- ``legend/tension_scale``: the colour scale, an image with labelled ticks.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from towflight.viz.frames import (
    DROGUE_RADIUS_M,
    MODULE_DIAMETER_M,
    MODULE_LENGTH_M,
    tension_colors,
)

TIMELINE = "sim_time"
APPLICATION_ID = "towflight"

CABLE = "world/cable"
CABLE_NODES = "world/cable/nodes"
BODY = "world/body"
BODY_SHAPE = "world/body/shape"
AIRCRAFT = "world/aircraft"
AIRCRAFT_SHAPE = "world/aircraft/shape"
TRAIL_AIRCRAFT = "world/trails/aircraft"
TRAIL_BODY = "world/trails/body"
TENSION_AIRCRAFT = "plots/tension/aircraft_end"
TENSION_BODY = "plots/tension/body_end"
CABLE_LENGTH = "plots/cable/length"
NODE_COUNT = "plots/cable/node_count"
BODY_ROLL = "plots/body_attitude/roll"
BODY_PITCH = "plots/body_attitude/pitch"
BODY_YAW = "plots/body_attitude/yaw"
AIRCRAFT_BANK = "plots/aircraft/bank"
AIRCRAFT_AIRSPEED = "plots/aircraft/airspeed"
AIRCRAFT_THROTTLE = "plots/aircraft/throttle"
LEGEND = "legend/tension_scale"

AIRCRAFT_COLOR = (70, 160, 255)
BODY_COLOR = (255, 140, 40)
_TRAIL_AIRCRAFT_COLOR = (70, 160, 255, 200)
_TRAIL_BODY_COLOR = (255, 140, 40, 200)


def group_plot(group: str, chart: str) -> str:
    """The entity subtree of an optional group's chart, e.g. ``plots/winch/drum_speed``."""
    return f"plots/{group}/{chart}"


def group_states(group: str) -> str:
    """The entity subtree of an optional group's on/off states, e.g. ``plots/winch/states``."""
    return f"plots/{group}/states"


def _aircraft_boxes() -> rr.Boxes3D:
    """A recognisable aircraft made of four boxes (fuselage, wing, tailplane, fin), ~15 m long.

    Centred near the tow point; body axes forward-left-up, so the fin points along +z.
    """
    centers = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.3), (-6.5, 0.0, 0.5), (-6.5, 0.0, 2.0)]
    half_sizes = [(7.5, 0.9, 0.9), (1.5, 9.0, 0.15), (0.8, 3.0, 0.1), (1.0, 0.1, 1.6)]
    return rr.Boxes3D(
        centers=centers,
        half_sizes=half_sizes,
        colors=[AIRCRAFT_COLOR] * 4,
        fill_mode=rr.components.FillMode.Solid,
    )


def _legend_image(tension_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The colour bar (16 x 256 RGB) and its tick positions (2-D, pixels) and labels."""
    low, high = tension_range
    values = np.linspace(low, high, 256)
    bar = np.repeat(tension_colors(values, tension_range)[np.newaxis], 16, axis=0)
    ticks = np.linspace(low, high, 5)
    positions = np.column_stack([np.linspace(0.0, 255.0, 5), np.full(5, 22.0)])
    labels = [f"{value:,.0f} N" for value in ticks]
    return bar, positions, labels


def log_static_scene(
    rec: rr.RecordingStream, module: bool, tension_range: tuple[float, float]
) -> None:
    """What of the scene does not change in time: frame convention, shapes, line styles and
    the colour scale (the series' styles are rerun_series.py's)."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if module:
        # Cylinders3D is aligned with z; a quarter turn about y lays it along the body x axis.
        shape = rr.Cylinders3D(
            lengths=[MODULE_LENGTH_M],
            radii=[0.5 * MODULE_DIAMETER_M],
            rotation_axis_angles=[rr.RotationAxisAngle(axis=(0.0, 1.0, 0.0), degrees=90.0)],
            colors=[BODY_COLOR],
            fill_mode=rr.components.FillMode.Solid,
        )
    else:
        shape = rr.Ellipsoids3D(
            half_sizes=[(DROGUE_RADIUS_M,) * 3],
            colors=[BODY_COLOR],
            fill_mode=rr.components.FillMode.Solid,
        )
    rec.log(BODY_SHAPE, shape, static=True)
    rec.log(AIRCRAFT_SHAPE, _aircraft_boxes(), static=True)
    # Radii in UI points: the real cable (2 mm) would vanish at the kilometre scale of a view.
    rec.log(CABLE, rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(2.0)), static=True)
    rec.log(CABLE_NODES, rr.Points3D.from_fields(radii=rr.Radius.ui_points(3.0)), static=True)
    for entity, color in ((TRAIL_AIRCRAFT, _TRAIL_AIRCRAFT_COLOR), (TRAIL_BODY, _TRAIL_BODY_COLOR)):
        rec.log(
            entity,
            rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(1.5), colors=[color]),
            static=True,
        )
    bar, tick_positions, labels = _legend_image(tension_range)
    rec.log(LEGEND, rr.Image(bar), static=True)
    rec.log(
        f"{LEGEND}/ticks",
        rr.Points2D(
            tick_positions,
            labels=labels,
            show_labels=True,
            radii=rr.Radius.ui_points(2.0),
            colors=[(70, 70, 70)],
        ),
        static=True,
    )
