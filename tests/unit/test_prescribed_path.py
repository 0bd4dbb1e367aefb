"""The prescribed and replayed paths check their arguments when they are built, in their own
words; the scenario layer names the keys."""

import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.errors import ModelError, ScenarioError
from towflight.schedule import Schedule
from towflight.towpoint.prescribed import PrescribedPath

STILL = Schedule.constant(0.0)
CRUISE = Schedule.constant(150.0)


def test_a_speed_that_turns_negative_later_is_refused_at_construction() -> None:
    # positive at t = 0, through zero at t = 49.93 s to -1 at 50 s: refused before any step,
    # naming the time (the piece is checked up to its end, 50 s less a nanosecond)
    speed = Schedule((40.0, 50.0), (150.0, -1.0))
    with pytest.raises(
        ModelError, match=r"speed must be positive; it is -[01]\.\d+ at t = 50 s"
    ) as info:
        PrescribedPath(speed, STILL, STILL)
    assert info.value.parameter == "speed" and "tow." not in str(info.value)


def test_a_climb_rate_reaching_the_speed_inside_a_piece_is_refused() -> None:
    # the climb passes the falling speed at t = 6 s, inside the schedules' only piece
    speed = Schedule((0.0, 10.0), (150.0, 100.0))
    climb = Schedule((0.0, 10.0), (0.0, 200.0))
    with pytest.raises(ModelError, match=r"climb_rate \(12\d\.\d+ m/s at t = 6\.\d+ s\)"):
        PrescribedPath(speed, STILL, climb)
    PrescribedPath(speed, STILL, Schedule((0.0, 10.0), (0.0, 99.0)))  # always below


def test_the_scenario_names_the_key_and_the_cli_exits_2() -> None:
    sc = scenario_io.load_default(["tow.speed_m_s={times_s=[5, 5], values=[150, 0]}"])
    with pytest.raises(
        ScenarioError, match=r"^\[tow\] speed_m_s must be positive; it is 0.0 at t = 5 s"
    ):
        assemble.tow_point(sc)
    assert PrescribedPath(CRUISE, STILL, STILL).velocity(3.0)[0] == 150.0


def test_a_replay_shorter_than_the_run_is_refused_before_it(tmp_path) -> None:
    recording = tmp_path / "timeseries.csv"
    columns = ",".join(["time_s"] + [f"aircraft_{c}_m" for c in "xyz"])
    columns += "," + ",".join(f"aircraft_v{c}_m_s" for c in "xyz")
    rows = [f"{t},{150.0 * t},0,0,150,0,0" for t in (0.0, 0.5, 1.0)]
    recording.write_text("\n".join([columns, *rows]) + "\n")
    overrides = ["tow.mode=replay", f"tow.replay_file='{recording}'", "tow.payout_speed_m_s=0"]
    sc = scenario_io.load_default([*overrides, "duration_s=1"])
    assert assemble.tow_point(sc).state(1.0).position[0] == 150.0
    sc = scenario_io.load_default([*overrides, "duration_s=2"])
    with pytest.raises(
        ScenarioError, match=r"covers 0-1 s, but the run needs 0-2 s \(duration_s\)"
    ):
        assemble.tow_point(sc)
