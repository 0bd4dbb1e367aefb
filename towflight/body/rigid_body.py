"""Rigid-body equations of the towed module: Chin, May and Connell, equations (7)-(15).

Pure functions on plain floats, because the module's residual is evaluated many times per
step inside finite-difference Jacobians and numpy's per-call overhead on 3-vectors would
dominate its cost.

Frames (paper-notes.md): the fixed frame has x along the initial heading, y right, z down; body
axes x'y'z' have their origin at the centre of mass, x' forward along the centreline, y' right,
z' down. The attitude is given by 3-2-1 Euler angles: yaw psi about z, then pitch vartheta
about the new y, then roll varphi about the new x.

State order (the module's unknowns): u, v, w (velocity of the centre of mass relative to the
ground, body axes, m/s), p, q, r (body rates, rad/s), psi, vartheta, varphi (rad).

Check of the printed rotational equations (10)-(12). Etkin's Euler equations for a body with
a plane of symmetry x'z' (only the product of inertia I_xz = integral of x z dm non-zero) are

    L = I_xx pdot - I_xz rdot + (I_zz - I_yy) q r - I_xz p q
    M = I_yy qdot + (I_xx - I_zz) r p + I_xz (p^2 - r^2)
    N = I_zz rdot - I_xz pdot + (I_yy - I_xx) p q + I_xz q r.

Solving the first and third for pdot and rdot (determinant I_xx I_zz - I_xz^2) gives exactly
the printed (10) and (12), and the second is the printed (11); the paper's equations are the
standard ones, so they are implemented as printed. tests/unit/test_rigid_body.py repeats this
solution symbolically.
"""

import math
from dataclasses import dataclass

import numpy as np

from towflight.errors import TowflightError

#: |cos(pitch)| below which the Euler-angle rates (13) blow up (pitch within ~0.06 deg of 90).
_MIN_COS_PITCH = 1e-3


@dataclass(frozen=True)
class Inertia:
    """Second moments of inertia about body axes through the centre of mass, kg m^2.

    ``ixz`` is Etkin's product of inertia, the integral of x z dm (the inertia tensor holds
    -ixz off the diagonal). I_xy = I_yz = 0: the x'z' plane is a plane of symmetry.
    """

    ixx: float
    iyy: float
    izz: float
    ixz: float = 0.0


def translational_rates(
    u: float,
    v: float,
    w: float,
    p: float,
    q: float,
    r: float,
    pitch: float,
    roll: float,
    force_x: float,
    force_y: float,
    force_z: float,
    mass: float,
    gravity: float,
) -> tuple[float, float, float]:
    """udot, vdot, wdot from equations (7)-(9).

    ``force_*`` are X, Y, Z: every force on the body except its weight (aerodynamic plus
    cable), body axes, N. The weight enters through the g terms.
    """
    s_th, c_th = math.sin(pitch), math.cos(pitch)
    s_ph, c_ph = math.sin(roll), math.cos(roll)
    u_dot = r * v - q * w - gravity * s_th + force_x / mass  # (7)
    v_dot = -r * u + p * w + gravity * c_th * s_ph + force_y / mass  # (8)
    w_dot = q * u - p * v + gravity * c_th * c_ph + force_z / mass  # (9)
    return u_dot, v_dot, w_dot


def rotational_rates(
    p: float,
    q: float,
    r: float,
    moment_l: float,
    moment_m: float,
    moment_n: float,
    inertia: Inertia,
) -> tuple[float, float, float]:
    """pdot, qdot, rdot from equations (10)-(12) (identical to Etkin's, see the module doc).

    ``moment_*`` are L, M, N about the centre of mass, body axes, N m.
    """
    ixx, iyy, izz, ixz = inertia.ixx, inertia.iyy, inertia.izz, inertia.ixz
    det = ixx * izz - ixz * ixz
    p_dot = (
        ixz * (ixx + izz - iyy) * p * q
        + (iyy * izz - izz * izz - ixz * ixz) * q * r
        + izz * moment_l
        + ixz * moment_n
    ) / det  # (10)
    q_dot = ((izz - ixx) * p * r - ixz * (p * p - r * r) + moment_m) / iyy  # (11)
    r_dot = (
        (ixx * ixx + ixz * ixz - ixx * iyy) * p * q
        + ixz * (iyy - ixx - izz) * q * r
        + ixz * moment_l
        + ixx * moment_n
    ) / det  # (12)
    return p_dot, q_dot, r_dot


def euler_angle_rates(
    p: float, q: float, r: float, pitch: float, roll: float
) -> tuple[float, float, float]:
    """psidot, varthetadot, varphidot from equations (13)-(15).

    Raises:
        TowflightError: at pitch = +-90 deg, where the 3-2-1 angles are singular (13).
    """
    c_th = math.cos(pitch)
    if abs(c_th) < _MIN_COS_PITCH:
        raise TowflightError(
            f"body pitch {math.degrees(pitch):.2f} deg is at the 3-2-1 Euler-angle singularity "
            "(equation (13) divides by cos(pitch)); the towed module cannot fly vertically "
            "in this model: check the body parameters and the manoeuvre"
        )
    s_ph, c_ph = math.sin(roll), math.cos(roll)
    psi_dot = (q * s_ph + r * c_ph) / c_th  # (13)
    theta_dot = q * c_ph - r * s_ph  # (14)
    phi_dot = p + psi_dot * math.sin(pitch)  # (15)
    return psi_dot, theta_dot, phi_dot


def state_rates(
    state: tuple[float, ...] | list[float] | np.ndarray,
    loads: tuple[float, ...] | list[float] | np.ndarray,
    mass: float,
    inertia: Inertia,
    gravity: float,
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """Right-hand sides of (7)-(15) for the state (u, v, w, p, q, r, psi, vartheta, varphi).

    ``loads`` = (X, Y, Z, L, M, N): all forces except weight and all moments about the centre
    of mass, body axes. Returns the nine time derivatives in the state order.
    """
    u, v, w, p, q, r, _, pitch, roll = (float(x) for x in state)
    fx, fy, fz, ml, mm, mn = (float(x) for x in loads)
    u_dot, v_dot, w_dot = translational_rates(
        u, v, w, p, q, r, pitch, roll, fx, fy, fz, mass, gravity
    )
    p_dot, q_dot, r_dot = rotational_rates(p, q, r, ml, mm, mn, inertia)
    psi_dot, theta_dot, phi_dot = euler_angle_rates(p, q, r, pitch, roll)
    return u_dot, v_dot, w_dot, p_dot, q_dot, r_dot, psi_dot, theta_dot, phi_dot
