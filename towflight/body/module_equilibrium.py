"""Steady towed flight of the six-degree-of-freedom module: its equilibrium attitude.

In steady flight at a constant ground velocity the rates vanish and (7)-(12) reduce to a force
balance, which gives the cable force at the attachment, and a moment balance, which fixes the
attitude. The paper solves the moment balance by a fixed-point iteration with
under-relaxation 0.38 (section 3); Newton's method on the same two equations is the check.
``ModuleBody.equilibrium`` is ``steady_flight``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from towflight.body.base import BodyEquilibrium
from towflight.errors import SolverError, TowflightError
from towflight.rotation import body_to_fixed

if TYPE_CHECKING:
    from towflight.body.module import ModuleBody

#: the paper's under-relaxation parameter for the equilibrium fixed-point iteration (section 3)
PAPER_RELAXATION = 0.38


def steady_flight(
    body: ModuleBody, velocity: np.ndarray, method: str = "fixed_point"
) -> BodyEquilibrium:
    """The module's steady towed flight at ground velocity ``velocity`` (``SteadyFlight.solve``)."""
    return SteadyFlight(body).solve(velocity, method)


class SteadyFlight:
    """The steady force and moment balance of one module in its environment."""

    def __init__(self, body: ModuleBody) -> None:
        parameters = body.parameters
        self._loads = body.aerodynamics.forces_and_moments
        self._mass = float(parameters.mass_kg)
        self._gravity = float(body.environment.gravity)
        self._wind = np.asarray(body.environment.wind, dtype=float)
        self._attachment = tuple(float(x) for x in parameters.attachment)

    def _steady_balance(
        self, pitch: float, yaw: float, velocity: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """At a trial wings-level attitude in steady flight at ``velocity`` (fixed frame):
        the body-axis velocity, the cable force (fixed frame) that balances weight and the
        aerodynamic force ((7)-(9) with zero rates and derivatives), and the residual moment
        (L, M, N) of the aerodynamic and cable loads about the centre of mass ((10)-(12))."""
        rot = body_to_fixed(yaw, pitch, 0.0)
        body_velocity = rot.T @ velocity
        air = rot.T @ (velocity - np.asarray(self._wind, dtype=float))
        loads = self._loads(tuple(air.tolist()), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        weight_body = self._mass * self._gravity * rot.T[:, 2]
        cable_body = -np.array(loads[:3]) - weight_body
        # (the roll-stiffness moment vanishes at the wings-level attitude used here)
        moment = np.array(loads[3:]) + np.cross(np.array(self._attachment), cable_body)
        return body_velocity, rot @ cable_body, moment

    def solve(self, velocity: np.ndarray, method: str = "fixed_point") -> BodyEquilibrium:
        """Steady towed flight at constant ground velocity ``velocity`` (fixed frame, m/s).

        Rates are zero; the body flies wings level (varphi = 0, the paper's definition of the
        body axes at equilibrium; the roll moment is checked afterwards). Pitch and yaw make
        the pitching and yawing moments of the aerodynamic and cable loads vanish; the cable
        force follows from the force balance (7)-(9) at that attitude.

        Args:
            velocity: ground velocity of the body, m/s.
            method: "fixed_point", the paper's iteration with under-relaxation 0.38 (section
                3): each pass takes the cable force from the force balance at the current
                attitude, solves the linearised moment balance for the incidence it needs, and
                moves 0.38 of the way there; or "newton", Newton's method on the same two
                moment equations.

        Raises:
            TowflightError: no airflow, a statically unstable body, or a roll moment that a
                wings-level attitude cannot balance (a lateral attachment offset).
            SolverError: the iteration did not converge.
        """
        velocity = np.asarray(velocity, dtype=float)
        air = velocity - np.asarray(self._wind, dtype=float)
        speed = float(np.linalg.norm(air))
        if speed < 1.0:
            raise TowflightError(
                f"steady towed flight needs airflow over the module; air speed {speed:.3g} m/s"
            )
        # Start aligned with the relative wind (zero incidence and sideslip).
        pitch = math.atan2(-air[2], math.hypot(air[0], air[1]))
        yaw = math.atan2(air[1], air[0])
        stiffness_pitch, stiffness_yaw = self._static_stiffness(pitch, yaw, velocity, speed)
        if method == "fixed_point":
            pitch, yaw = self._fixed_point(pitch, yaw, velocity, stiffness_pitch, stiffness_yaw)
        elif method == "newton":
            pitch, yaw = self._newton(pitch, yaw, velocity, stiffness_pitch, stiffness_yaw)
        else:
            raise ValueError(f"unknown equilibrium method {method!r}: use fixed_point or newton")
        body_velocity, cable_force, moment = self._steady_balance(pitch, yaw, velocity)
        scale = abs(stiffness_pitch) * 1e-6 + 1e-9
        if abs(moment[0]) > scale:
            raise TowflightError(
                f"no wings-level steady flight: roll moment {moment[0]:.3g} N m remains (a "
                "lateral attachment offset attachment_y_m makes the cable roll the module); "
                "use attachment_y_m = 0"
            )
        state = np.concatenate([body_velocity, np.zeros(3), [yaw, pitch, 0.0]])
        return BodyEquilibrium(state=state, cable_force=cable_force)

    def _static_stiffness(
        self, pitch: float, yaw: float, velocity: np.ndarray, speed: float
    ) -> tuple[float, float]:
        """dM/dpitch and dN/dyaw of the aerodynamic loads at zero incidence, N m/rad.

        Raising the pitch by dtheta raises w by about speed dtheta; turning right by dpsi lowers
        v by about speed dpsi. Taken from the aerodynamic model by a finite difference so any
        ``AerodynamicModel`` works; the cable's own contribution is left to the iteration.
        """
        rot = body_to_fixed(yaw, pitch, 0.0)
        air = rot.T @ (velocity - np.asarray(self._wind, dtype=float))
        step = 1e-4 * speed
        zero = (0.0, 0.0, 0.0)
        base = self._loads(tuple(air.tolist()), zero, zero)
        plus_w = self._loads((air[0], air[1], air[2] + step), zero, zero)
        plus_v = self._loads((air[0], air[1] + step, air[2]), zero, zero)
        stiffness_pitch = (plus_w[4] - base[4]) / step * speed
        stiffness_yaw = -(plus_v[5] - base[5]) / step * speed
        if not (stiffness_pitch < 0 and stiffness_yaw < 0):
            raise TowflightError(
                "the module is not statically stable (need M_w < 0 and N_v > 0, i.e. "
                "cm_alpha_per_rad < 0 and cn_beta_per_rad > 0); no steady towed flight"
            )
        return stiffness_pitch, stiffness_yaw

    def _fixed_point(
        self,
        pitch: float,
        yaw: float,
        velocity: np.ndarray,
        stiffness_pitch: float,
        stiffness_yaw: float,
        relaxation: float = PAPER_RELAXATION,
        tolerance: float = 1e-13,
        max_iterations: int = 1000,
    ) -> tuple[float, float]:
        for _ in range(max_iterations):
            _, _, moment = self._steady_balance(pitch, yaw, velocity)
            # attitude at which the linearised aerodynamic moment cancels the present one
            pitch_target = pitch - moment[1] / stiffness_pitch
            yaw_target = yaw - moment[2] / stiffness_yaw
            step_pitch = relaxation * (pitch_target - pitch)
            step_yaw = relaxation * (yaw_target - yaw)
            pitch += step_pitch
            yaw += step_yaw
            if not (math.isfinite(pitch) and math.isfinite(yaw)):
                break
            if max(abs(step_pitch), abs(step_yaw)) < tolerance:
                return pitch, yaw
        raise SolverError(
            "the module's equilibrium fixed-point iteration did not converge; try "
            "equilibrium(..., method='newton') or check the attachment offset"
        )

    def _newton(
        self,
        pitch: float,
        yaw: float,
        velocity: np.ndarray,
        stiffness_pitch: float,
        stiffness_yaw: float,
    ) -> tuple[float, float]:
        def moments(angles: np.ndarray) -> np.ndarray:
            _, _, moment = self._steady_balance(float(angles[0]), float(angles[1]), velocity)
            # scaled to radians of attitude error so the tolerance is an angle
            return np.array([moment[1] / stiffness_pitch, moment[2] / stiffness_yaw])

        # Newton's method with a central-difference Jacobian (2 x 2: cheap and exact enough
        # for quadratic convergence down to rounding)
        angles = np.array([pitch, yaw])
        step = 1e-6
        for _ in range(50):
            value = moments(angles)
            jacobian = np.empty((2, 2))
            for k in range(2):
                shift = np.zeros(2)
                shift[k] = step
                jacobian[:, k] = (moments(angles + shift) - moments(angles - shift)) / (2 * step)
            delta = np.linalg.solve(jacobian, -value)
            angles = angles + delta
            if not np.all(np.isfinite(angles)):
                break
            if np.max(np.abs(delta)) < 1e-13:
                return float(angles[0]), float(angles[1])
        raise SolverError(
            "the module's equilibrium Newton iteration did not converge; check the attachment "
            "offset and the aerodynamic coefficients"
        )
