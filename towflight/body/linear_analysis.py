"""Linear analysis of the free towed module: its short-period and Dutch-roll modes.

The module's equations (7)-(15) (``module.ModuleBody.state_derivative``) linearised about
straight flight without a cable, for checking a parameter set against the handling qualities
it was designed for (docs/module-default.md).
"""

import numpy as np

from towflight.body.aerodynamics import AerodynamicModel
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.environment import Environment
from towflight.errors import TowflightError

#: indices of the longitudinal (u, w, q, vartheta) and lateral (v, p, r, varphi, psi) unknowns
LONGITUDINAL = (0, 2, 4, 7)
LATERAL = (1, 3, 5, 8, 6)


def free_body_matrices(
    parameters: ModuleParameters | None = None,
    environment: Environment | None = None,
    aerodynamics: AerodynamicModel | None = None,
    speed: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Linearised free-body (no cable) equations (7)-(15): longitudinal and lateral matrices.

    Linearised about straight flight along x' at ``speed`` (default U1) with zero incidence,
    rates and attitude. A body without a cable can only fly that way steadily if its weight and
    drag are held: gravity is switched off and a thrust along x' equal to the drag is applied
    (the standard frame for the short-period and Dutch-roll modes, which gravity barely
    touches). Central finite differences of ``ModuleBody.state_derivative``, so any
    aerodynamic model works.

    Returns:
        (A_long, A_lat): d/dt of (du, w, q, vartheta) = A_long (du, w, q, vartheta) and of
        (v, p, r, varphi, psi) = A_lat (v, p, r, varphi, psi).
    """
    parameters = parameters if parameters is not None else ModuleParameters()
    environment = environment if environment is not None else Environment()
    free = ModuleBody(
        parameters,
        Environment(air_density=environment.air_density, gravity=0.0, wind=np.zeros(3)),
        aerodynamics,
    )
    speed = parameters.reference_speed_m_s if speed is None else float(speed)
    reference = np.zeros(9)
    reference[0] = speed
    loads = free.aerodynamics.forces_and_moments(
        (speed, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    )
    thrust = np.array([-loads[0], 0.0, 0.0])
    steps = np.array([1e-4 * speed] * 3 + [1e-4] * 6)
    jacobian = np.empty((9, 9))
    for k in range(9):
        plus, minus = reference.copy(), reference.copy()
        plus[k] += steps[k]
        minus[k] -= steps[k]
        jacobian[:, k] = (
            free.state_derivative(plus, extra_body_force=thrust)
            - free.state_derivative(minus, extra_body_force=thrust)
        ) / (2 * steps[k])
    return jacobian[np.ix_(LONGITUDINAL, LONGITUDINAL)], jacobian[np.ix_(LATERAL, LATERAL)]


def oscillatory_mode(matrix: np.ndarray) -> tuple[float, float]:
    """Natural frequency (rad/s) and damping ratio of the matrix's complex eigenvalue pair.

    For ``free_body_matrices``: the short period from A_long, the Dutch roll from A_lat.
    """
    eigenvalues = np.linalg.eigvals(matrix)
    complex_ones = eigenvalues[eigenvalues.imag > 1e-9]
    if complex_ones.size != 1:
        raise TowflightError(f"expected one oscillatory mode, eigenvalues {eigenvalues}")
    pole = complex_ones[0]
    natural = abs(pole)
    return float(natural), float(-pole.real / natural)
