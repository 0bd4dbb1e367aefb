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
    from towflight.body.base import TowedBody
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


def steady_profile_in_shear(
    cable: CableProperties,
    env: Environment,
    body: TowedBody,
    arc_length: np.ndarray,
    velocity: np.ndarray,
    wind_at_depth: Callable[[float], np.ndarray],
    tolerance: float = 1e-7,
    max_passes: int = 60,
    rtol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray]:
    """(node states (6, N), node depths z (N,)) of the steady straight tow in a wind that
    varies with depth (a wind profile), the tow point at z = 0.

    The steady ODE of the module doc with the loads in the wind where each point is: the
    depth is integrated with the shape, dz/ds = -(1 + eT) sin(phi) (dR/ds = -(1 + strain) t),
    from the body, whose equilibrium is taken in the wind at its own depth z_b; z_b is
    shot until the integration reaches the tow point (|z(L)| < ``tolerance``, m; DOP853 to
    ``rtol``). Each point's air density is
    ``env.density_at(z)``. An integration independent of the box scheme and of the wind
    field's evaluation in the loop (``towflight.node_wind``): the reference for a profile's
    shear. Requires a body with ``with_wind``.
    """
    from dataclasses import replace

    from scipy.integrate import solve_ivp

    velocity = np.asarray(velocity, dtype=float)
    arc_length = np.asarray(arc_length, dtype=float)

    def rhs(_s: float, state: np.ndarray) -> np.ndarray:
        tension, azimuth, depression, depth = state
        if tension <= 0.0:
            raise CableStateError(SLACK)
        u = to_triad(velocity.reshape(3, 1), np.array([azimuth]), np.array([depression]))
        y = np.concatenate([state[:3].reshape(3, 1), u])
        air = replace(
            env,
            wind=np.asarray(wind_at_depth(depth), dtype=float),
            air_density=float(env.density_at(np.array(depth))),
            isa_origin_altitude_m=None,
        )
        shape_slope = steady_slope(y, cable, air)[:3, 0]
        depth_slope = -(1.0 + cable.compliance * tension) * np.sin(depression)
        return np.append(shape_slope, depth_slope)

    body_depth = 0.0
    for _ in range(max_passes):
        in_wind = body.with_wind(np.asarray(wind_at_depth(body_depth), dtype=float))
        if env.layered:
            in_wind = in_wind.with_air_density(float(env.density_at(np.array(body_depth))))
        tension, azimuth, depression = cable_end_angles(in_wind.equilibrium(velocity).cable_force)
        start = np.array([tension, azimuth, depression, body_depth])
        solution = solve_ivp(
            rhs,
            (arc_length[0], arc_length[-1]),
            start,
            method="DOP853",
            t_eval=arc_length,
            rtol=rtol,
            atol=rtol * np.array([max(tension, 1.0), 1.0, 1.0, 100.0]),
        )
        if not solution.success:
            raise CableStateError(f"the steady cable integration failed: {solution.message}")
        miss = float(solution.y[3, -1])
        body_depth -= miss
        if abs(miss) < tolerance:
            shape = solution.y[:3]
            u = to_triad(velocity.reshape(3, 1) * np.ones((1, arc_length.size)), shape[1], shape[2])
            return np.concatenate([shape, u]), solution.y[3] - miss
    raise CableStateError(
        f"the shooting on the body's depth did not converge in {max_passes} passes"
    )
