"""What a cable step needs from the level before beyond the node states.

The box scheme itself needs only the old node states. Two options need more:

- Kelvin-Voigt damping (cable/damping.py) makes the strain a state of its own, no longer eT;
- the generalised-alpha time levels (numerics/generalized_alpha.py) carry the rate of every
  unknown from step to step.

``CableHistory`` holds both at one time level, node by node, and follows the mesh when the
winch inserts or removes a node. Rates are taken along each node's own path: the aircraft-end
node moves along the unstretched cable at the winch speed, the others are fixed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from towflight.cable import step_kernels
from towflight.cable.damping import strain_coefficients
from towflight.cable.properties import CableProperties
from towflight.numerics.generalized_alpha import TimeLevels


@dataclass(frozen=True)
class CableHistory:
    """Per-node history at one time level.

    Attributes:
        strain: material strain, shape (N,).
        strain_rate: its rate, shape (N,).
        node_rates: rates of (T, theta, phi, u_t, u_n, u_b) along the node paths, (6, N).
        end_speed: ds/dt of the aircraft-end node over the step that reached this level, m/s.
    """

    strain: np.ndarray
    strain_rate: np.ndarray
    node_rates: np.ndarray
    end_speed: float = 0.0

    @classmethod
    def steady(cls, y: np.ndarray, cable: CableProperties) -> CableHistory:
        """A cable at rest in its own frame: strain eT, no rates (the equilibrium start)."""
        nodes = y.shape[1]
        return cls(cable.compliance * y[0], np.zeros(nodes), np.zeros((6, nodes)))

    def advanced(
        self,
        y_old: np.ndarray,
        y_new: np.ndarray,
        cable: CableProperties,
        levels: TimeLevels,
        dt: float,
        end_speed: float,
    ) -> CableHistory:
        """The history at the new level once the step from y_old to y_new is solved: the
        strain from the new tension (``damping.strain_update``), the rates by
        ``TimeLevels.new_rate``; one compiled pass (``step_kernels.advanced_history``)."""
        if cable.axial_damping > 0.0:
            slope, intercept = strain_coefficients(
                cable, levels, dt, y_old[0], self.strain, self.strain_rate
            )
            damped = True
        else:
            slope, intercept, damped = cable.compliance, _NO_INTERCEPT, False
        strain, strain_rate, node_rates = step_kernels.advanced_history(
            y_old,
            y_new,
            self.strain,
            self.strain_rate,
            self.node_rates,
            float(slope),
            intercept,
            damped,
            levels.gamma,
            dt,
        )
        return CableHistory(strain, strain_rate, node_rates, end_speed)

    def inserted(self, y: np.ndarray, arc_length: np.ndarray, s_new: float) -> CableHistory:
        """The history with a fixed node inserted at s_new inside the last element.

        ``y`` and ``arc_length`` are the states and positions before the insertion. Values are
        interpolated linearly; the end node's rates follow it as it moves, so they are turned
        into rates at fixed s (minus end_speed times the slope of the last element) before
        they are interpolated for the new, fixed node.
        """
        w = (s_new - arc_length[-2]) / (arc_length[-1] - arc_length[-2])
        ds = arc_length[-1] - arc_length[-2]

        def put(values: np.ndarray, inserted: np.ndarray) -> np.ndarray:
            return np.concatenate([values[..., :-1], inserted[..., None], values[..., -1:]], -1)

        rates = self.node_rates
        end_rates = rates[:, -1] - self.end_speed * (y[:, -1] - y[:, -2]) / ds
        strain_slope = (self.strain[-1] - self.strain[-2]) / ds
        end_strain_rate = self.strain_rate[-1] - self.end_speed * strain_slope
        return CableHistory(
            strain=put(self.strain, np.asarray((1 - w) * self.strain[-2] + w * self.strain[-1])),
            strain_rate=put(
                self.strain_rate, np.asarray((1 - w) * self.strain_rate[-2] + w * end_strain_rate)
            ),
            node_rates=put(rates, (1 - w) * rates[:, -2] + w * end_rates),
            end_speed=self.end_speed,
        )

    def removed(self, j: int) -> CableHistory:
        """The history with node j removed."""
        return CableHistory(
            strain=np.delete(self.strain, j),
            strain_rate=np.delete(self.strain_rate, j),
            node_rates=np.delete(self.node_rates, j, axis=1),
            end_speed=self.end_speed,
        )


#: the intercept of an undamped cable's strain (eT: none), for the compiled call's types
_NO_INTERCEPT = np.zeros(0)
