"""The interface between the towed body and the per-step nonlinear system.

The solver knows a body only through this protocol. The body owns ``n_states`` unknowns of the
global system (0 for a point drogue, 9 for the six-degree-of-freedom module) and contributes
``n_states + 3`` equations: its equations of motion and the matching of its velocity to the
cable end (for the drogue the three rows are its momentum balance, since its velocity *is* the
cable end's).

All vectors are in the paper's fixed frame (x along the initial heading, y right, z down).
"""

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from towflight.environment import Environment
from towflight.numerics.generalized_alpha import TimeLevels


@dataclass(frozen=True)
class BodyEquilibrium:
    """Steady towed flight of the body.

    Attributes:
        state: the body's unknowns in steady flight, shape (n_states,).
        cable_force: the force the cable exerts on the body, N, fixed frame. The cable's
            tension at the body end is its norm and the cable tangent t(0) = -force / |force|.
    """

    state: np.ndarray
    cable_force: np.ndarray


class TowedBody(Protocol):
    """What the simulation needs from a towed body."""

    #: number of body unknowns in the global system
    n_states: int
    #: size of the quantity whose rate a multistage time scheme carries (``rated``)
    n_rates: int

    def with_environment(self, environment: Environment) -> "TowedBody":
        """The same body in ``environment`` (the simulation's one air, gravity and wind)."""
        ...

    # optional: ``with_wind(wind) -> TowedBody``, the same body in the wind ``wind`` (m/s,
    # fixed frame) for one step, needed only with a wind field (``StepSystem.body_in_air``)

    def state_scales(self) -> np.ndarray:
        """Typical magnitude of each body unknown, shape (n_states,), for convergence tests."""
        ...

    def equilibrium(self, velocity: np.ndarray) -> BodyEquilibrium:
        """Steady flight at the given constant velocity (fixed frame, relative to the ground)."""
        ...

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
        """The body's ``n_states + 3`` equations for one time step, zero when satisfied.

        ``cable_force`` is -T t at s = 0 (the cable's pull on the body) and ``end_velocity`` the
        cable's velocity at s = 0, both at the old and new time levels. Rows are scaled to the
        units of the body state (a rate equation times dt), velocity matching in m/s.

        ``levels`` None: the body's own scheme, centred like the box scheme (or the paper's
        backward Euler for the module, if chosen). Otherwise the equations of motion hold at
        the generalised-alpha levels, with ``rates_old`` the rates of ``rated`` at the old
        level; velocity matching holds at the new level.
        """
        ...

    def rated(self, state: np.ndarray, end_velocity: np.ndarray) -> np.ndarray:
        """The quantity whose equations of motion the body integrates, shape (n_rates,): the
        state for the module, the end velocity for the drogue."""
        ...

    def position(self, state: np.ndarray, end_position: np.ndarray) -> np.ndarray:
        """Centre of mass of the body given the cable end (attachment point) position."""
        ...

    def outputs(self, state: np.ndarray) -> dict[str, float]:
        """Extra per-step outputs for timeseries.csv (attitude, rates); {} for a drogue."""
        ...
