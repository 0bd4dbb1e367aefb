"""Scenario tests of the cable core with a drogue: steady tow, convergence order, limits."""

import numpy as np
import pytest
from settling import assert_settles, lateral_kick

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths, refined_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Run, Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

ENV = Environment()
NO_TURN = Schedule.constant(0.0)


def tow(turn_rate=NO_TURN, speed=150.0):
    return PrescribedPath(Schedule.constant(speed), turn_rate, Schedule.constant(0.0))


def run(arc_length, dt, duration, turn_rate=NO_TURN, cable=None):
    sim = Simulation(
        cable or CableProperties(),
        arc_length,
        Drogue(31.0, 0.05, ENV),
        tow(turn_rate),
        ENV,
        dt,
        duration,
    )
    outcome = simulate(sim)
    assert outcome.status == "completed", outcome.message
    return outcome


def settling(records, reference):
    """Per level: the largest relative tension change and the body's displacement from its
    place behind the aircraft, against the undisturbed equilibrium ``reference``."""
    place = reference.body_position - reference.aircraft_position
    time = np.array([r.time for r in records])
    tension = np.array([np.max(np.abs(r.tension / reference.tension - 1.0)) for r in records])
    offset = np.array(
        [np.linalg.norm(r.body_position - r.aircraft_position - place) for r in records]
    )
    return time, tension, offset


@pytest.mark.parametrize("form", ["material", "printed"])
def test_straight_tow_disturbed_settles_back_to_equilibrium(form, measured):
    """A kicked straight tow returns to the equilibrium it started from (that start alone
    would not iterate: the equilibrium solves every step to the tolerance at once)."""

    def sim(duration):
        arc = graded_arc_lengths(500.0, 31, 1.15)
        cable = CableProperties(inertia_form=form)
        return Simulation(cable, arc, Drogue(31.0, 0.05, ENV), tow(), ENV, 0.1, duration)

    reference = simulate(sim(0.1)).records[0]  # the undisturbed equilibrium
    outcome = Run(sim(30.0), disturbance=lateral_kick).run()
    assert outcome.status == "completed", outcome.message
    # it iterates, every step
    assert min(r.iterations for r in outcome.records[1:]) >= 1 and outcome.jacobians >= 1
    time, tension, offset = settling(outcome.records, reference)
    measured(f"kicked straight tow ({form}): peak body displacement, m", float(offset.max()))
    measured(f"kicked straight tow ({form}): displacement after 30 s, m", float(offset[-1]))
    measured(f"kicked straight tow ({form}): tension change after 30 s", float(tension[-1]))
    assert offset.max() > 0.1 and tension.max() > 1e-4  # the kick moves body and tension
    # the body keeps its place behind the aircraft: it returns there, and the tension to its
    # equilibrium value (measured: 5.8 % and 0.5 % of the peaks over the last 5 s of 30 s;
    # the body swings back on a ~20 s period, damped by the cable's and its own drag)
    assert_settles(time, offset, 0.1)
    assert_settles(time, tension, 0.02)


TURN_ENTRY = Schedule((1.0, 3.0), (0.0, 0.0748), "cosine")


def history(outcome):
    records = outcome.records
    return (
        np.array([r.tension[-1] for r in records]),
        np.array([r.tension[0] for r in records]),
        np.array([r.body_position for r in records]),
    )


def test_second_order_in_time_on_a_turn_with_cosine_entry(measured):
    """Errors against dt/32 in the max over the run of T(L), T(0) and the body's position."""
    mesh = graded_arc_lengths(500.0, 31, 1.15)
    fine_dt = 0.2 / 32
    reference = history(run(mesh, fine_dt, 6.0, TURN_ENTRY))
    errors = []
    for dt in (0.2, 0.1, 0.05):
        stride = int(round(dt / fine_dt))
        coarse = history(run(mesh, dt, 6.0, TURN_ENTRY))
        errors.append(
            [np.max(np.abs(a - b[::stride])) for a, b in zip(coarse, reference, strict=True)]
        )
    errors = np.array(errors)
    finest = np.log2(errors[1] / errors[2])
    for name, order in zip(("T(L)", "T(0)", "body position"), finest, strict=True):
        measured(f"order in dt, {name}", float(order))
    # second order: the last halving divides every error by ~4 (2^2); pre-asymptotic terms
    # of the oscillating tensions leave +-0.3 in the exponent, the smooth path +-0.1
    assert abs(finest[0] - 2) < 0.3 and abs(finest[1] - 2) < 0.3, finest
    assert abs(finest[2] - 2) < 0.1, finest
    assert np.all(errors[0] > errors[1]) and np.all(errors[1] > errors[2])


def test_second_order_in_element_size_on_a_turn_with_cosine_entry(measured):
    """Nested meshes (each element halved at ratio sqrt(1.15)) against the 8-fold mesh."""
    reference = history(run(refined_arc_lengths(500.0, 31, 1.15, 8), 0.05, 6.0, TURN_ENTRY))
    errors = []
    for factor in (1, 2, 4):
        h = history(run(refined_arc_lengths(500.0, 31, 1.15, factor), 0.05, 6.0, TURN_ENTRY))
        errors.append([np.max(np.abs(a - b)) for a, b in zip(h, reference, strict=True)])
    errors = np.array(errors)
    # against an 8-fold reference a p = 2 error gives ratios (1 - 1/64)/(1/4 - 1/64) = 4.2
    # and (1/4 - 1/64)/(1/16 - 1/64) = 5.0, exponents 2.07 and 2.32
    first = np.log2(errors[0] / errors[1])
    second = np.log2(errors[1] / errors[2])
    for name, a, b in zip(("T(L)", "T(0)", "body position"), first, second, strict=True):
        measured(f"order in ds, {name} (expect 2.07, 2.32)", f"{a:.3f}, {b:.3f}")
    assert np.all(np.abs(first - 2.07) < 0.3), first
    assert np.all(np.abs(second - 2.32) < 0.3), second
