"""The six-degree-of-freedom module on the cable: steady tow, disturbance decay, cost."""

import numpy as np
import pytest
from settling import assert_settles, lateral_kick

from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.simulation import Run, Simulation
from towflight.towpoint.prescribed import PrescribedPath

ENV = Environment()
STILL = Schedule.constant(0.0)


def simulation(dt, duration, scheme="backward_euler", **params):
    body = ModuleBody(ModuleParameters(time_scheme=scheme, **params), ENV)
    tow = PrescribedPath(Schedule.constant(150.0), STILL, STILL)
    arc = graded_arc_lengths(500.0, 31, 1.15)
    return Simulation(CableProperties(), arc, body, tow, ENV, dt, duration)


@pytest.mark.parametrize("scheme", ["backward_euler", "trapezoidal"])
def test_module_on_the_cable_kicked_settles_back_to_equilibrium(scheme, measured):
    """Started from its equilibrium the run would not iterate at all; kicked, the cable and
    the module must find their way back to it."""
    reference = Run(simulation(0.1, 0.1, scheme), keep_records=True).run().records[0]
    outcome = Run(simulation(0.1, 30.0, scheme), disturbance=lateral_kick, keep_records=True).run()
    assert outcome.status == "completed", outcome.message
    assert min(r.iterations for r in outcome.records[1:]) >= 1 and outcome.jacobians >= 1
    t = np.array([r.time for r in outcome.records])
    tension = np.array(
        [np.max(np.abs(r.tension / reference.tension - 1.0)) for r in outcome.records]
    )
    pitch0, yaw0 = reference.body_outputs["body_pitch_rad"], reference.body_outputs["body_yaw_rad"]
    attitude = np.array(
        [
            max(
                abs(r.body_outputs["body_pitch_rad"] - pitch0),
                abs(r.body_outputs["body_yaw_rad"] - yaw0),
            )
            for r in outcome.records
        ]
    )
    measured(f"kicked module ({scheme}): peak tension change", float(tension.max()))
    measured(f"kicked module ({scheme}): tension change after 30 s", float(tension[-1]))
    measured(f"kicked module ({scheme}): attitude change after 30 s, rad", float(attitude[-1]))
    assert tension.max() > 1e-5 and attitude.max() > 5e-4  # the kick reaches the module
    assert_settles(t, tension, 0.01)
    assert_settles(t, attitude, 0.01)


def rate_kick(system, x):
    # pitch and yaw rate: with the cable at the centre of mass the attachment's velocity,
    # hence the matching rows, are unchanged, so the start stays consistent
    x[4] += 0.3  # q, rad/s
    x[5] += 0.2  # r, rad/s
    return x


@pytest.mark.parametrize("scheme", ["backward_euler", "trapezoidal"])
def test_attitude_disturbance_decays(scheme, measured):
    # dt = 0.01 s resolves the 19 rad/s weathercock (short-period) oscillation
    outcome = Run(simulation(0.01, 5.0, scheme), disturbance=rate_kick, keep_records=True).run()
    assert outcome.status == "completed", outcome.message
    t = np.array([r.time for r in outcome.records])
    pitch = np.array([r.body_outputs["body_pitch_rad"] for r in outcome.records])
    yaw = np.array([r.body_outputs["body_yaw_rad"] for r in outcome.records])
    for name, angle in (("pitch", pitch), ("yaw", yaw)):
        deviation = np.abs(angle - angle[0])
        early = deviation[t <= 1.0].max()
        late = deviation[t >= 4.0].max()
        measured(f"module {name} disturbance, late/early amplitude ({scheme})", float(late / early))
        # the free module's short period has damping ratio 0.14 at 19 rad/s: its amplitude
        # falls by e^-(0.14*19*3) ~ 3e-4 in 3 s; the cable only adds damping. 5 % allows
        # for the slower pendulum motion the kick also starts.
        assert early > 5e-3
        assert late < 0.05 * early, (name, early, late)


def test_offset_attachment_pitches_the_module(measured):
    """0.3 m ahead of and 0.02 m above the centre of mass: nose up. The body's equilibrium
    pitch is checked against an independent moment balance in tests/unit/test_module.py; here
    the cable-module system must start and stay at exactly that pitch."""
    offsets = {"attachment_x_m": 0.3, "attachment_z_m": -0.02}
    sim = simulation(0.1, 2.0, **offsets)
    outcome = Run(sim, keep_records=True).run()
    assert outcome.status == "completed", outcome.message
    pitch = np.array([r.body_outputs["body_pitch_rad"] for r in outcome.records])
    expected = sim.body.equilibrium(np.array([150.0, 0.0, 0.0])).state[7]
    measured(
        "offset attachment (0.3 m ahead, 0.02 m above): steady pitch, deg",
        float(np.degrees(pitch[0])),
    )
    assert expected > 1e-3
    # the discrete equilibrium solves the body rows to 1e-12 of their scale
    assert np.all(np.abs(pitch - expected) < 1e-9)
