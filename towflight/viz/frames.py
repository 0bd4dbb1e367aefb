"""Display coordinates, attitude quaternions and tension colours, for every viewer.

The physics works in the paper's fixed frame: x along the initial heading, y to the right, z down
(NED-like). Every viewer (rerun, viser, the matplotlib figures) shows the run in one *display*
frame instead, defined here and nowhere else:

    display = (x, -y, -z):  x forward (initial heading), y to the LEFT, z UP.

This is the physics frame turned half a turn about its x axis, a proper rotation (determinant
+1), so right-handedness, lengths and angles are kept and the scene is simply seen "right side
up": altitude grows upwards and, seen from above with x to the right, a right turn (positive
yaw) is clockwise. Body axes get the same treatment (forward-right-down becomes
forward-left-up), so an attitude quaternion converts by conjugation with that half turn.

The viewers read a run as ``towflight.results.RunData`` (from the one reader, or gathered from
live records); this module only turns it into geometry.
"""

from __future__ import annotations

import math

import numpy as np

from towflight.results import RunData

#: Multiply a physics-frame vector componentwise by this to get display coordinates.
DISPLAY_FROM_PHYSICS = np.array([1.0, -1.0, -1.0])

#: The display frame's up axis (for viewers that ask for one).
DISPLAY_UP = (0.0, 0.0, 1.0)

#: Size of the paper's towed module (a finned cylinder of 31 kg); a drogue is drawn as a sphere.
MODULE_LENGTH_M = 2.8
MODULE_DIAMETER_M = 0.2
DROGUE_RADIUS_M = 0.25

#: Colour map of the cable tension (perceptually uniform, readable on dark and light backgrounds).
TENSION_COLORMAP = "plasma"


def to_display(vectors: np.ndarray) -> np.ndarray:
    """Physics-frame vectors (..., 3) to display coordinates (..., 3); a new float array."""
    return np.asarray(vectors, dtype=float) * DISPLAY_FROM_PHYSICS


def euler_to_quaternion_wxyz(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Body-to-physics-frame quaternions (..., 4) as (w, x, y, z) from 3-2-1 Euler angles, rad.

    The sequence is the paper's (and Etkin's): yaw psi about z, then pitch about the new y, then
    roll about the new x, i.e. q = q_z(yaw) q_y(pitch) q_x(roll).
    """
    if isinstance(roll, float) and isinstance(pitch, float) and isinstance(yaw, float):
        # One attitude (the live viewer, once per step): plain math is ten times faster.
        cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
        cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
        cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
        return np.array(
            [
                cy * cp * cr + sy * sp * sr,
                cy * cp * sr - sy * sp * cr,
                cy * sp * cr + sy * cp * sr,
                sy * cp * cr - cy * sp * sr,
            ]
        )
    roll, pitch, yaw = (np.asarray(a, dtype=float) * 0.5 for a in (roll, pitch, yaw))
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.stack(
        [
            cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr,
        ],
        axis=-1,
    )


def attitude_to_display_wxyz(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Display-frame attitude quaternions (..., 4), (w, x, y, z), from physics Euler angles.

    Conjugating a rotation by the half turn about x keeps w and x and negates y and z; the
    result maps forward-left-up body axes to display axes.
    """
    q = euler_to_quaternion_wxyz(roll, pitch, yaw)
    return q * np.array([1.0, 1.0, -1.0, -1.0])


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """Reorder quaternions from (w, x, y, z) (viser) to (x, y, z, w) (rerun)."""
    return np.roll(np.asarray(q, dtype=float), -1, axis=-1)


def attitude_from_velocity(
    velocity: np.ndarray,
) -> tuple[np.ndarray | float, np.ndarray | float, np.ndarray | float]:
    """Roll, pitch and yaw (rad, physics frame) of something flying along ``velocity`` (..., 3).

    Used for the aircraft marker when the run has no aircraft attitude (prescribed path): the
    nose points along the velocity, wings level. A zero velocity gives zero angles.
    """
    v = np.asarray(velocity, dtype=float)
    if v.shape == (3,):
        # One vector (the live viewer, once per step): plain math is several times faster.
        vx, vy, vz = (float(c) for c in v)
        return 0.0, math.atan2(-vz, math.hypot(vx, vy)), math.atan2(vy, vx)
    yaw = np.arctan2(v[..., 1], v[..., 0])
    pitch = np.arctan2(-v[..., 2], np.hypot(v[..., 0], v[..., 1]))
    return np.zeros_like(yaw), pitch, yaw


def aircraft_attitude(data: RunData) -> np.ndarray:
    """Aircraft roll, pitch, yaw (S, 3): recorded if present, else from its velocity."""
    if data.aircraft_attitude is not None:
        return data.aircraft_attitude
    velocity = data.aircraft_velocity
    if velocity is None:
        # No velocity columns: difference the positions (forward at the first level).
        velocity = np.gradient(data.aircraft_position, data.time, axis=0, edge_order=1)
    return np.stack(attitude_from_velocity(velocity), axis=-1)


def nice_ceil(value: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= value (value > 0)."""
    if not math.isfinite(value) or value <= 0.0:
        return 1.0
    exponent = math.floor(math.log10(value))
    for mantissa in (1.0, 2.0, 2.5, 5.0, 10.0):
        candidate = mantissa * 10.0**exponent
        if candidate >= value * (1.0 - 1e-12):
            return candidate
    return 10.0 ** (exponent + 1)


def tension_range_for(tension: np.ndarray) -> tuple[float, float]:
    """A colour scale (N) covering every finite tension given, rounded to readable numbers.

    The scale spans the data rather than starting at zero: along one cable the tension changes
    only by the cable's weight and drag, which a zero-based scale would render as one colour.
    """
    finite = np.asarray(tension, dtype=float)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return 0.0, 1.0
    low, high = float(finite.min()), float(finite.max())
    span = max(high - low, 0.02 * max(abs(high), 1.0))
    step = nice_ceil(span / 5.0)
    low_nice = math.floor(low / step) * step
    high_nice = math.ceil(high / step) * step
    if high_nice <= low_nice:
        high_nice = low_nice + step
    return max(low_nice, 0.0) if low >= 0.0 else low_nice, high_nice


def tension_range_from_first(tension: np.ndarray) -> tuple[float, float]:
    """A colour scale for a live run, where only the first time level is known.

    In the paper's manoeuvres the tension stays within about half and one and a half times its
    initial values (the retrieval of figure 7 peaks at ~1.3 times); the scale covers 0.5 times
    the initial minimum to 1.6 times the initial maximum, rounded, so later tensions rarely
    clip while the cable's colours still differ along it. Pass an explicit range when it
    matters.
    """
    finite = np.asarray(tension, dtype=float)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return 0.0, 1.0
    return tension_range_for(np.array([0.5 * finite.min(), 1.6 * finite.max()]))


_COLOR_TABLE: np.ndarray | None = None


def _color_table() -> np.ndarray:
    """256 RGB entries of the tension colour map, built once (matplotlib imported lazily)."""
    global _COLOR_TABLE
    if _COLOR_TABLE is None:
        from matplotlib import colormaps

        rgba = colormaps[TENSION_COLORMAP](np.linspace(0.0, 1.0, 256))
        _COLOR_TABLE = np.round(rgba[:, :3] * 255.0).astype(np.uint8)
    return _COLOR_TABLE


def tension_colors(tension: np.ndarray, tension_range: tuple[float, float]) -> np.ndarray:
    """RGB colours (..., 3), uint8, for tensions (...,) on the given scale (clipped at its ends).

    NaN (a padded node past the node count) gets the colour of the bottom of the scale.
    """
    low, high = tension_range
    unit = (np.asarray(tension, dtype=float) - low) / max(high - low, 1e-12)
    index = np.clip(np.nan_to_num(unit, nan=0.0) * 255.0 + 0.5, 0, 255).astype(np.intp)
    return _color_table()[index]
