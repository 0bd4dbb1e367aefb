"""The one place where JSBSim's units and frames meet the project's SI fixed frame.

JSBSim works in feet, pounds force, slugs, inches (structural frame) and degrees; towflight works
in SI units in the fixed frame of the paper (origin at the aircraft at t = 0, x along the initial
heading, y right, z down). The constants are those of /work/shared/reference/jsbsim-notes.md
(international foot and inch, pound force of standard gravity).

Frames used here:
- ECEF: JSBSim's earth-centred, earth-fixed frame (WGS84), ``position/ecef-x|y|z-ft``.
- Local NED at a point: north, east, down about the WGS84 ellipsoid normal, built from the
  *geodetic* latitude. JSBSim 1.3.3 uses this local frame for its NED velocities, its Euler angles
  and its external forces in frame LOCAL (checked: its NED velocity equals the geodetic rotation of
  its ECEF velocity to 1e-13 ft/s at 45 deg latitude; the geocentric one is off by 1.4 ft/s).
- Fixed frame: the local NED axes of the start point, origin at a chosen ECEF point (the tow point
  at t = 0). With the start heading north, x is the initial heading. Positions are the ECEF offset
  rotated into those axes, so the earth's curvature is handled exactly: a point 2 km away at the
  same height has a small positive z (the surface falls away below the start's horizontal).
- Structural frame of a JSBSim model: x aft, y right, z up, inches, arbitrary origin.
- Body axes: x forward, y right, z down, origin at the centre of gravity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable

METRES_PER_FOOT = 0.3048
NEWTONS_PER_POUND_FORCE = 4.4482216
KILOGRAMS_PER_SLUG = 14.5939
METRES_PER_INCH = 0.0254


def metres_to_feet(value: float | np.ndarray) -> float | np.ndarray:
    """Length or speed: m (or m/s) to ft (or ft/s)."""
    return value / METRES_PER_FOOT


def newtons_to_pounds(value: float | np.ndarray) -> float | np.ndarray:
    """Force: N to lbf."""
    return value / NEWTONS_PER_POUND_FORCE


def slugs_to_kilograms(value: float | np.ndarray) -> float | np.ndarray:
    """Mass: slug to kg."""
    return value * KILOGRAMS_PER_SLUG


def ecef_to_ned_matrix(latitude_geodetic_rad: float, longitude_rad: float) -> np.ndarray:
    """Rotation taking ECEF components to local north-east-down components at a point.

    Rows are the north, east and down unit vectors expressed in ECEF (down along minus the
    ellipsoid normal, hence the geodetic latitude). The transpose takes NED to ECEF.
    """
    return np.array(ecef_to_ned_rows(latitude_geodetic_rad, longitude_rad)).reshape(3, 3)


@register_jitable
def ecef_to_ned_rows(
    latitude_geodetic_rad: float, longitude_rad: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The nine entries of ``ecef_to_ned_matrix`` row by row, as plain floats (the tow point's
    state is computed on floats once a cable step, where 3x3 numpy arrays cost more than the
    arithmetic; compiled code may call it too, ``register_jitable``)."""
    sin_lat, cos_lat = math.sin(latitude_geodetic_rad), math.cos(latitude_geodetic_rad)
    sin_lon, cos_lon = math.sin(longitude_rad), math.cos(longitude_rad)
    return (
        -sin_lat * cos_lon,
        -sin_lat * sin_lon,
        cos_lat,
        -sin_lon,
        cos_lon,
        0.0,
        -cos_lat * cos_lon,
        -cos_lat * sin_lon,
        -sin_lat,
    )


def structural_offset_to_body(
    point_in: np.ndarray | tuple[float, float, float],
    cg_in: np.ndarray | tuple[float, float, float],
) -> np.ndarray:
    """Vector from the CG to a point, body axes, m, from structural-frame coordinates in inches.

    The structural frame has x aft and z up, body axes x forward and z down: x and z flip sign.
    """
    d = (np.asarray(point_in, dtype=float) - np.asarray(cg_in, dtype=float)) * METRES_PER_INCH
    return np.array([-d[0], d[1], -d[2]])


def body_offset_to_structural(
    offset_body_m: np.ndarray | tuple[float, float, float],
    cg_in: np.ndarray | tuple[float, float, float],
) -> np.ndarray:
    """Structural-frame coordinates (in) of the point ``offset_body_m`` (body axes) from the CG."""
    r = np.asarray(offset_body_m, dtype=float) / METRES_PER_INCH
    return np.asarray(cg_in, dtype=float) + np.array([-r[0], r[1], -r[2]])


@dataclass(frozen=True)
class FixedFrame:
    """The project's fixed frame, anchored to the earth at the start of a run.

    Attributes:
        origin_ecef_m: ECEF position of the origin (the tow point at t = 0), m.
        latitude_geodetic_rad, longitude_rad: where the start's local NED axes are taken.
    """

    origin_ecef_m: np.ndarray
    latitude_geodetic_rad: float
    longitude_rad: float

    @property
    def ecef_to_fixed(self) -> np.ndarray:
        """Rotation taking ECEF components to fixed-frame components."""
        return ecef_to_ned_matrix(self.latitude_geodetic_rad, self.longitude_rad)

    def position_from_ecef(self, point_ecef_m: np.ndarray) -> np.ndarray:
        """Fixed-frame position, m, of a point given in ECEF, m."""
        return self.ecef_to_fixed @ (np.asarray(point_ecef_m, dtype=float) - self.origin_ecef_m)

    def position_to_ecef(self, point_fixed_m: np.ndarray) -> np.ndarray:
        """ECEF position, m, of a point given in the fixed frame, m."""
        return self.origin_ecef_m + self.ecef_to_fixed.T @ np.asarray(point_fixed_m, dtype=float)

    def vector_from_ecef(self, vector_ecef: np.ndarray) -> np.ndarray:
        """Fixed-frame components of a free vector (velocity, force) given in ECEF."""
        return self.ecef_to_fixed @ np.asarray(vector_ecef, dtype=float)

    def vector_to_local_ned(
        self, vector_fixed: np.ndarray, latitude_geodetic_rad: float, longitude_rad: float
    ) -> np.ndarray:
        """Components in the local NED axes at another point of a vector given in the fixed frame.

        Far from the start the local vertical tilts (1 mrad per 6.4 km): JSBSim's LOCAL frame is
        the local NED at the aircraft, so the cable force is rotated into it.
        """
        to_ecef = self.ecef_to_fixed.T @ np.asarray(vector_fixed, dtype=float)
        return ecef_to_ned_matrix(latitude_geodetic_rad, longitude_rad) @ to_ecef
