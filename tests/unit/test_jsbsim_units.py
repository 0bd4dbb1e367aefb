"""JSBSim unit and frame conversions: constants, round trips, the fixed frame from ECEF."""

import math

import numpy as np
import pytest

from towflight.towpoint import jsbsim_units as units

# WGS84, written out here so the ECEF positions below are computed independently of the module
WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3

RNG = np.random.default_rng(7)


def _geodetic_to_ecef(lat_rad: float, lon_rad: float, height_m: float) -> np.ndarray:
    """ECEF position of a geodetic point (standard closed form)."""
    n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * math.sin(lat_rad) ** 2)
    return np.array(
        [
            (n + height_m) * math.cos(lat_rad) * math.cos(lon_rad),
            (n + height_m) * math.cos(lat_rad) * math.sin(lon_rad),
            (n * (1.0 - WGS84_E2) + height_m) * math.sin(lat_rad),
        ]
    )


def test_constants_are_the_defined_values() -> None:
    # exact definitions (international foot and inch, lbf of standard gravity, slug): a typo in
    # any constant shows here at the 1e-9 level
    assert math.isclose(units.METRES_PER_FOOT, 0.3048, rel_tol=1e-12)
    assert math.isclose(12.0 * units.METRES_PER_INCH, units.METRES_PER_FOOT, rel_tol=1e-12)
    assert math.isclose(units.NEWTONS_PER_POUND_FORCE, 0.45359237 * 9.80665, rel_tol=1e-7)
    # slug = lbf s^2 / ft, so its kg value follows from the other two constants
    assert math.isclose(units.KILOGRAMS_PER_SLUG, 4.4482216 / 0.3048, rel_tol=1e-5)


def test_the_converters_in_use() -> None:
    values = RNG.normal(scale=1e4, size=50)
    # each is one multiplication or division by its constant: exact to a few ulps
    np.testing.assert_allclose(units.metres_to_feet(values) * 0.3048, values, rtol=1e-14)
    np.testing.assert_allclose(
        units.newtons_to_pounds(values) * units.NEWTONS_PER_POUND_FORCE, values, rtol=1e-14
    )
    np.testing.assert_allclose(
        units.slugs_to_kilograms(values) / units.KILOGRAMS_PER_SLUG, values, rtol=1e-14
    )


def test_ned_axes_at_equator_and_greenwich() -> None:
    # at latitude 0, longitude 0: north is ECEF +z, east is +y, down is -x
    matrix = units.ecef_to_ned_matrix(0.0, 0.0)
    np.testing.assert_allclose(matrix, [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)


def test_ned_matrix_is_a_rotation_with_down_along_the_ellipsoid_normal() -> None:
    lat, lon = math.radians(45.0), math.radians(20.0)
    matrix = units.ecef_to_ned_matrix(lat, lon)
    np.testing.assert_allclose(matrix @ matrix.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(matrix) == pytest.approx(1.0, abs=1e-15)
    # raising a point by 100 m along the geodetic normal moves it 100 m up in its own NED frame
    offset = _geodetic_to_ecef(lat, lon, 100.0) - _geodetic_to_ecef(lat, lon, 0.0)
    np.testing.assert_allclose(matrix @ offset, [0.0, 0.0, -100.0], atol=1e-8)


def test_fixed_frame_of_a_known_ecef_offset() -> None:
    origin = _geodetic_to_ecef(0.0, 0.0, 3000.0)
    frame = units.FixedFrame(origin, 0.0, 0.0)
    # from the table above: ECEF (dx, dy, dz) is (north, east, down) = (dz, dy, -dx)
    point = origin + np.array([-50.0, 100.0, 250.0])
    np.testing.assert_allclose(frame.position_from_ecef(point), [250.0, 100.0, 50.0], atol=1e-9)
    np.testing.assert_allclose(frame.position_to_ecef([250.0, 100.0, 50.0]), point, atol=1e-9)
    np.testing.assert_allclose(frame.position_from_ecef(origin), 0.0, atol=1e-12)


def test_fixed_frame_sees_the_earth_curve_away() -> None:
    # a point 0.02 deg north (2.2 km) at the same height lies below the start's horizontal by
    # d^2 / (2 (M + h)), M the meridian radius of curvature: about 0.39 m. A flat-earth
    # conversion (latitude difference times a radius) would give 0 and fail by that much.
    lat0, lon0, height = math.radians(45.0), math.radians(20.0), 3000.0
    frame = units.FixedFrame(_geodetic_to_ecef(lat0, lon0, height), lat0, lon0)
    lat1 = lat0 + math.radians(0.02)
    position = frame.position_from_ecef(_geodetic_to_ecef(lat1, lon0, height))
    meridian = WGS84_A * (1 - WGS84_E2) / (1 - WGS84_E2 * math.sin(lat0) ** 2) ** 1.5
    arc = (meridian + height) * math.radians(0.02)
    assert position[1] == pytest.approx(0.0, abs=1e-6)
    # M grows by 22 m over these 2.2 km at 45 deg, so the arc with M at the start is short by
    # about 4 mm; the drop is insensitive to that (1e-6 relative) and is checked to 1 mm
    assert position[0] == pytest.approx(arc, abs=1e-2)
    assert position[2] == pytest.approx(arc**2 / (2 * (meridian + height)), abs=1e-3)
    assert position[2] > 0.3


def test_vector_to_local_ned_tilts_with_distance() -> None:
    frame = units.FixedFrame(_geodetic_to_ecef(0.0, 0.0, 0.0), 0.0, 0.0)
    force = np.array([-1000.0, 0.0, 500.0])
    # at the start point the two frames coincide
    np.testing.assert_allclose(frame.vector_to_local_ned(force, 0.0, 0.0), force, atol=1e-12)
    # 0.1 deg north the local axes are pitched by 0.1 deg about east: the force's length is kept,
    # its direction turns by that angle (sign: the local north leans down, towards the old z)
    tilt = math.radians(0.1)
    local = frame.vector_to_local_ned(force, tilt, 0.0)
    assert np.linalg.norm(local) == pytest.approx(np.linalg.norm(force), rel=1e-12)
    # local north = (cos, 0, sin) and local down = (-sin, 0, cos) in the start's axes
    expected = [
        force[0] * math.cos(tilt) + force[2] * math.sin(tilt),
        0.0,
        -force[0] * math.sin(tilt) + force[2] * math.cos(tilt),
    ]
    np.testing.assert_allclose(local, expected, atol=1e-9)


def test_structural_offsets() -> None:
    cg = (290.0, 0.0, -8.0)
    # a tail point 285 in aft of the CG and 16 in above it: 7.239 m behind, 0.4064 m up
    offset = units.structural_offset_to_body((575.0, 0.0, 8.0), cg)
    np.testing.assert_allclose(offset, [-7.239, 0.0, -0.4064], atol=1e-12)
    # y (right) keeps its sign
    assert units.structural_offset_to_body((290.0, 10.0, -8.0), cg)[1] == pytest.approx(0.254)
    np.testing.assert_allclose(
        units.body_offset_to_structural(offset, cg), [575.0, 0.0, 8.0], atol=1e-10
    )
