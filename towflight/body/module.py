"""The six-degree-of-freedom towed module (issue 3): Chin, May and Connell, (7)-(15).

``ModuleBody`` implements ``TowedBody`` with nine unknowns in the order

    u, v, w, p, q, r, psi, vartheta, varphi

(velocity of the centre of mass relative to the ground in body axes, body rates, 3-2-1 Euler
angles yaw, pitch, roll; see rigid_body.py for the frames, towflight/rotation.py for the
rotation). Per time step it contributes the nine discretised equations of motion (the
trapezoidal rule by default, backward Euler as in the paper, or generalised-alpha with the
cable) and three velocity-matching rows: the velocity of the attachment point in the fixed
frame must equal the cable's velocity at s = 0. With the attachment at the centre of mass
these rows are the paper's matrix equation of section 3.

The cable's pull on the body, -T t(0), arrives in the fixed frame and is rotated into body
axes; the paper's planar X = ... + T cos(theta(0, t) - vartheta) is its x' component in level
flight. An attachment offset r_att from the centre of mass adds the moment r_att x F.

The parameters (``module_parameters.ModuleParameters``) default to a finned cylindrical target
with a drag skirt; docs/module-default.md derives every number; linear_analysis.py holds the
free-body modes. A weak restoring roll moment (a parameter,
default 0.01 N m/rad) fixes the otherwise neutral roll angle so the solver's steady start is
determinate.
"""

import math
from dataclasses import replace

import numpy as np

from towflight.body.aerodynamics import AerodynamicModel
from towflight.body.base import BodyEquilibrium
from towflight.body.module_equilibrium import steady_flight
from towflight.body.module_parameters import ModuleParameters
from towflight.body.rigid_body import (
    euler_angle_rates,
    rotational_rates,
    translational_rates,
)
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.rotation import body_to_fixed, body_to_fixed_rows

#: names of the nine unknowns, in order
STATE_NAMES = ("u", "v", "w", "p", "q", "r", "psi", "vartheta", "varphi")


class ModuleBody:
    """The six-degree-of-freedom towed module, a ``TowedBody`` with ``n_states = 9``."""

    n_states = 9
    n_rates = 9

    def __init__(
        self,
        parameters: ModuleParameters | None = None,
        environment: Environment | None = None,
        aerodynamics: AerodynamicModel | None = None,
    ) -> None:
        """Build the module.

        Args:
            parameters: the body; ``ModuleParameters()`` (the documented default) if None.
            environment: air density, gravity and wind; ``Environment()`` if None.
            aerodynamics: the aerodynamic model; the paper's linear model built from the
                parameters' coefficients if None. Any ``AerodynamicModel`` (e.g. a nonlinear
                coefficient table) can be given instead.
        """
        self.parameters = parameters if parameters is not None else ModuleParameters()
        self.environment = environment if environment is not None else Environment()
        self._given_aerodynamics = aerodynamics is not None
        self.aerodynamics: AerodynamicModel = (
            aerodynamics
            if aerodynamics is not None
            else self.parameters.linear_aerodynamics(self.environment.air_density)
        )
        p = self.parameters
        # Plain floats and tuples for the residual's fast path.
        self._mass = float(p.mass_kg)
        self._inertia = p.inertia
        self._gravity = float(self.environment.gravity)
        self._wind = tuple(float(x) for x in np.asarray(self.environment.wind, dtype=float))
        self._has_wind = any(x != 0.0 for x in self._wind)
        self._attachment = (
            float(p.attachment_x_m),
            float(p.attachment_y_m),
            float(p.attachment_z_m),
        )
        self._trapezoidal = p.time_scheme == "trapezoidal"
        self._roll_stiffness = float(p.roll_stiffness_n_m_per_rad)
        self._loads = self.aerodynamics.forces_and_moments

    def with_environment(self, environment: Environment) -> "ModuleBody":
        """The same module in ``environment``; the paper's linear model is rebuilt at its
        density, a given aerodynamic model is kept (it owns its density)."""
        if environment is self.environment:
            return self
        given = self.aerodynamics if self._given_aerodynamics else None
        return ModuleBody(self.parameters, environment, given)

    def with_air_density(self, density: float) -> "ModuleBody":
        """The same module in air of density ``density`` (kg/m^3), for a layered atmosphere.

        The paper's linear model is rebuilt at that density; a given aerodynamic model is
        kept as it is (it owns its density)."""
        if self._given_aerodynamics or density == self.environment.air_density:
            return self
        environment = replace(self.environment, air_density=density)
        return ModuleBody(self.parameters, environment)

    def with_wind(self, wind: np.ndarray) -> "ModuleBody":
        """The same module in the wind ``wind`` (m/s, fixed frame) for one step of a wind
        field. The air-relative acceleration keeps the constant-wind form (the wind's own
        rate dW/dt is left out of the added-mass terms: it is frozen over the step)."""
        environment = replace(self.environment, wind=np.asarray(wind, dtype=float))
        given = self.aerodynamics
        return ModuleBody(self.parameters, environment, given)

    # ----------------------------------------------------------------------------------
    # equations of motion
    def _air_velocity(self, x: list[float], rot: tuple[float, ...]) -> tuple[float, float, float]:
        """Velocity of the centre of mass relative to the air, body axes: v - C^T wind."""
        u, v, w = x[0], x[1], x[2]
        if not self._has_wind:
            return u, v, w
        wx, wy, wz = self._wind
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = rot
        return (
            u - (c00 * wx + c10 * wy + c20 * wz),
            v - (c01 * wx + c11 * wy + c21 * wz),
            w - (c02 * wx + c12 * wy + c22 * wz),
        )

    def _rates(
        self,
        x: list[float],
        rot: tuple[float, ...],
        air: tuple[float, float, float],
        force: list[float],
        air_rate: tuple[float, float, float],
        extra: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> tuple[float, ...]:
        """Right-hand sides of (7)-(15) with the cable force ``force`` (fixed frame).

        ``air`` is the air-relative velocity in body axes, ``air_rate`` its time derivative
        (for the apparent-mass terms) and ``extra`` a further force at the centre of mass in
        body axes (the free-body thrust; zero in the residual). The roll-stiffness moment
        -k sin(varphi) is added to L (see ``ModuleParameters.roll_stiffness_n_m_per_rad``).
        """
        _, _, _, p, q, r, _, pitch, roll = x
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = rot
        fx, fy, fz = force
        # the cable's pull -T t(0) in body axes: C^T F
        cable_x = c00 * fx + c10 * fy + c20 * fz
        cable_y = c01 * fx + c11 * fy + c21 * fz
        cable_z = c02 * fx + c12 * fy + c22 * fz
        ax, ay, az, al, am, an = self._loads(air, (p, q, r), air_rate)
        # moment of the cable force about the centre of mass: r_att x F (zero at the c.g.)
        rx, ry, rz = self._attachment
        moment_l = al + ry * cable_z - rz * cable_y - self._roll_stiffness * math.sin(roll)
        moment_m = am + rz * cable_x - rx * cable_z
        moment_n = an + rx * cable_y - ry * cable_x
        u_dot, v_dot, w_dot = translational_rates(
            x[0],
            x[1],
            x[2],
            p,
            q,
            r,
            pitch,
            roll,
            ax + cable_x + extra[0],
            ay + cable_y + extra[1],
            az + cable_z + extra[2],
            self._mass,
            self._gravity,
        )
        p_dot, q_dot, r_dot = rotational_rates(p, q, r, moment_l, moment_m, moment_n, self._inertia)
        psi_dot, theta_dot, phi_dot = euler_angle_rates(p, q, r, pitch, roll)
        return u_dot, v_dot, w_dot, p_dot, q_dot, r_dot, psi_dot, theta_dot, phi_dot

    def state_derivative(
        self,
        state: np.ndarray,
        cable_force: np.ndarray | None = None,
        extra_body_force: np.ndarray | None = None,
    ) -> np.ndarray:
        """Time derivative of the nine unknowns, (7)-(15), in continuous time.

        The acceleration-dependent aerodynamic terms (Z_wdot, M_wdot, ...) make (7)-(9)
        implicit in the acceleration; since the loads are affine in it (Etkin), it is found by
        one 3x3 solve. For simulations outside the global solver (tests, the free body).

        Args:
            state: the nine unknowns.
            cable_force: the cable's pull on the body, fixed frame, N (zero if None).
            extra_body_force: an extra force at the centre of mass in body axes, N (e.g. a
                thrust holding the speed in the free-body analysis).
        """
        x = [float(v) for v in state]
        force = [0.0, 0.0, 0.0] if cable_force is None else [float(v) for v in cable_force]
        extra = (
            (0.0, 0.0, 0.0)
            if extra_body_force is None
            else tuple(float(v) for v in extra_body_force)
        )
        rot = body_to_fixed_rows(x[6], x[7], x[8])
        air = self._air_velocity(x, rot)
        base = np.array(self._rates(x, rot, air, force, (0.0, 0.0, 0.0), extra))
        sensitivity = np.empty((9, 3))
        for k in range(3):
            unit = [0.0, 0.0, 0.0]
            unit[k] = 1.0
            sensitivity[:, k] = np.array(self._rates(x, rot, air, force, tuple(unit), extra)) - base
        # With constant wind, d/dt (v - C^T wind) = vdot + omega x (C^T wind); the small
        # rotation term is kept so the acceleration is the air-relative one.
        omega = np.array(x[3:6])
        wind_body = np.array(x[:3]) - np.array(air)
        coriolis = np.cross(omega, wind_body)
        matrix = np.eye(3) - sensitivity[:3, :]
        accel = np.linalg.solve(matrix, base[:3] + sensitivity[:3, :] @ coriolis)
        air_rate = accel + coriolis
        return base + sensitivity @ air_rate

    def residual(
        self,
        state_new: np.ndarray,
        state_old: np.ndarray,
        cable_force_new: np.ndarray,
        cable_force_old: np.ndarray,
        end_velocity_new: np.ndarray,
        end_velocity_old: np.ndarray,
        dt: float,
        levels: TimeLevels | None = None,
        rates_old: np.ndarray | None = None,
    ) -> np.ndarray:
        """The 12 equations of one step: 9 discretised (7)-(15), then 3 velocity matching.

        Rows 0-8: (x_new - x_old) - dt f(x_new) (backward Euler, the paper's section 3) or
        (x_new - x_old) - dt (f(x_new) + f(x_old)) / 2 (trapezoidal), in state units. The
        air-relative acceleration needed by Z_wdot, M_wdot is the step's difference quotient,
        consistent with both schemes. Rows 9-11: C_b2f (v + omega x r_att) minus the cable end
        velocity at the new level, m/s (the section 3 matrix equation generalised to an offset
        attachment).

        With ``levels`` (generalised-alpha, numerics/generalized_alpha.py) rows 0-8 are
        dt (v_m - f(x_a)), ``rates_old`` the rates of the state at the old level; the
        module's own ``time_scheme`` is then not used.
        """
        xn = state_new.tolist()
        xo = state_old.tolist()
        rot_n = body_to_fixed_rows(xn[6], xn[7], xn[8])
        if levels is not None:
            rows = self._alpha_rows(
                state_new, state_old, cable_force_new, cable_force_old, dt, levels, rates_old
            )
            return np.array(rows + self._matching_rows(xn, rot_n, end_velocity_new))
        air_n = self._air_velocity(xn, rot_n)
        if self._has_wind or self._trapezoidal:
            rot_o = body_to_fixed_rows(xo[6], xo[7], xo[8])
            air_o = self._air_velocity(xo, rot_o)
        else:
            rot_o = rot_n  # unused: without wind the air-relative velocity is the state's
            air_o = (xo[0], xo[1], xo[2])
        inv_dt = 1.0 / dt
        air_rate = (
            (air_n[0] - air_o[0]) * inv_dt,
            (air_n[1] - air_o[1]) * inv_dt,
            (air_n[2] - air_o[2]) * inv_dt,
        )
        f_new = self._rates(xn, rot_n, air_n, cable_force_new.tolist(), air_rate)
        if self._trapezoidal:
            f_old = self._rates(xo, rot_o, air_o, cable_force_old.tolist(), air_rate)
            half = 0.5 * dt
            rows = [xn[i] - xo[i] - half * (f_new[i] + f_old[i]) for i in range(9)]
        else:
            rows = [xn[i] - xo[i] - dt * f_new[i] for i in range(9)]
        return np.array(rows + self._matching_rows(xn, rot_n, end_velocity_new))

    def _matching_rows(
        self, xn: list[float], rot_n: tuple[float, ...], end_velocity_new: np.ndarray
    ) -> list[float]:
        """Velocity matching: the attachment point moves with the cable end (new level)."""
        u, v, w, p, q, r = xn[0], xn[1], xn[2], xn[3], xn[4], xn[5]
        rx, ry, rz = self._attachment
        vx = u + q * rz - r * ry
        vy = v + r * rx - p * rz
        vz = w + p * ry - q * rx
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = rot_n
        ex, ey, ez = end_velocity_new.tolist()
        return [
            c00 * vx + c01 * vy + c02 * vz - ex,
            c10 * vx + c11 * vy + c12 * vz - ey,
            c20 * vx + c21 * vy + c22 * vz - ez,
        ]

    def _alpha_rows(
        self,
        state_new: np.ndarray,
        state_old: np.ndarray,
        cable_force_new: np.ndarray,
        cable_force_old: np.ndarray,
        dt: float,
        levels: TimeLevels,
        rates_old: np.ndarray | None,
    ) -> list[float]:
        """dt (v_m - f(x_a, F_a)) for (7)-(15) at the generalised-alpha levels."""
        rates_old = np.zeros(9) if rates_old is None else rates_old
        xa = levels.value(state_new, state_old).tolist()
        rate = levels.rate(state_new, state_old, rates_old, dt).tolist()
        force = levels.value(cable_force_new, cable_force_old).tolist()
        rot_a = body_to_fixed_rows(xa[6], xa[7], xa[8])
        air_a = self._air_velocity(xa, rot_a)
        # d/dt of the air-relative velocity v - C^T w: vdot + omega x (C^T w) (constant wind)
        wx, wy, wz = xa[0] - air_a[0], xa[1] - air_a[1], xa[2] - air_a[2]
        p, q, r = xa[3], xa[4], xa[5]
        air_rate = (
            rate[0] + q * wz - r * wy,
            rate[1] + r * wx - p * wz,
            rate[2] + p * wy - q * wx,
        )
        f_a = self._rates(xa, rot_a, air_a, force, air_rate)
        return [dt * (rate[i] - f_a[i]) for i in range(9)]

    def rated(self, state: np.ndarray, end_velocity: np.ndarray) -> np.ndarray:
        """The module integrates its nine unknowns."""
        return state

    # ----------------------------------------------------------------------------------
    # steady towed flight
    def equilibrium(self, velocity: np.ndarray, method: str = "fixed_point") -> BodyEquilibrium:
        """Steady towed flight at ground velocity ``velocity`` (``module_equilibrium``)."""
        return steady_flight(self, velocity, method)

    # ----------------------------------------------------------------------------------
    # the rest of the protocol
    def state_scales(self) -> np.ndarray:
        """Typical magnitudes: the reference speed for u, v, w; 1 rad/s; 1 rad."""
        speed = self.parameters.reference_speed_m_s
        return np.array([speed, speed, speed, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])

    def position(self, state: np.ndarray, end_position: np.ndarray) -> np.ndarray:
        """Centre of mass: the attachment point (cable end) minus C_b2f r_att."""
        rot = body_to_fixed(float(state[6]), float(state[7]), float(state[8]))
        return np.asarray(end_position, dtype=float) - rot @ self.parameters.attachment

    def outputs(self, state: np.ndarray) -> dict[str, float]:
        """Attitude and rates for timeseries.csv."""
        return {
            "body_roll_rad": float(state[8]),
            "body_pitch_rad": float(state[7]),
            "body_yaw_rad": float(state[6]),
            "body_p_rad_s": float(state[3]),
            "body_q_rad_s": float(state[4]),
            "body_r_rad_s": float(state[5]),
        }
