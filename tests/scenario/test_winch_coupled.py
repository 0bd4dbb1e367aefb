"""The winch beside the tow point in the loop (towflight/towpoint/winched.py, docs/winch.md).

A short version of issue 15's measure (scenarios/winch-step-payout.toml): a payout command
stepping to 10 m/s on a straight drogue tow. As u_c, the step is a snap load of about
u_c sqrt(EA mu) = 1.4 kN and the cable goes slack; through the motor winch the drum ramps at
its acceleration limit and the run completes with the length the ramp pays out.
"""

import pytest
import test_streaming

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.simulation import simulate

#: the streaming tests' fixture: few levels per chunk file
small_chunks = test_streaming.small_chunks

STEP = {
    "duration_s": 3.0,
    "dt_s": 0.1,
    "cable": {"length_m": 100.0, "nodes": 11},
    "tow": {
        "speed_m_s": 150.0,
        "payout_speed_m_s": {"times_s": [0.0, 0.5, 0.5], "values": [0.0, 0.0, 10.0]},
    },
}


def _run(model: str):
    raw = {**STEP, "winch": {"model": model, "max_acceleration_m_s2": 2.0}}
    return simulate(assemble.simulation(scenario_io.validate(raw)))


def test_the_schedule_step_goes_slack_and_the_motor_winch_ramps_through_it():
    scheduled = _run("schedule")
    assert scheduled.status == "failed" and "slack" in scheduled.message
    assert scheduled.simulated_time == pytest.approx(0.4)  # the step before the command

    motor = _run("motor")
    assert motor.status == "completed", motor.message
    last = motor.records[-1]
    # the step ending at t = 0.5 s holds the command of its end level (10 m/s), so the drum
    # ramps at exactly 2 m/s^2 from t = 0.4 s
    assert last.payout_speed == pytest.approx(2.0 * (3.0 - 0.4), abs=1e-9)
    assert last.cable_length == pytest.approx(100.0 + 0.5 * 2.0 * (3.0 - 0.4) ** 2, abs=1e-9)
    outputs = last.aircraft_outputs
    assert outputs["winch_drum_speed_rad_s"] == pytest.approx(last.payout_speed / 0.15)
    assert outputs["winch_slipping"] == 0.0 and outputs["winch_torque_limited"] == 0.0
    # the winch was advanced with the last level's tension at the aircraft end
    before = motor.records[-2]
    assert outputs["winch_tension_N"] == pytest.approx(before.tension[-1], rel=1e-12)
    print(
        f"[measured] 100 m drogue tow, payout command step to 10 m/s: schedule slack at "
        f"t = 0.5 s; motor winch completes, u_c {last.payout_speed:.3f} m/s, length "
        f"{last.cable_length:.3f} m, aircraft-end tension {before.tension[-1]:.0f} N"
    )


def test_a_motor_winch_run_resumes_identically(tmp_path, small_chunks):
    """The loop re-flies the tow point with the recorded forces on resume: the winch's state
    (drum speed, reference, integral, paid-out length) must come back bit for bit."""
    raw = {**STEP, "winch": {"model": "motor", "max_acceleration_m_s2": 2.0}}
    test_streaming._interrupt_and_resume(scenario_io.validate(raw), tmp_path, small_chunks + 3, 0.0)
