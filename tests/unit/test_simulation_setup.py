"""Building a simulation in code: the cable length is one quantity (the mesh's end)."""

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

ENV = Environment()


def simulation(cable: CableProperties, arc_length: np.ndarray, duration: float = 0.2):
    still = Schedule.constant(0.0)
    tow = PrescribedPath(Schedule.constant(150.0), still, still)
    return Simulation(cable, arc_length, Drogue(31.0, 0.05, ENV), tow, ENV, 0.1, duration)


def test_a_cable_longer_than_its_mesh_is_refused_at_construction():
    """The trap of issue 12: CableProperties(length=600) on a 500 m mesh used to fail at
    t = 0.1 s with a message about the winch's payout; now the construction says what is wrong."""
    with pytest.raises(ValueError, match=r"length = 600 m\) differs from the mesh's") as caught:
        simulation(CableProperties(length=600.0), graded_arc_lengths(500.0, 31, 1.15))
    assert "arc_length[-1] = 500 m" in str(caught.value)


@pytest.mark.parametrize(
    "arc_length, words",
    [
        (np.array([0.0, 250.0]), "3 or more nodes"),
        (np.array([1.0, 250.0, 500.0]), "start at 0"),
        (np.array([0.0, 300.0, 200.0, 500.0]), "increase strictly"),
    ],
)
def test_a_mesh_that_is_no_cable_is_refused(arc_length, words):
    with pytest.raises(ValueError, match=words):
        simulation(CableProperties(length=500.0), arc_length)


def test_the_run_takes_its_length_from_the_mesh():
    """A length equal to the mesh's up to rounding is accepted, and the run's length is the
    mesh's end exactly (no payout: it stays there)."""
    arc = graded_arc_lengths(500.0, 21, 1.15)
    sim = simulation(CableProperties(length=500.0 * (1.0 + 1e-12)), arc)
    assert sim.initial_length == 500.0
    outcome = simulate(sim)
    assert outcome.status == "completed", outcome.message
    assert [r.cable_length for r in outcome.records] == [500.0] * 3
