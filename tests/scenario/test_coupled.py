"""The coupled (JSBSim) tow point against the prescribed path, and ``towflight compare``.

CI runs shortened manoeuvres (about 10 s in all); the full-length manoeuvre 1 comparison and
the staggering study at full length are marked slow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.analysis.comparison import compare
from towflight.analysis.figures import FIGURES
from towflight.analysis.metrics import circle_fit, heading_lag
from towflight.analysis.report import CSV_COLUMNS
from towflight.analysis.runs import MODES, UNTOWED_REPLAY
from towflight.analysis.staggering import staggering_error
from towflight.cli import main
from towflight.results import load_timeseries
from towflight.runner import run_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
PAPER_1 = SCENARIOS / "paper-1-circle-payout.toml"
#: the paper's turn: 0.07479983 rad/s at 150 m/s
PAPER_RADIUS_M = 150.0 / 0.07479983


def _run(sc: dict, out: Path) -> dict[str, np.ndarray]:
    outcome = run_scenario(assemble.simulation(sc), sc, out)
    assert outcome.status == "completed", outcome.message
    return load_timeseries(out)


# ----------------------------------------------------------------- coupled runs
@pytest.mark.integration
def test_coupled_straight_tow_stays_steady(tmp_path, measured):
    """A straight coupled tow from the trimmed equilibrium stays steady for 60 s.

    The cable starts in its discrete equilibrium at the trimmed velocity; JSBSim's trim leaves
    residual accelerations of order 1e-4 m/s^2 which the autopilot absorbs. The aircraft-end
    tension moves as 2T/V per m/s of airspeed (16 N per m/s here), so a 0.5 N bound allows an
    airspeed error of 0.03 m/s, far above what a trimmed straight flight does (measured:
    0.05 N, from an airspeed within 4e-4 m/s of 150 m/s) but well below the ~100 N transients a
    manoeuvre causes: a force fed back with the wrong sign or frame would exceed it in seconds.
    """
    sc = scenario_io.load(SCENARIOS / "straight-tow.toml", ["tow.mode=jsbsim", "duration_s=60"])
    ts = _run(sc, tmp_path / "straight")
    tension = ts["tension_aircraft_end_N"]
    drift = float(np.max(np.abs(tension - tension[0])))
    body_drift = float(np.max(np.abs(ts["tension_body_end_N"] - ts["tension_body_end_N"][0])))
    speed_error = float(np.max(np.abs(ts["aircraft_airspeed_m_s"] - 150.0)))
    lateral = float(np.max(np.abs(ts["aircraft_y_m"])))
    measured("straight coupled: aircraft-end tension, N", float(tension[0]))
    measured("straight coupled: max tension drift over 60 s, N", drift)
    measured("straight coupled: max body-end tension drift, N", body_drift)
    measured("straight coupled: max airspeed error, m/s", speed_error)
    measured("straight coupled: max lateral offset, m", lateral)
    assert drift < 0.5
    assert body_drift < 0.5
    assert speed_error < 0.03
    assert lateral < 1.0  # a straight flight stays on its line (measured: 6 mm)


@pytest.mark.integration
def test_manoeuvre_1_coupled_turn_radius(tmp_path, measured):
    """Manoeuvre 1 flown coupled through the turn entry and 30 s of turn: the flown circle.

    The circle is fitted to the tow point from t = 20 s (the roll-in to the 49 deg bank is
    over by then) to 40 s. The autopilot holds the commanded turn rate in the steady turn, so
    the radius is V / Omega = 2005 m to within its speed and turn-rate errors: measured
    2041 m (1.8 % high, the turn rate still settling after the roll-in at 20-40 s; 2005.5 m
    over 30-90 s in the full run). 5 % is the brief's tolerance; a cable force that upset the
    turn (10 % more bank or speed loss) would break it.
    """
    sc = scenario_io.load(PAPER_1, ["tow.mode=jsbsim", "duration_s=40"])
    ts = _run(sc, tmp_path / "coupled")
    turning = ts["time_s"] >= 20.0
    _, _, radius = circle_fit(ts["aircraft_x_m"][turning], ts["aircraft_y_m"][turning])
    measured("manoeuvre 1 coupled: flown radius 20-40 s, m", radius)
    assert radius == pytest.approx(PAPER_RADIUS_M, rel=0.05)
    # the roll-in: the flown heading lags the commanded one by the time the bank takes
    lag_s = heading_lag(
        ts["aircraft_yaw_rad"][turning], ts["time_s"][turning], 0.07479983, turn_start=10.0
    )
    measured("manoeuvre 1 coupled: heading lag in the turn, s", lag_s)
    assert 0.5 < lag_s < 6.0  # a roll-in, neither instantaneous nor a lost turn


@pytest.mark.integration
@pytest.mark.slow
def test_manoeuvre_1_full_length_coupled_ripple(tmp_path, measured):
    """The whole manoeuvre 1 compared: at the turn exit (t = 94 s, payout constant, so only
    the aircraft's acceleration excites the cable) the flown path's tension ripple is below
    the prescribed path's.

    Measured (all modes in the standard atmosphere at 3000 m, as compare runs them): 5 s
    ripple ratio 0.561 (coupled 21.5 N against 38.3 N), 1 s ripple ratio 0.144 (2.23 N
    against 15.5 N), with the trapezoidal module. The 5 s ripple counts the smooth rise of the
    flown exit (over the 3-4 s roll-out) as ripple too, which is why its ratio is only 0.56:
    the bound 0.8 leaves a margin on the measurement. The 1 s ripple sees only the oscillations
    the prescribed path's jump in acceleration excites, which the flown path all but removes:
    bound 0.3 (measured 0.14).
    """
    sc = scenario_io.load(PAPER_1)
    result = compare(sc, tmp_path / "compare")
    assert result.completed
    flown, prescribed = result.row("jsbsim", 94.0).metrics, result.row("prescribed", 94.0).metrics
    ratio = flown.ripple_rms / prescribed.ripple_rms
    fast_ratio = flown.fast_ripple_rms / prescribed.fast_ripple_rms
    measured("manoeuvre 1 t=94 s ripple prescribed, N", prescribed.ripple_rms)
    measured("manoeuvre 1 t=94 s ripple coupled, N", flown.ripple_rms)
    measured("manoeuvre 1 t=94 s ripple ratio coupled/prescribed", ratio)
    measured("manoeuvre 1 t=94 s 1 s-ripple ratio coupled/prescribed", fast_ratio)
    assert ratio < 0.8
    assert fast_ratio < 0.3
    ts = result.runs["jsbsim"].columns
    turning = (ts["time_s"] >= 20.0) & (ts["time_s"] <= 90.0)
    _, _, radius = circle_fit(ts["aircraft_x_m"][turning], ts["aircraft_y_m"][turning])
    measured("manoeuvre 1 coupled: flown radius 20-90 s, m", radius)
    assert radius == pytest.approx(PAPER_RADIUS_M, rel=0.05)
    # the tow costs throttle: the towed aircraft needs more than the untowed one
    assert result.throttle is not None
    measured("manoeuvre 1 throttle cost (mean, 0-1)", result.throttle.cost)
    assert 0.02 < result.throttle.cost < 0.3


# ----------------------------------------------------------------- towflight compare
SHORT_TURN = [
    "duration_s=24",
    "tow.turn_rate_rad_s={times_s=[5.0, 5.0, 15.0, 15.0], values=[0.0, 0.0748, 0.0748, 0.0]}",
    "tow.payout_speed_m_s=0.0",
]


@pytest.mark.integration
def test_compare_end_to_end(tmp_path, measured, capsys):
    """`towflight compare` on a 24 s turn: the results folders (the three modes and the
    replay of the untowed flight), the tables, the figures."""
    out = tmp_path / "cmp"
    argv = ["compare", str(PAPER_1), "--out", str(out), "--quiet"]
    for item in SHORT_TURN:
        argv += ["--set", item]
    assert main(argv) == 0
    assert str(out) in capsys.readouterr().out
    all_modes = [*MODES, UNTOWED_REPLAY]
    for mode in all_modes:
        for name in ("timeseries.csv", "cable/chunk-000000.bin", "scenario.toml", "summary.json"):
            assert (out / mode / name).is_file(), (mode, name)
    assert 'mode = "replay"' in (out / "replay" / "scenario.toml").read_text()
    table = pd.read_csv(out / "comparison.csv")
    assert tuple(table.columns) == CSV_COLUMNS
    changes = table[table["scope"] == "change"]
    assert sorted(set(changes["change_time_s"])) == [5.0, 15.0]
    assert len(changes) == 8 and set(changes["mode"]) == set(all_modes)
    whole = table[table["scope"] == "run"].set_index("mode")
    assert list(whole.index) == all_modes
    assert (table["status"] == "completed").all()
    assert whole.loc["prescribed", "aircraft_distance_same_time_max_m"] == 0.0
    assert whole.loc["jsbsim", "aircraft_distance_same_time_max_m"] > 10.0  # the roll-in
    assert whole.loc["jsbsim", "throttle_cost"] > 0.0
    assert np.isnan(whole.loc["prescribed", "throttle_cost"])
    # the replay feeds the cable the coupled run's path: the same tensions
    replay, coupled = load_timeseries(out / "replay"), load_timeseries(out / "jsbsim")
    difference = float(
        np.max(np.abs(replay["tension_aircraft_end_N"] - coupled["tension_aircraft_end_N"]))
    )
    measured("compare: max |T_replay - T_coupled|, N", difference)
    assert difference < 1e-3  # solver tolerance (1e-10 scaled) on ~2700 N
    text = (out / "comparison.md").read_text()
    for needle in ("| 5 | turn rate 0 -> 0.0748 rad/s | prescribed path |", "| 15 |", "throttle"):
        assert needle in text
    for figure in FIGURES.values():
        assert (out / figure).stat().st_size > 10_000, figure
    measured(
        "compare: ripple at t=5 s prescribed, N", float(changes.iloc[0]["tension_ripple_rms_N"])
    )


def test_compare_bad_input_exits_2(tmp_path, capsys):
    argv = ["compare", str(PAPER_1), "--out", str(tmp_path / "x"), "--set", "cable.nodez=3"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "nodez: unknown key" in err and "nodes" in err
    assert not (tmp_path / "x").exists()


@pytest.mark.integration
def test_staggering_error_is_first_order_and_small(tmp_path, measured):
    """The staggered coupling's error, from coupled runs at dt, dt/2 and dt/4 (20 s of
    manoeuvre 1, through the turn entry).

    The tow point flies each step with the previous step's force held constant: a first-order
    error, so halving dt halves the path change (order 1 +- 0.25 allows for the transient's
    shape changing with dt). Its effect on the tension must be small against both the
    cable's own time-step error and the prescribed/coupled difference the comparison reports,
    or the comparison would measure the coupling scheme rather than the physics: bounds 10 %
    of each (measured: 0.77 N against 9.7 N and 146 N).
    """
    sc = scenario_io.load(PAPER_1, ["duration_s=20"])
    result = staggering_error(sc, tmp_path / "stagger")
    measured("staggering: flown path change dt -> dt/2, m", result.path_change_half)
    measured("staggering: observed order", result.observed_order)
    measured("staggering: tension error at dt, N", result.tension_error)
    measured("staggering: cable dt error (prescribed dt vs dt/2), N", result.cable_dt_change)
    measured("staggering: prescribed vs coupled, N", result.mode_difference)
    assert result.observed_order == pytest.approx(1.0, abs=0.25)
    assert result.tension_error < 0.1 * result.cable_dt_change
    assert result.tension_error < 0.1 * result.mode_difference
