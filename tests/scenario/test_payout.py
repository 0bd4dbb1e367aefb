"""Payout and retrieval: length bookkeeping, node counts, no tension jumps at remeshing."""

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.cable.mesh import GradedMesh, graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath
from towflight.winch.schedule import ScheduleWinch

ENV = Environment()
STILL = Schedule.constant(0.0)
PAPER_PAYOUT = Schedule((10.0, 20.0, 110.0, 120.0), (0.0, 10.0, 10.0, 0.0))
PAPER_RETRIEVAL = Schedule((10.0, 20.0, 30.0, 40.0), (0.0, -15.0, -15.0, 0.0), "cosine")


def straight_run(payout, duration, dt=0.1, turn=STILL):
    tow = PrescribedPath(Schedule.constant(150.0), turn, STILL)
    sim = Simulation(
        CableProperties(),
        graded_arc_lengths(500.0, 31, 1.15),
        Drogue(31.0, 0.05, ENV),
        tow,
        ENV,
        dt,
        duration,
        mesh=GradedMesh.for_cable(500.0, 31, 1.15),
        winch=ScheduleWinch(payout),
    )
    outcome = simulate(sim)
    assert outcome.status == "completed", outcome.message
    return outcome


def test_length_is_the_initial_length_plus_the_paid_out_integral():
    outcome = straight_run(PAPER_RETRIEVAL, 45.0)
    for record in outcome.records:
        expected = 500.0 + PAPER_RETRIEVAL.integral(0.0, record.time)
        # the schedule's closed-form integral: equal to rounding
        assert record.cable_length == pytest.approx(expected, abs=1e-9)
        assert record.arc_length[-1] == record.cable_length
    assert outcome.records[-1].cable_length == pytest.approx(200.0, abs=1e-9)


def test_paper_payout_goes_from_31_to_39_nodes_and_1500_m(measured):
    outcome = straight_run(PAPER_PAYOUT, 125.0)
    counts = [r.node_count for r in outcome.records]
    assert counts[0] == 31 and counts[-1] == 39
    assert outcome.records[-1].cable_length == pytest.approx(1500.0, abs=1e-9)
    assert np.all(np.diff(counts) >= 0)  # paying out only ever inserts
    last = outcome.records[-1]
    # the body-end nodes kept their places: the grading is still geometric
    assert np.allclose(np.diff(last.arc_length)[1:-1] / np.diff(last.arc_length)[:-2], 1.15)
    measured("paper payout: nodes at 500 m -> 1500 m", f"{counts[0]} -> {counts[-1]}")


def test_paper_retrieval_ends_at_200_m_with_25_nodes(measured):
    outcome = straight_run(PAPER_RETRIEVAL, 45.0)
    counts = [r.node_count for r in outcome.records]
    # ideal nodes below 200 m: s_23 = 183.2 m, then the end node at 200 m
    assert counts[0] == 31 and counts[-1] == 25
    assert np.all(np.diff(counts) <= 0)
    measured("paper retrieval: nodes at 500 m -> 200 m", f"{counts[0]} -> {counts[-1]}")


def remesh_jumps(outcome, half_window=15):
    """At every step where the node count changes, the largest departure of the tension at
    either end from a quadratic trend fitted to the 3 s around it (the step itself and its
    neighbours left out of the fit), relative to the tension."""
    t = np.array([r.time for r in outcome.records])
    counts = np.array([r.node_count for r in outcome.records])
    jumps = []
    for end in (0, -1):
        tension = np.array([r.tension[end] for r in outcome.records])
        for k in np.flatnonzero(np.diff(counts)) + 1:
            if k < half_window or k + half_window >= t.size:
                continue
            fit = np.r_[k - half_window : k - 1, k + 2 : k + half_window]
            trend = np.polyfit(t[fit] - t[k], tension[fit], 2)
            near = np.arange(k - 1, k + 2)
            jumps.append(
                np.max(np.abs(tension[near] - np.polyval(trend, t[near] - t[k]))) / tension[k]
            )
    return np.array(jumps)


def test_no_tension_jump_at_node_insertion(measured):
    # straight flight, payout ramped up smoothly, then 10 m/s: nine insertions
    outcome = straight_run(Schedule((0.0, 10.0), (0.0, 10.0), "cosine"), 100.0)
    jumps = remesh_jumps(outcome)
    assert jumps.size >= 12  # both ends at 6+ insertions: the test looked at them
    measured("largest tension jump at a node insertion (relative)", float(jumps.max()))
    assert jumps.max() < 0.002  # the bound: 0.2 % of the tension


def test_no_tension_jump_at_node_removal(measured):
    outcome = straight_run(Schedule((0.0, 10.0), (0.0, -3.0), "cosine"), 100.0)
    jumps = remesh_jumps(outcome)
    assert jumps.size >= 8
    measured("largest tension jump at a node removal (relative)", float(jumps.max()))
    assert jumps.max() < 0.002


def test_second_order_in_time_with_payout_and_an_insertion(measured):
    """A turn and a payout ramp together, across a node insertion (t ~ 4.3 s): the body's
    path converges at second order, the moving end cell included."""
    turn = Schedule((1.0, 3.0), (0.0, 0.0748), "cosine")
    payout = Schedule((1.0, 3.0), (0.0, 10.0), "cosine")
    fine = 0.2 / 32

    def path(dt):
        outcome = straight_run(payout, 8.0, dt, turn)
        assert outcome.records[-1].node_count == 32  # the insertion happened
        return np.array([r.body_position for r in outcome.records])

    reference = path(fine)
    errors = []
    for dt in (0.2, 0.1, 0.05):
        stride = int(round(dt / fine))
        errors.append(np.max(np.abs(path(dt) - reference[::stride])))
    order = np.log2(errors[1] / errors[2])
    measured("order in dt with payout and insertion, body path", float(order))
    # measured 1.99 and 2.02; without the moving-end term y_t = y_t|nodes - sdot y_s it is 1.3-1.7
    assert abs(order - 2.0) < 0.1
    assert abs(np.log2(errors[0] / errors[1]) - 2.0) < 0.15
