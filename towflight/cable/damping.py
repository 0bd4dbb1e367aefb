"""Kelvin-Voigt material damping of the cable: T = strain / e + c d(strain)/dt.

The tension of a Kelvin-Voigt cable is the elastic part strain / e plus a viscous part
proportional to the strain rate; c (``CableProperties.axial_damping``, N s) is the damping
coefficient of the whole cross-section (c = eta A for a viscosity eta). With c = 0 the strain
is eT, the paper's cable. Otherwise the strain at each point obeys the ODE

    c d(strain)/dt = T - strain / e,

local in s. Discretised with the same time levels as the box scheme (numerics/
generalized_alpha.py: the trapezoidal rule for the centred scheme),

    c v_m = T_a - strain_a / e,   strain_a = strain_n + alpha_f (strain_{n+1} - strain_n),
    v_m = (alpha_m / gamma) (strain_{n+1} - strain_n) / dt + (1 - alpha_m / gamma) v_n,

is linear in the new strain, so the new strain is an affine function of the new tension at
the same node and the old level: no new unknown, and the step's Jacobian keeps its band
(docs/derivation.md, "Material damping").

A mode of angular frequency omega of an elastic rod whose stress is E (strain + c e
strain_t) has the damping ratio zeta = c e omega / 2.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from towflight.cable.properties import CableProperties
from towflight.numerics.generalized_alpha import TimeLevels


def strain_coefficients(
    cable: CableProperties,
    levels: TimeLevels,
    dt: float,
    tension_old: np.ndarray,
    strain_old: np.ndarray,
    strain_rate_old: np.ndarray,
) -> tuple[float, np.ndarray]:
    """(slope, intercept) of the new strain, slope * T_new + intercept, for one step of dt.

    Works on arrays of nodes or on one node (the arguments broadcast). Multiplied through by
    e so that an inextensible cable (e = 0) gives strain 0 without dividing by e. Without
    damping (c = 0) the strain is eT: slope e, intercept 0.
    """
    e, c = cable.compliance, cable.axial_damping
    if c == 0.0:
        return e, np.zeros(np.shape(tension_old))
    af = levels.alpha_f
    ratio = levels.alpha_m / levels.gamma
    k = c * ratio / dt  # d(c v_m) / d(strain_new)
    # (k e + alpha_f) strain_new = e alpha_f T_new + constant
    constant = (
        e * (1.0 - af) * tension_old
        - (1.0 - af) * strain_old
        + k * e * strain_old
        - c * e * (1.0 - ratio) * strain_rate_old
    )
    inverse = 1.0 / (k * e + af)
    return e * af * inverse, constant * inverse


def strain_update(
    cable: CableProperties,
    levels: TimeLevels,
    dt: float,
    tension_old: np.ndarray,
    strain_old: np.ndarray,
    strain_rate_old: np.ndarray,
) -> Callable[[np.ndarray], np.ndarray]:
    """The new strain as a function of the new tension, for one step of length dt
    (``strain_coefficients``)."""
    e = cable.compliance
    if cable.axial_damping == 0.0:
        return lambda tension_new: e * tension_new
    slope, intercept = strain_coefficients(
        cable, levels, dt, tension_old, strain_old, strain_rate_old
    )

    def strain(tension_new: np.ndarray) -> np.ndarray:
        return slope * tension_new + intercept

    return strain


def damping_ratio(cable: CableProperties, angular_frequency: float) -> float:
    """zeta = c e omega / 2 of a mode of angular frequency omega (rad/s)."""
    return 0.5 * cable.axial_damping * cable.compliance * angular_frequency
