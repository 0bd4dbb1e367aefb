"""Rigid-body equations (7)-(15) against independent formulations."""

import math

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

from towflight.body.rigid_body import (
    Inertia,
    euler_angle_rates,
    rotational_rates,
    state_rates,
)
from towflight.errors import TowflightError
from towflight.rotation import body_to_fixed

# An asymmetric body with a product of inertia, so every term of (10)-(12) is exercised.
INERTIA = Inertia(ixx=2.0, iyy=3.0, izz=4.0, ixz=0.5)
MASS = 7.0


def _tensor(inertia: Inertia) -> np.ndarray:
    """The inertia tensor in body axes; Etkin's I_xz is the integral of x z dm, so -I_xz."""
    return np.array(
        [
            [inertia.ixx, 0.0, -inertia.ixz],
            [0.0, inertia.iyy, 0.0],
            [-inertia.ixz, 0.0, inertia.izz],
        ]
    )


def test_printed_rotational_equations_are_etkins_euler_equations():
    """Solve Etkin's moment equations for the rate derivatives symbolically; (10)-(12) as
    implemented must agree identically (any wrong sign or term leaves a non-zero remainder)."""
    ixx, iyy, izz, ixz = sympy.symbols("I_xx I_yy I_zz I_xz", positive=True)
    p, q, r, big_l, big_m, big_n = sympy.symbols("p q r L M N")
    pd, qd, rd = sympy.symbols("pdot qdot rdot")
    etkin = [
        sympy.Eq(big_l, ixx * pd - ixz * rd + (izz - iyy) * q * r - ixz * p * q),
        sympy.Eq(big_m, iyy * qd + (ixx - izz) * r * p + ixz * (p**2 - r**2)),
        sympy.Eq(big_n, izz * rd - ixz * pd + (iyy - ixx) * p * q + ixz * q * r),
    ]
    solution = sympy.solve(etkin, [pd, qd, rd], dict=True)[0]
    implemented = rotational_rates(p, q, r, big_l, big_m, big_n, Inertia(ixx, iyy, izz, ixz))
    for expected, got in zip((solution[pd], solution[qd], solution[rd]), implemented, strict=True):
        assert sympy.simplify(expected - got) == 0


def _elementary(axis: int, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about a coordinate axis (active, right-handed)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(3)
    m[i, i] = m[j, j] = c
    m[i, j], m[j, i] = -s, s
    return m


def test_rotation_matrix_is_the_3_2_1_composition_and_the_papers_matching_rows():
    rng = np.random.default_rng(1)
    for _ in range(20):
        yaw, pitch, roll = rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)
        u, v, w = rng.normal(size=3)
        rot = body_to_fixed(yaw, pitch, roll)
        composed = _elementary(2, yaw) @ _elementary(1, pitch) @ _elementary(0, roll)
        # both are exact trigonometric products: agreement to rounding (1e-14)
        np.testing.assert_allclose(rot, composed, atol=1e-14)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
        # the left-hand side of the paper's section 3 matrix equation, written out as printed
        ct, st, cp, sp = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
        cy, sy = math.cos(yaw), math.sin(yaw)
        paper = np.array(
            [
                u * ct * cy + cp * (w * cy * st - v * sy) + sp * (v * cy * st + w * sy),
                (u * ct + v * st * sp) * sy + cp * (v * cy + w * st * sy) - w * cy * sp,
                -u * st + ct * (w * cp + v * sp),
            ]
        )
        np.testing.assert_allclose(rot @ np.array([u, v, w]), paper, atol=1e-13)


def _hat(omega: np.ndarray) -> np.ndarray:
    return np.array(
        [[0.0, -omega[2], omega[1]], [omega[2], 0.0, -omega[0]], [-omega[1], omega[0], 0.0]]
    )


def test_torque_free_asymmetric_body_matches_rotation_matrix_integration():
    """(10)-(15) integrated against an independent formulation: the rotation matrix
    (dR/dt = R hat(omega)) and the body angular momentum (dh/dt = h x omega,
    omega = J^-1 h). Kinetic energy and the fixed-frame angular momentum must be conserved."""
    tensor = _tensor(INERTIA)
    omega0 = np.array([0.3, 0.2, 2.0])  # near the stable major-axis spin: pitch stays small
    angles0 = np.array([0.2, 0.1, -0.3])  # psi, vartheta, varphi
    t_end = 10.0
    times = np.linspace(0.0, t_end, 201)

    def euler_form(_t, y):
        state = np.concatenate([np.zeros(3), y[:3], y[3:]])
        return np.array(state_rates(state, np.zeros(6), MASS, INERTIA, 0.0))[3:]

    def matrix_form(_t, y):
        rot = y[:9].reshape(3, 3)
        h = y[9:]
        omega = np.linalg.solve(tensor, h)
        return np.concatenate([(rot @ _hat(omega)).ravel(), np.cross(h, omega)])

    tol = {"rtol": 1e-11, "atol": 1e-12}
    euler = solve_ivp(
        euler_form, (0, t_end), np.concatenate([omega0, angles0]), t_eval=times, **tol
    )
    rot0 = body_to_fixed(*angles0)
    matrix = solve_ivp(
        matrix_form,
        (0, t_end),
        np.concatenate([rot0.ravel(), tensor @ omega0]),
        t_eval=times,
        method="DOP853",
        **tol,
    )
    assert euler.success and matrix.success
    assert np.max(np.abs(euler.y[4])) < 1.0  # precondition: far from the pitch singularity

    energy0 = 0.5 * omega0 @ tensor @ omega0
    momentum0 = rot0 @ tensor @ omega0
    for k in range(times.size):
        omega = euler.y[:3, k]
        rot = body_to_fixed(*euler.y[3:, k])
        omega_matrix = np.linalg.solve(tensor, matrix.y[9:, k])
        # both integrations hold ~1e-11 relative per unit time; over 10 s of a 2 rad/s spin
        # the accumulated difference is ~1e-9, so 1e-7 leaves margin without hiding a wrong
        # term (a wrong sign in (10)-(12) gives O(0.1) differences within a second)
        np.testing.assert_allclose(omega, omega_matrix, atol=1e-7)
        np.testing.assert_allclose(rot, matrix.y[:9, k].reshape(3, 3), atol=1e-7)
        # conservation to the integrator tolerance (relative 1e-11 per step, drift ~1e-9)
        assert abs(0.5 * omega @ tensor @ omega - energy0) < 1e-8 * energy0
        np.testing.assert_allclose(rot @ tensor @ omega, momentum0, atol=1e-8 * 10)


def test_translational_equations_give_newtons_law_in_the_fixed_frame():
    """(7)-(9) on a tumbling body: with a constant fixed-frame force F (given in body axes as
    C^T F) and gravity, the fixed-frame velocity C (u, v, w) must grow linearly,
    V0 + (F / m + g k) t, whatever the rotation."""
    gravity = 9.81
    force_fixed = np.array([3.0, -2.0, 1.0])
    omega0 = np.array([0.3, 0.2, 2.0])
    state0 = np.concatenate([[10.0, 1.0, -2.0], omega0, [0.2, 0.1, -0.3]])

    def rhs(_t, y):
        rot = body_to_fixed(*y[6:])
        loads = np.concatenate([rot.T @ force_fixed, np.zeros(3)])
        return np.array(state_rates(y, loads, MASS, INERTIA, gravity))

    t_end = 5.0
    times = np.linspace(0, t_end, 51)
    sol = solve_ivp(rhs, (0, t_end), state0, t_eval=times, rtol=1e-11, atol=1e-12)
    assert sol.success
    v0 = body_to_fixed(*state0[6:]) @ state0[:3]
    for k, t in enumerate(times):
        velocity = body_to_fixed(*sol.y[6:, k]) @ sol.y[:3, k]
        expected = v0 + (force_fixed / MASS + np.array([0, 0, gravity])) * t
        # velocities ~50 m/s integrated to rtol 1e-11 over 5 s: errors ~1e-8 m/s; a wrong
        # gravity or Coriolis term is off by O(1) m/s
        np.testing.assert_allclose(velocity, expected, atol=1e-6)


def test_euler_rates_refuse_the_pitch_singularity():
    with pytest.raises(TowflightError, match="singularity"):
        euler_angle_rates(0.1, 0.2, 0.3, math.pi / 2, 0.0)
    # just away from it the rates are finite
    assert all(math.isfinite(x) for x in euler_angle_rates(0.1, 0.2, 0.3, 1.5, 0.0))
