"""Wave speeds of the discretised cable against the theory of a taut elastic string.

A smooth (half-cosine) change of the tow velocity sends a front down the cable; the time its
half-level takes between two nodes is compared with the distance over the wave speed.
Uniform meshes, so that the front is equally resolved along its path.
"""

import numpy as np
from scipy.integrate import trapezoid

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Simulation, simulate
from towflight.towpoint.prescribed import PrescribedPath

ENV = Environment()
STILL = Schedule.constant(0.0)


def crossing_time(t, signal, level):
    """First time the signal passes ``level`` (linear interpolation between steps)."""
    k = int(np.argmax(signal > level if level > 0 else signal < level))
    assert k > 0, "the front never arrived"
    return t[k - 1] + (level - signal[k - 1]) / (signal[k] - signal[k - 1]) * (t[k] - t[k - 1])


def run(cable, nodes, dt, duration, speed, climb):
    arc = graded_arc_lengths(500.0, nodes, 1.0)
    tow = PrescribedPath(speed, STILL, climb)
    outcome = simulate(Simulation(cable, arc, Drogue(31.0, 0.05, ENV), tow, ENV, dt, duration))
    assert outcome.status == "completed", outcome.message
    return arc, outcome.records


def test_axial_wave_speed(measured):
    # no skin friction, so the front is not damped on its way (damping would bias the
    # half-level crossing earlier)
    cable = CableProperties(drag_coeff_tangential=0.0)
    speed_step = Schedule((0.005, 0.015), (150.0, 150.5), "cosine")
    arc, records = run(cable, 201, 0.00025, 0.2, speed_step, STILL)
    t = np.array([r.time for r in records])
    tension = np.array([r.tension for r in records])
    level = 0.5 * (tension[int(0.03 / 0.00025), -1] - tension[0, -1])
    a, b = np.argmin(np.abs(arc - 400.0)), np.argmin(np.abs(arc - 150.0))
    travel = crossing_time(t, tension[:, b] - tension[0, b], level) - crossing_time(
        t, tension[:, a] - tension[0, a], level
    )
    expected = (arc[a] - arc[b]) / cable.axial_wave_speed()  # 4690 m/s: 53 ms over 250 m
    # the front (0.01 s ~ 47 m) spans ~19 elements; the box scheme's dispersion on it and
    # the level interpolation stay within a few tenths of a per cent (measured 0.2 %)
    measured("axial wave travel time / (distance / 1/sqrt(e mu))", float(travel / expected))
    assert abs(travel / expected - 1.0) < 0.01, (travel, expected)


def test_transverse_wave_speed(measured):
    cable = CableProperties()
    climb_step = Schedule((0.05, 0.15), (0.0, 1.0), "cosine")
    arc, records = run(cable, 101, 0.005, 3.5, Schedule.constant(150.0), climb_step)
    t = np.array([r.time for r in records])
    vertical = np.array([r.velocity[:, 2] for r in records])
    tension = records[0].tension
    a, b = np.argmin(np.abs(arc - 450.0)), np.argmin(np.abs(arc - 250.0))
    travel = crossing_time(t, vertical[:, b] - vertical[0, b], -0.5) - crossing_time(
        t, vertical[:, a] - vertical[0, a], -0.5
    )
    # the tension varies along the cable, so the travel time is the integral of ds / c(s)
    speed = cable.transverse_wave_speed(tension)
    expected = trapezoid(1.0 / speed[b : a + 1], arc[b : a + 1])  # ~1.07 s over 200 m
    # normal drag damps and slightly disperses the front; measured agreement 0.1 %
    measured("transverse wave travel time / integral ds / c", float(travel / expected))
    assert abs(travel / expected - 1.0) < 0.01, (travel, expected)
