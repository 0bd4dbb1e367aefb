"""The winch beside the tow point in the loop (simulation/loop.py, towflight/winch/, docs/winch.md).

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


@pytest.mark.parametrize(
    "winch",
    [
        {"model": "motor", "max_acceleration_m_s2": 2.0, "max_jerk_m_s3": 3.0},
        {"model": "constant_tension", "tension_setpoint_N": 700.0},
    ],
    ids=["motor-jerk", "constant-tension"],
)
def test_a_winch_run_resumes_identically(tmp_path, small_chunks, winch):
    """The winch's state (drum speed, reference and its rate, the integrals, the paid-out
    length) is saved in the checkpoint and restored: the resumed results folder is the
    uninterrupted one byte for byte (the test fails if any of it were lost: the drum would
    restart from rest)."""
    raw = {**STEP, "winch": winch}
    test_streaming._interrupt_and_resume(scenario_io.validate(raw), tmp_path, small_chunks + 3, 0.0)


def test_compare_winch_models_end_to_end(tmp_path, capsys):
    """``towflight compare --winch``: one results folder per model, the tables and figures;
    the schedule's slack is reported, the motor's +2.89 m of payout (2 m/s^2 from 0.4 s) and
    the jerk-limited motor's smaller payout measured."""
    import csv

    from towflight.cli import main

    path = tmp_path / "step.toml"
    path.write_text(
        'name = "step"\nduration_s = 2.1\ndt_s = 0.1\n[cable]\nlength_m = 100.0\nnodes = 11\n'
        "[tow]\nspeed_m_s = 150.0\n"
        "payout_speed_m_s = { times_s = [0.0, 0.5, 0.5], values = [0.0, 0.0, 10.0] }\n"
        "[winch]\nmax_acceleration_m_s2 = 2.0\n"
    )
    out = tmp_path / "cmp"
    argv = ["compare", str(path), "--winch", "schedule,motor,motor:max_jerk_m_s3=4", "--out"]
    assert main([*argv, str(out), "--quiet"]) == 1  # the schedule run failed
    err = capsys.readouterr().err
    assert "the schedule run failed" in err and "slack" in err
    for label in ("schedule", "motor", "motor-max_jerk_m_s3=4"):
        assert (out / label / "timeseries.csv").is_file()
    with open(out / "winch_comparison.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    run = {r["winch"]: r for r in rows if r["scope"] == "run"}
    assert run["schedule"]["status"] == "failed" and run["motor"]["status"] == "completed"
    # the motor ramps at 2 m/s^2 from t = 0.4 s: 0.5 a (2.1 - 0.4)^2 = 2.89 m paid out
    # (the CSV's six significant digits)
    assert float(run["motor"]["final_cable_length_m"]) == pytest.approx(102.89, rel=1e-6)
    assert float(run["motor"]["drum_speed_max_rad_s"]) == pytest.approx(2 * 1.7 / 0.15, rel=1e-5)
    jerk = float(run["motor-max_jerk_m_s3=4"]["final_cable_length_m"])
    assert 100.0 < jerk < 102.89 - 0.1  # its acceleration rose over 0.5 s
    changes = [r for r in rows if r["scope"] == "change"]
    assert {r["change_time_s"] for r in changes} == {"0.5"}
    assert "payout command jumps 0 -> 10 m/s" in changes[0]["change"]
    text = (out / "winch_comparison.md").read_text(encoding="utf-8")
    assert "| motor | completed |" in text and "winch_state.png" in text
    for name in ("winch_tension.png", "winch_tension_changes.png", "winch_state.png"):
        assert (out / name).stat().st_size > 10_000


def test_compare_winch_bad_models_exit_2(tmp_path, capsys):
    from towflight.cli import main

    for models, expected in (
        ("schedule,winchy", "unknown winch model 'winchy'; allowed: schedule, motor"),
        ("schedule,motor:jerk=1", "'jerk' is not a [winch] number key"),
        ("motor", "two or more different winch models"),
    ):
        argv = ["compare", "scenarios/winch-step-payout.toml", "--winch", models]
        assert main([*argv, "--out", str(tmp_path / "x")]) == 2
        assert expected in capsys.readouterr().err
        assert not (tmp_path / "x").exists()


def test_a_motor_winch_run_resumes_identically(tmp_path, small_chunks):
    """The winch's state (drum speed, reference, integral, paid-out length) comes back from
    the checkpoint bit for bit."""
    raw = {**STEP, "winch": {"model": "motor", "max_acceleration_m_s2": 2.0}}
    test_streaming._interrupt_and_resume(scenario_io.validate(raw), tmp_path, small_chunks + 3, 0.0)
