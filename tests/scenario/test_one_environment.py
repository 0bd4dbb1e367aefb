"""One environment: a simulation built in code puts its body in the simulation's air.

The drogue (and the module) carry an environment of their own for use on their own; inside a
``Simulation`` the cable and the body must see the same air, gravity and wind, or the start is
the equilibrium of two different worlds (issue 12: a drogue left at its default 1.22 kg/m^3
under a 0.6 kg/m^3 cable gave a body-end tension of 751 N where 454 N is consistent).
"""

import math

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Run, Simulation
from towflight.towpoint.prescribed import PrescribedPath

STILL = Schedule.constant(0.0)
SPEED = 150.0
MASS, DRAG_AREA = 31.0, 0.05


def _run(body, env: Environment):
    tow = PrescribedPath(Schedule.constant(SPEED), STILL, STILL)
    sim = Simulation(
        CableProperties(), graded_arc_lengths(500.0, 31, 1.15), body, tow, env, 0.1, 0.2
    )
    return sim, Run(sim, keep_records=True).run()


def test_the_drogue_flies_in_the_simulations_air() -> None:
    env = Environment(air_density=0.6)
    sim, outcome = _run(Drogue(mass=MASS, drag_area=DRAG_AREA), env)  # drogue's own env: 1.22
    assert outcome.status == "completed", outcome.message
    assert sim.body.env is env
    # straight steady flight: the cable holds the drogue's weight and its drag at the tow speed,
    # written out here from the momentum balance, not taken from the code
    drag = 0.5 * 0.6 * DRAG_AREA * SPEED**2
    steady = math.hypot(drag, MASS * env.gravity)
    assert steady == pytest.approx(454.3, abs=0.1)
    # the start is the box scheme's discrete steady state, within 1e-5 of the continuous one
    # here (measured 8e-6); the trap this guards against is 65 % off (751 N)
    for record in outcome.records:  # t = 0 and the steps after: it stays there
        assert record.tension[0] == pytest.approx(steady, rel=5e-5)


def test_the_module_flies_in_the_simulations_air_and_wind() -> None:
    env = Environment(air_density=0.6, wind=np.array([0.0, 5.0, 0.0]))
    sim, outcome = _run(ModuleBody(), env)
    assert outcome.status == "completed", outcome.message
    assert sim.body.environment is env
    # the module's steady cable force in that air (its own equilibrium, which the module's
    # unit tests check against the force and moment balance) is the cable's end tension
    expected = ModuleBody(environment=env).equilibrium(np.array([SPEED, 0.0, 0.0]))
    tension = float(np.linalg.norm(expected.cable_force))
    assert outcome.records[0].tension[0] == pytest.approx(tension, rel=1e-6)
    default_air = ModuleBody().equilibrium(np.array([SPEED, 0.0, 0.0]))
    assert abs(tension - np.linalg.norm(default_air.cable_force)) > 50.0  # the test can fail
