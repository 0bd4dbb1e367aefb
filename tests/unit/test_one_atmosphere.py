"""One atmosphere for cable, body and aircraft: the density at each node's own altitude,
against an independent integration, and the scenario rules that keep a coupled run in one air.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from towflight import assemble
from towflight.air import node_depths, prepare_node_density
from towflight.atmosphere import calibrated_airspeed, isa_density, speed_of_sound
from towflight.body.drogue import Drogue
from towflight.cable.box_scheme import node_velocities
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import ScenarioError
from towflight.scenario import validate
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import discrete_equilibrium, straight_equilibrium

ALTITUDE = 3000.0
DOWN = np.array([0.0, 0.0, 1.0])


def layered_steady_tension(cable, env, drogue, velocity, length):
    """Steady d(T tau)/ds + F = 0 and dR/ds = (1 + eT) tau, integrated from the body for the
    force P = T tau and the position R, each point's drag at the density of its own depth
    (the body's too); the body's depth is shot for R(L) = 0, the aircraft at the origin.
    Written without the cable triad or the scheme (vector form). Returns T(L) and z(0)."""

    def rho(z):
        return float(isa_density(env.isa_origin_altitude_m - z))

    def rhs(_s, state):
        P, R = state[:3], state[3:]
        T = np.linalg.norm(P)
        tau = P / T
        along = velocity @ tau
        across = velocity - along * tau
        d = cable.diameter * np.sqrt(1 + cable.compliance * T)
        drag = (
            0.5
            * rho(R[2])
            * d
            * (
                np.pi * cable.drag_coeff_tangential * along * abs(along) * tau
                + cable.drag_coeff_normal * np.linalg.norm(across) * across
            )
        )
        F = cable.mass_per_length * env.gravity * DOWN - drag
        return np.concatenate([-F, (1 + cable.compliance * T) * tau])

    z_body = 0.0
    for _ in range(30):
        P0 = 0.5 * rho(z_body) * drogue.drag_area * np.linalg.norm(velocity) * velocity
        P0 = P0 - drogue.mass * env.gravity * DOWN
        start = np.concatenate([P0, [0.0, 0.0, z_body]])
        sol = solve_ivp(rhs, (0, length), start, method="DOP853", rtol=1e-12, atol=1e-10)
        end = sol.y[:, -1]
        if abs(end[5]) < 1e-9:
            break
        z_body -= end[5]
    return float(np.linalg.norm(end[:3])), z_body


def test_each_node_feels_the_density_of_its_own_altitude(measured):
    """The discrete equilibrium with per-node density against the independent layered
    integration: 3000 m of cable at 100 m/s hangs 814 m, 8 % in density. The uniform
    atmosphere at the tow altitude is off by the layering's whole effect (40 N), the scheme
    by its mesh error only (1 mN on 81 nodes graded 1.05)."""
    cable = CableProperties(length=3000.0)
    env = Environment.standard(ALTITUDE)
    drogue = Drogue(mass=31.0, drag_area=0.05, env=env)
    velocity = np.array([100.0, 0.0, 0.0])
    reference, z_body = layered_steady_tension(cable, env, drogue, velocity, cable.length)

    results = {}
    for nodes in (41, 81):
        system = StepSystem(cable, graded_arc_lengths(3000.0, nodes, 1.05), drogue, env)
        x = straight_equilibrium(system, velocity)
        depth = node_depths(system, x, np.zeros(3))
        np.testing.assert_allclose(system.node_density, isa_density(ALTITUDE - depth), rtol=1e-10)
        results[nodes] = (system.split(x)[1][0, -1], depth[0])
    uniform = StepSystem(
        cable,
        graded_arc_lengths(3000.0, 81, 1.05),
        Drogue(31.0, 0.05, env=Environment(env.air_density)),
        Environment(env.air_density),
    )
    uniform_tension = uniform.split(discrete_equilibrium(uniform, velocity))[1][0, -1]
    error_41 = abs(results[41][0] - reference)
    error_81 = abs(results[81][0] - reference)
    measured("layered steady: aircraft-end tension (independent), N", reference)
    measured("layered steady: body depth (independent), m", z_body)
    measured("layered steady: tension error, 41 nodes, N", error_41)
    measured("layered steady: tension error, 81 nodes, N", error_81)
    measured(
        "layered steady: uniform-density tension minus layered, N", uniform_tension - reference
    )
    assert z_body > 300.0  # the cable really spans a range of densities
    measured("layered steady: body depth error, 81 nodes, m", results[81][1] - z_body)
    assert abs(results[81][1] - z_body) < 0.01  # of 814 m
    assert error_81 < 1e-3 * abs(uniform_tension - reference)
    assert error_81 < error_41  # the mesh error falls with refinement


def test_the_step_density_is_the_half_step_predictor():
    cable = CableProperties()
    env = Environment.standard(ALTITUDE)
    drogue = Drogue(mass=31.0, drag_area=0.05, env=env)
    system = StepSystem(cable, graded_arc_lengths(500.0, 11, 1.15), drogue, env)
    x = straight_equilibrium(system, np.array([150.0, 0.0, 5.0]))  # a descent: nodes move down
    aircraft = np.array([10.0, 0.0, -20.0])
    prepare_node_density(system, x, aircraft, 0.1)
    depth = node_depths(system, x, aircraft) + 0.05 * node_velocities(system.split(x)[1])[:, 2]
    np.testing.assert_allclose(system.node_density, isa_density(ALTITUDE - depth), rtol=1e-12)
    body = system.body_in_air()
    assert body.env.air_density == pytest.approx(system.node_density[0], rel=1e-15)
    # a uniform atmosphere sets nothing
    uniform = StepSystem(cable, system.arc_length, drogue, Environment())
    prepare_node_density(uniform, x, aircraft, 0.1)
    assert uniform.node_density is None and uniform.body_in_air() is drogue


def test_isa_is_vectorised_and_calibrated_airspeed_has_its_limits():
    altitudes = np.array([0.0, 3000.0, 11000.0, 15000.0])
    np.testing.assert_allclose(isa_density(altitudes), [isa_density(a) for a in altitudes])
    assert speed_of_sound(0.0) == pytest.approx(340.294, abs=1e-3)  # US 1976 table
    # the table's 11 km is geopotential: 11019 m geometric
    assert speed_of_sound(11019.07) == pytest.approx(295.07, abs=0.01)
    assert calibrated_airspeed(100.0, 0.0) == pytest.approx(100.0, rel=1e-12)
    # low Mach: CAS -> EAS = TAS sqrt(sigma)
    sigma = isa_density(3000.0) / isa_density(0.0)
    assert calibrated_airspeed(20.0, 3000.0) == pytest.approx(20.0 * sigma**0.5, rel=2e-4)


# ------------------------------------------------------------------ scenario rules
def test_jsbsim_mode_uses_the_standard_atmosphere_unless_told_otherwise():
    flown = validate({"tow": {"mode": "jsbsim", "altitude_m": 3000.0}})
    assert flown["environment"]["atmosphere"] == "isa"
    assert validate({})["environment"]["atmosphere"] == "uniform"
    env = assemble.environment(flown)
    assert env.layered and env.density_at(np.array([100.0]))[0] == pytest.approx(
        isa_density(2900.0)
    )


@pytest.mark.parametrize(
    "raw, keys",
    [
        ({"environment": {"atmosphere": "uniform"}}, ["[environment] atmosphere", "[tow] mode"]),
        ({"dt_s": 0.105}, ["dt_s", "[tow] jsbsim_dt_s"]),
        ({"environment": {"wind_m_s": [0.0, 0.0, 1.0]}}, ["[environment] wind_m_s"]),
        ({"tow": {"tow_point": "left_pod", "tow_point_m": [-7.0, 0.0, 0.0]}}, ["tow_point_m"]),
    ],
)
def test_combinations_a_flown_aircraft_cannot_match_are_refused(raw, keys):
    raw = {**raw, "tow": {"mode": "jsbsim", **raw.get("tow", {})}}
    with pytest.raises(ScenarioError) as error:
        validate(raw)
    for key in keys:
        assert key in str(error.value)


def test_a_whole_multiple_of_the_jsbsim_step_is_accepted():
    assert validate({"dt_s": 0.05, "tow": {"mode": "jsbsim"}})["dt_s"] == 0.05
    assert validate({"dt_s": 0.02, "tow": {"mode": "jsbsim", "jsbsim_dt_s": 0.005}})


@pytest.mark.parametrize(
    "speed, altitude, what",
    [(280.0, 3000.0, "Mach 0.8"), (190.0, 500.0, "KCAS")],
)
def test_speeds_past_vmo_or_mmo_are_refused(speed, altitude, what):
    sc = validate({"tow": {"mode": "jsbsim", "speed_m_s": speed, "altitude_m": altitude}})
    with pytest.raises(ScenarioError, match=r"\[tow\] speed_m_s") as error:
        assemble.tow_point(sc)
    assert what in str(error.value)


def test_pods_only_on_an_aircraft_that_has_them():
    sc = validate({"tow": {"mode": "jsbsim", "aircraft": "global5000", "tow_point": "left_pod"}})
    with pytest.raises(ScenarioError, match="tow_point"):
        assemble.tow_point(sc)
