"""The steady cable: against an independent vector-form integration, an analytic limit, and
the discrete steady state of the scheme against the continuous one."""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from towflight.body.drogue import Drogue
from towflight.cable.box_scheme import node_positions
from towflight.cable.mesh import graded_arc_lengths, refined_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.simulation.step_system import StepSystem
from towflight.steady.cable_ode import continuous_equilibrium
from towflight.steady.straight import discrete_equilibrium


def vector_form_steady(cable, env, drogue, velocity, s_eval):
    """Steady balance d(T tau)/ds + F = 0 integrated for the force vector P = T tau.

    Written without the cable triad: the drag splits the air-relative velocity into its
    components along and across tau directly.
    """
    rel = velocity - env.wind

    def rhs(_s, P):
        T = np.linalg.norm(P)
        tau = P / T
        along = rel @ tau
        across = rel - along * tau
        d = cable.diameter * np.sqrt(1 + cable.compliance * T)
        drag = (
            0.5
            * env.air_density
            * d
            * (
                np.pi * cable.drag_coeff_tangential * along * abs(along) * tau
                + cable.drag_coeff_normal * np.linalg.norm(across) * across
            )
        )
        F = cable.mass_per_length * env.gravity * np.array([0, 0, 1.0]) - drag
        return -F

    air = velocity - env.wind
    P0 = 0.5 * env.air_density * drogue.drag_area * np.linalg.norm(
        air
    ) * air - drogue.mass * env.gravity * np.array([0, 0, 1.0])
    sol = solve_ivp(rhs, (0, s_eval[-1]), P0, t_eval=s_eval, method="DOP853", rtol=1e-12, atol=1e-9)
    P = sol.y
    T = np.linalg.norm(P, axis=0)
    t = -P / T
    return T, np.arctan2(-t[1], -t[0]), np.arcsin(t[2])


@pytest.mark.parametrize(
    "velocity, wind",
    [((150.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((140.0, 40.0, -5.0), (8.0, -6.0, 0.5))],
)
def test_steady_profile_matches_vector_form(velocity, wind, measured):
    env = Environment(wind=np.array(wind))
    cable = CableProperties()
    drogue = Drogue(31.0, 0.05, env)
    s = graded_arc_lengths(500.0, 31, 1.15)
    system = StepSystem(cable, s, drogue, env)
    _, y = system.split(continuous_equilibrium(system, np.array(velocity)))
    T, theta, phi = vector_form_steady(cable, env, drogue, np.array(velocity), s)
    measured(
        f"steady vs vector form, T relative, wind {wind[0]:g}", float(np.max(np.abs(y[0] / T - 1)))
    )
    # both integrations run at rtol 1e-12: agreement to 1e-9 leaves room for their errors only
    assert np.allclose(y[0], T, rtol=1e-9)
    assert np.allclose(y[1], theta, atol=1e-9)
    assert np.allclose(y[2], phi, atol=1e-9)
    # and the profile is not trivial: the tension grows by several per cent along the cable
    assert T[-1] / T[0] > 1.05


def test_weightless_cable_in_line_with_the_flow_analytic(measured):
    """g = 0, flow along the cable: only skin friction, T_s = k sqrt(1 + eT) in closed form."""
    env = Environment(gravity=0.0)
    cable = CableProperties(compliance=2e-5)  # a stretchy cable, so sqrt(1 + eT) matters
    drogue = Drogue(31.0, 0.05, env)
    U = 150.0
    s = graded_arc_lengths(500.0, 31, 1.15)
    system = StepSystem(cable, s, drogue, env)
    k = 0.5 * env.air_density * np.pi * cable.diameter * cable.drag_coeff_tangential * U**2
    e = cable.compliance
    T0 = 0.5 * env.air_density * drogue.drag_area * U**2

    def T_exact(x):
        return ((np.sqrt(1 + e * T0) + 0.5 * e * k * x) ** 2 - 1) / e

    _, y = system.split(continuous_equilibrium(system, np.array([U, 0.0, 0.0])))
    measured(
        "analytic skin-friction limit, T relative", float(np.max(np.abs(y[0] / T_exact(s) - 1)))
    )
    assert np.allclose(y[0], T_exact(s), rtol=1e-10)
    assert np.allclose(y[1:3], 0.0, atol=1e-12)
    _, yd = system.split(discrete_equilibrium(system, np.array([U, 0.0, 0.0])))
    # midpoint rule on T_s = k sqrt(1 + eT): error ~ ds^3 e^2 k T''' per cell, < 1e-6 N here
    assert np.allclose(yd[0], T_exact(s), atol=1e-6)
    # the body trails by the stretched length integral of (1 + eT) ds
    stretched, _ = quad(lambda x: 1 + e * T_exact(x), 0.0, 500.0, epsabs=1e-12)
    body = node_positions(yd, np.diff(s), e, np.zeros(3))[0]
    # trapezoid error bound: sum ds^3 / 12 * max |e T''|, with T'' = k^2 e / 2 (from T_s)
    bound = np.sum(np.diff(s) ** 3) / 12 * e * (k**2 * e / 2)
    assert body[0] == pytest.approx(-stretched, abs=1.1 * bound)
    assert bound < 1e-4  # and the bound is tight enough to mean something
    assert abs(body[1]) < 1e-12 and abs(body[2]) < 1e-12


def test_discrete_steady_state_differs_from_continuous_by_ds_squared(measured):
    env = Environment()
    cable = CableProperties()
    velocity = np.array([150.0, 0.0, 0.0])
    differences = []
    for factor in (1, 2, 4):
        s = refined_arc_lengths(500.0, 31, 1.15, factor)
        system = StepSystem(cable, s, Drogue(31.0, 0.05, env), env)
        _, yc = system.split(continuous_equilibrium(system, velocity))
        _, yd = system.split(discrete_equilibrium(system, velocity))
        differences.append(np.max(np.abs(yd[0] - yc[0])))
    ratios = np.array(differences[:-1]) / np.array(differences[1:])
    measured("discrete - continuous steady T, ratio per halving", float(ratios[-1]))
    # halving every element divides an O(ds^2) difference by 4; higher-order terms are
    # ~ds/L ~ 1 % of it on these meshes
    assert np.allclose(ratios, 4.0, rtol=0.05), ratios
    assert differences[0] > 1e-4  # a real difference, far above the solver tolerance
