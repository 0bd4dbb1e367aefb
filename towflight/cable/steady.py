"""The steady cable: equations (1)-(6) with every time derivative zero.

In steady straight flight every material point moves with the tow point's velocity, so
(u_t, u_n, u_b) are that velocity's components on the local triad and only T, theta, phi are
integrated, from the body end (where the body's equilibrium fixes them) to the aircraft:

    T_s = f_t,      theta_s = f_b / (T cos phi),      phi_s = -f_n / T.

(The velocity rows (4)-(6) then hold identically: d/ds of the projected velocity is exactly
what they give.)
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from towflight.cable.equations import steady_slope, to_triad
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import CableStateError


def steady_profile(
    cable: CableProperties,
    env: Environment,
    arc_length: np.ndarray,
    velocity: np.ndarray,
    end_tension: float,
    end_azimuth: float,
    end_depression: float,
) -> np.ndarray:
    """Node states (6, N) of the steady cable at the given arc lengths (scipy DOP853)."""

    def full_state(s_shape: np.ndarray) -> np.ndarray:
        u = to_triad(velocity.reshape(3, *([1] * (s_shape.ndim - 1))), s_shape[1], s_shape[2])
        return np.concatenate([s_shape, u])

    def rhs(_s: float, shape: np.ndarray) -> np.ndarray:
        if shape[0] <= 0.0:
            raise CableStateError(
                "the steady cable goes slack (T <= 0) before reaching the aircraft, where "
                "equations (1)-(6) divide by T; give the body more drag or the tow more speed"
            )
        y = full_state(shape.reshape(3, 1))
        return steady_slope(y, cable, env)[:3, 0]

    start = np.array([end_tension, end_azimuth, end_depression])
    solution = solve_ivp(
        rhs,
        (arc_length[0], arc_length[-1]),
        start,
        method="DOP853",
        t_eval=arc_length,
        rtol=1e-12,
        atol=1e-12 * np.array([max(end_tension, 1.0), 1.0, 1.0]),
    )
    if not solution.success:
        raise CableStateError(f"the steady cable integration failed: {solution.message}")
    shape = solution.y
    if np.any(np.abs(np.cos(shape[2])) < 1e-6):
        raise CableStateError(
            "the steady cable is vertical somewhere (cos(phi) = 0), where equations (2), (5) "
            "and (6) are singular; the tow speed is too low for this body and cable"
        )
    return full_state(shape)
