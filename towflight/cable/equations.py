"""The cable PDEs (1)-(6) of Chin, May and Connell and the loads f_t, f_n, f_b.

State at a point of the cable: y = (T, theta, phi, u_t, u_n, u_b): tension, azimuth,
depression below the horizontal, and the velocity components on the cable triad

    t = (-cos(theta) cos(phi), -sin(theta) cos(phi),  sin(phi))   tangent, aircraft -> body
    n = ( cos(theta) sin(phi),  sin(theta) sin(phi),  cos(phi))   normal, in a vertical plane
    b = (-sin(theta),           cos(theta),           0       )   binormal, t x n = b

of the fixed frame (x forward, y right, z down). s is unstretched arc length from the body.

The equations are written as y_s = A(y) y_t + b(y) and implemented by ``slope``, which returns
y_s for given y and y_t. They follow from the momentum balance and compatibility of a material
element (derivation in docs/derivation.md, checked symbolically in tests/unit/test_derivation.py):

    mu dV/dt = d(T tau)/ds + F,      dV/ds = d/dt((1 + eT) tau),      tau = -t,

with V = u_t t + u_n n + u_b b and F the gravity and drag per unstretched length. The printed
equations carry extra terms mu e (...) T_t / (1 + eT): they correspond to the inertia written
as (1 + eT) d/dt(mu V / (1 + eT)). ``extra_inertia`` = 1 keeps them (the printed form), 0 drops
them (the material form, the default).

All functions are vectorised: every argument may be an array of the same shape.
"""

from __future__ import annotations

import numpy as np

from towflight.cable import kernels
from towflight.cable.properties import CableProperties
from towflight.environment import Environment


def triad(azimuth: np.ndarray, depression: np.ndarray) -> tuple[np.ndarray, ...]:
    """Unit vectors (t, n, b) in the fixed frame, each of shape (3, *azimuth.shape)."""
    ct, st = np.cos(azimuth), np.sin(azimuth)
    cp, sp = np.cos(depression), np.sin(depression)
    zero = np.zeros_like(ct)
    t = np.array([-ct * cp, -st * cp, sp])
    n = np.array([ct * sp, st * sp, cp])
    b = np.array([-st, ct, zero])
    return t, n, b


def to_triad(vector: np.ndarray, azimuth: np.ndarray, depression: np.ndarray) -> np.ndarray:
    """Components (along t, n, b) of fixed-frame vectors of shape (3, ...)."""
    t, n, b = triad(azimuth, depression)
    return np.array(
        [np.sum(vector * t, axis=0), np.sum(vector * n, axis=0), np.sum(vector * b, axis=0)]
    )


def from_triad(components: np.ndarray, azimuth: np.ndarray, depression: np.ndarray) -> np.ndarray:
    """Fixed-frame vectors from components (3, ...) along t, n, b."""
    t, n, b = triad(azimuth, depression)
    return components[0] * t + components[1] * n + components[2] * b


def kernel_params(cable: CableProperties, env: Environment) -> np.ndarray:
    """The constants of the compiled kernels (cable/kernels.py's ``params``)."""
    wind = np.asarray(env.wind, dtype=float)
    return np.array(
        [
            cable.mass_per_length,
            env.gravity,
            cable.diameter,
            cable.drag_coeff_tangential,
            cable.drag_coeff_normal,
            cable.extra_inertia,
            *wind,
        ]
    )


def _flat(values: np.ndarray | float, shape: tuple[int, ...]) -> np.ndarray:
    """``values`` broadcast to ``shape`` and flattened, for the kernels."""
    return np.ascontiguousarray(np.broadcast_to(np.asarray(values, dtype=float), shape)).reshape(-1)


def loads(
    y: np.ndarray,
    cable: CableProperties,
    env: Environment,
    strain: np.ndarray | None = None,
    density: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f_t, f_n, f_b of section 2 at states y of shape (6, ...).

    Gravity plus tangential (skin area pi d) and normal (cross-flow, diameter d) drag, the
    diameter scaled by sqrt(1 + strain) (constant volume; strain = eT without material
    damping, the paper). f_t = F.t, f_n = -F.n, f_b = -F.b with F the external force per
    unstretched length. Drag uses the velocity relative to the air (wind removed).
    ``density`` is the air density at each point (shape y.shape[1:]); None: env.air_density.
    Evaluated by the compiled ``kernels.point_loads``.
    """
    y = np.asarray(y, dtype=float)
    shape = y.shape[1:]
    if strain is None:
        strain = cable.compliance * y[0]
    rho = env.air_density if density is None else density
    out = kernels.loads_many(
        np.ascontiguousarray(y.reshape(6, -1)),
        _flat(strain, shape),
        _flat(rho, shape),
        kernel_params(cable, env),
    )
    f_t, f_n, f_b = out.reshape((3, *shape))
    return f_t, f_n, f_b


def slope(
    y: np.ndarray,
    y_t: np.ndarray,
    cable: CableProperties,
    env: Environment,
    strain: np.ndarray | None = None,
    strain_rate: np.ndarray | None = None,
    density: np.ndarray | None = None,
) -> np.ndarray:
    """y_s from equations (1)-(6), for states y and time derivatives y_t of shape (6, ...).

    ``strain`` is the material strain (stretched over unstretched length, minus one) and
    ``strain_rate`` its time derivative; None for both means the paper's elastic cable,
    strain = eT. With Kelvin-Voigt damping the strain is a state of its own
    (cable/damping.py): it enters only through the stretch 1 + strain of the compatibility
    relation dV/ds = d/dt((1 + strain) tau) and of the drag diameter, while the momentum
    balance keeps the tension T (docs/derivation.md, "Material damping").

    The printed form's mu e (...) T_t / (1 + eT) terms, i.e. mu (...) strain_t / (1 + strain),
    are multiplied by k = ``cable.extra_inertia`` (0 in the material form, 1 in the printed
    form). ``density``: the air density at each point, as in ``loads``. The equations
    themselves are the compiled ``kernels.point_slope``.
    """
    y = np.asarray(y, dtype=float)
    y_t = np.asarray(y_t, dtype=float)
    shape = y.shape[1:]
    if strain is None:
        strain = cable.compliance * y[0]
        strain_rate = cable.compliance * y_t[0]
    elif strain_rate is None:
        raise ValueError("slope: a strain needs its strain_rate")
    rho = env.air_density if density is None else density
    out = kernels.slope_many(
        np.ascontiguousarray(y.reshape(6, -1)),
        np.ascontiguousarray(np.broadcast_to(y_t, y.shape).reshape(6, -1)),
        _flat(strain, shape),
        _flat(strain_rate, shape),
        _flat(rho, shape),
        kernel_params(cable, env),
    )
    return out.reshape(y.shape)


def steady_slope(y: np.ndarray, cable: CableProperties, env: Environment) -> np.ndarray:
    """y_s of (1)-(6) with y_t = 0: the steady cable."""
    return slope(y, np.zeros_like(y), cable, env)
