"""The tow point's motion on floats (towpoint/jsbsim_flight.py) against the same rigid-body
kinematics written with matrices: the offset rotated body -> local NED -> ECEF, and the
velocity v_cg + C (omega x r)."""

from __future__ import annotations

import math

import numpy as np

from towflight.rotation import body_to_fixed
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.jsbsim_flight import tow_point_motion
from towflight.towpoint.jsbsim_nodes import PropertyNodes


def test_tow_point_motion_is_the_rigid_body_kinematics() -> None:
    rng = np.random.default_rng(7)
    ft = units.METRES_PER_FOOT
    for _ in range(500):
        lat, lon = rng.uniform(-1.5, 1.5), rng.uniform(-math.pi, math.pi)
        psi, theta, phi = rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)
        cg_ft = rng.normal(size=3) * 1.2e7  # about the earth's radius
        v_north, v_east, v_down = rng.normal(size=3) * 500.0
        rates = rng.normal(size=3) * 0.5
        r_body = rng.normal(size=3) * 5.0
        state = dict.fromkeys(PropertyNodes.STATE, 0.0)
        state.update(
            {
                "position/lat-geod-rad": lat,
                "position/long-gc-rad": lon,
                "attitude/psi-rad": psi,
                "attitude/theta-rad": theta,
                "position/ecef-x-ft": cg_ft[0],
                "position/ecef-y-ft": cg_ft[1],
                "position/ecef-z-ft": cg_ft[2],
            }
        )
        measurement = dict.fromkeys(PropertyNodes.MEASUREMENT, 0.0)
        measurement.update(
            {
                "velocities/v-down-fps": v_down,
                "velocities/v-east-fps": v_east,
                "velocities/v-north-fps": v_north,
                "attitude/phi-rad": phi,
                "velocities/p-rad_sec": rates[0],
                "velocities/q-rad_sec": rates[1],
                "velocities/r-rad_sec": rates[2],
            }
        )
        point, down, velocity = tow_point_motion(
            list(state.values()), list(measurement.values()), tuple(r_body)
        )
        body_to_ned = body_to_fixed(psi, theta, phi)
        ned_to_ecef = units.ecef_to_ned_matrix(lat, lon).T
        offset_ned = body_to_ned @ r_body
        np.testing.assert_allclose(point, ft * cg_ft + ned_to_ecef @ offset_ned, rtol=0, atol=1e-8)
        assert math.isclose(down, offset_ned[2], abs_tol=1e-13)
        v_cg = ft * np.array([v_north, v_east, v_down])
        expected = v_cg + body_to_ned @ np.cross(rates, r_body)
        np.testing.assert_allclose(velocity, expected, rtol=0, atol=1e-12)
        # a rigid offset: the point stays |r| from the CG
        assert math.isclose(
            float(np.linalg.norm(np.array(point) - ft * cg_ft)),
            float(np.linalg.norm(r_body)),
            rel_tol=1e-9,
        )
