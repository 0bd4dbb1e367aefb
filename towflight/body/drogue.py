"""The point drogue: a mass with a drag area at the cable's lower end (issue 2's body).

Its velocity is the cable end's, so it adds no unknowns: its three rows are its momentum
balance, m dV/dt = -T t(0) + m g k - 1/2 rho CdA |V - w| (V - w), discretised by the
trapezoidal rule so that it is centred in time like the box scheme (second order).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from towflight.body import kernels
from towflight.body.base import BodyEquilibrium
from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels

DOWN = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Drogue:
    """A point mass with drag.

    Attributes:
        mass: kg.
        drag_area: C_D times reference area, m^2.
        env: the air it flies in.
    """

    mass: float
    drag_area: float
    env: Environment = field(default_factory=Environment)
    n_states: int = 0
    n_rates: int = 3

    def with_environment(self, environment: Environment) -> Drogue:
        """The same drogue in ``environment``."""
        return replace(self, env=environment)

    def with_air_density(self, density: float) -> Drogue:
        """The same drogue in air of density ``density`` (kg/m^3), for a layered atmosphere."""
        return replace(self, env=replace(self.env, air_density=density))

    def with_wind(self, wind: np.ndarray) -> Drogue:
        """The same drogue in the wind ``wind`` (m/s, fixed frame), for a wind field."""
        return replace(self, env=replace(self.env, wind=np.asarray(wind, dtype=float)))

    def state_scales(self) -> np.ndarray:
        return np.zeros(0)

    def drag(self, velocity: np.ndarray) -> np.ndarray:
        """Aerodynamic force, N: -1/2 rho CdA |v| v with v relative to the air."""
        return kernels.drogue_drag(
            np.asarray(velocity, dtype=float),
            self.drag_area,
            self.env.air_density,
            np.asarray(self.env.wind, dtype=float),
        )

    def acceleration(self, cable_force: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """dV/dt from the cable force, the drag and gravity (``kernels.drogue_acceleration``)."""
        env = self.env
        return kernels.drogue_acceleration(
            np.asarray(cable_force, dtype=float),
            np.asarray(velocity, dtype=float),
            self.mass,
            self.drag_area,
            env.air_density,
            np.asarray(env.wind, dtype=float),
            env.gravity,
        )

    def equilibrium(self, velocity: np.ndarray) -> BodyEquilibrium:
        """The cable force balancing weight and drag in steady flight at ``velocity``."""
        cable_force = -self.drag(velocity) - self.mass * self.env.gravity * DOWN
        return BodyEquilibrium(state=np.zeros(0), cable_force=cable_force)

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
        if levels is not None:
            # generalised-alpha: dt (V_m' - a(F_a, V_a)), the rate from the carried history
            rate = levels.rate(end_velocity_new, end_velocity_old, rates_old, dt)
            acceleration = self.acceleration(
                levels.value(cable_force_new, cable_force_old),
                levels.value(end_velocity_new, end_velocity_old),
            )
            return dt * (rate - acceleration)
        env = self.env
        return kernels.drogue_residual(
            np.asarray(cable_force_new, dtype=float),
            np.asarray(cable_force_old, dtype=float),
            np.asarray(end_velocity_new, dtype=float),
            np.asarray(end_velocity_old, dtype=float),
            dt,
            self.mass,
            self.drag_area,
            env.air_density,
            np.asarray(env.wind, dtype=float),
            env.gravity,
        )

    def rated(self, state: np.ndarray, end_velocity: np.ndarray) -> np.ndarray:
        return end_velocity

    def position(self, state: np.ndarray, end_position: np.ndarray) -> np.ndarray:
        return end_position

    #: ``position`` is the cable's end: the results writer takes the body's positions from
    #: the end nodes' without a call a level (results/records.py, ``StepRecord.body_at_end``)
    centre_at_end: ClassVar[bool] = True

    def outputs(self, state: np.ndarray) -> dict[str, float]:
        return {}
