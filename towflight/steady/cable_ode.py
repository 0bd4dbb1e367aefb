"""The steady cable ODE: equations (1)-(6) with every time derivative zero, integrated.

This is the integration independent of the box scheme: the first guess of the discrete
straight-tow equilibrium (``steady.straight``) and the tests' reference for it.

In steady straight flight every material point moves with the tow point's velocity, so
(u_t, u_n, u_b) are that velocity's components on the local triad and only T, theta, phi are
integrated, from the body end (where the body's equilibrium fixes them) to the aircraft:

    T_s = f_t,      theta_s = f_b / (T cos phi),      phi_s = -f_n / T.

(The velocity rows (4)-(6) then hold identically: d/ds of the projected velocity is exactly
what they give.)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from towflight.cable import kernels
from towflight.cable.equations import kernel_params, steady_slope, to_triad
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import CableStateError

if TYPE_CHECKING:
    from towflight.simulation.step_system import StepSystem

SLACK = (
    "the steady cable goes slack (T <= 0) before reaching the aircraft, where equations "
    "(1)-(6) divide by T; give the body more drag or the tow more speed"
)


def steady_profile(
    cable: CableProperties,
    env: Environment,
    arc_length: np.ndarray,
    velocity: np.ndarray,
    end_tension: float,
    end_azimuth: float,
    end_depression: float,
    method: str = "DOP853",
) -> np.ndarray:
    """Node states (6, N) of the steady cable at the given arc lengths.

    ``method`` "DOP853": scipy's adaptive eighth-order integration to 1e-12 (the reference);
    "rk4": the compiled classical Runge-Kutta method in steps of at most 0.5 m (relative
    error ~1e-11 against DOP853 on the paper's cable; a starting guess, without importing
    scipy.integrate).
    """

    def full_state(s_shape: np.ndarray) -> np.ndarray:
        u = to_triad(velocity.reshape(3, *([1] * (s_shape.ndim - 1))), s_shape[1], s_shape[2])
        return np.concatenate([s_shape, u])

    def rhs(_s: float, shape: np.ndarray) -> np.ndarray:
        if shape[0] <= 0.0:
            raise CableStateError(SLACK)
        y = full_state(shape.reshape(3, 1))
        return steady_slope(y, cable, env)[:3, 0]

    start = np.array([end_tension, end_azimuth, end_depression])
    if method == "rk4":
        shape, slack = kernels.steady_shape_rk4(
            np.asarray(arc_length, dtype=float),
            start,
            np.asarray(velocity, dtype=float),
            cable.compliance,
            env.air_density,
            kernel_params(cable, env),
            0.5,
        )
        if slack >= 0:
            raise CableStateError(SLACK)
        return _checked(full_state, shape)
    from scipy.integrate import solve_ivp  # only the reference needs it: imported on demand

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
    return _checked(full_state, solution.y)


def cable_end_angles(cable_force: np.ndarray) -> tuple[float, float, float]:
    """(T, theta, phi) at s = 0 from the cable's force on the body, -T t."""
    tension = float(np.linalg.norm(cable_force))
    t = -cable_force / tension
    depression = float(np.arcsin(np.clip(t[2], -1.0, 1.0)))
    azimuth = float(np.arctan2(-t[1], -t[0]))
    return tension, azimuth, depression


def continuous_equilibrium(
    system: StepSystem, velocity: np.ndarray, method: str = "DOP853"
) -> np.ndarray:
    """Unknown vector of the steady straight tow from the body's equilibrium and the steady
    cable ODE integrated from it (``method``: that of ``steady_profile``)."""
    body_eq = system.body.equilibrium(velocity)
    tension, azimuth, depression = cable_end_angles(body_eq.cable_force)
    y = steady_profile(
        system.cable,
        system.env,
        system.arc_length,
        velocity,
        tension,
        azimuth,
        depression,
        method,
    )
    return system.join(np.asarray(body_eq.state, dtype=float), y)


def _checked(full_state: Callable[[np.ndarray], np.ndarray], shape: np.ndarray) -> np.ndarray:
    """The full states of a steady shape that is nowhere vertical."""
    if np.any(np.abs(np.cos(shape[2])) < 1e-6):
        raise CableStateError(
            "the steady cable is vertical somewhere (cos(phi) = 0), where equations (2), (5) "
            "and (6) are singular; the tow speed is too low for this body and cable"
        )
    return full_state(shape)
