"""The weather wired into the loop (issue 15, section 2): keys, determinism, and the physics
of cable, body and aircraft flying through one wind field.

The physics checks: a uniform wind is a Galilean change of frame (the tensions of a run in a
wind W at ground speed V are those of a run in still air at V - W, through a manoeuvre); a
1 - cosine gust frozen in the air reaches the body later than the aircraft by the cable's
horizontal extent over the speed; a wind profile's shear changes the steady depression as
the steady ODE integrated in that profile predicts (steady/cable_ode.py, independent of the
box scheme and of the loop's wind evaluation); JSBSim's airspeed sees a gust of the field.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from towflight import assemble, cli
from towflight import scenario as scenario_io
from towflight.package_data import scenario_file
from towflight.simulation import simulate
from towflight.steady.cable_ode import steady_profile_in_shear

STRAIGHT = scenario_file("straight-tow")


def _run(overrides: list[str]):
    sc = scenario_io.load(STRAIGHT, overrides)
    sim = assemble.simulation(sc)
    outcome = simulate(sim)
    assert outcome.status == "completed", outcome.message
    return sim, outcome.records


def _series(records, end: int) -> np.ndarray:
    return np.array([r.tension[end] for r in records])


def test_weather_keys_are_listed_and_settable(capsys):
    assert cli.main(["keys"]) == 0
    listed = capsys.readouterr().out
    for section in ("[environment.turbulence]", "[environment.gust]", "[environment.wind_profile]"):
        assert section in listed
    for key in ("seed = 0", "intensity", "sigma_m_s", "length_scale_m", "amplitude_m_s"):
        assert key in listed
    sc = scenario_io.load(
        STRAIGHT,
        [
            "environment.turbulence.model=dryden",
            "environment.turbulence.intensity=severe",
            "environment.turbulence.seed=7",
            "environment.gust[1].amplitude_m_s=3",
            "environment.gust[1].start_s=2",
            "environment.gust[1].duration_s=1",
            "environment.gust[0].amplitude_m_s=5",
            "environment.gust[0].start_m=100",
            "environment.gust[0].length_m=50",
        ],
    )
    turbulence = sc["environment"]["turbulence"]
    assert (turbulence["model"], turbulence["intensity"], turbulence["seed"]) == (
        "dryden",
        "severe",
        7,
    )
    weather = scenario_io.weather(sc["environment"])
    assert [g.start_m for g in weather.gusts] == [100.0, None]
    assert weather.gusts[1].duration_s == 1.0


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("environment.turbulence.intensity=sever", "environment.turbulence] intensity"),
        ("environment.turbulence.seed=-1", "environment.turbulence] seed"),
        ("environment.turbulence.model=dryden", "environment.turbulence"),
        ("environment.gust[0].amplitude_m_s=3", "environment.gust[0]"),
        ("environment.wind_profile.altitude_m=[0, 1]", "environment.wind_profile"),
        ("environment.turbulence.nosuch=1", "nosuch"),
    ],
)
def test_a_bad_weather_value_exits_2_naming_the_key(override, key, capsys, tmp_path):
    code = cli.main(["run", str(STRAIGHT), "--out", str(tmp_path / "out"), "--set", override])
    assert code == 2
    assert key in capsys.readouterr().err


TURBULENCE = [
    "duration_s=1.0",
    "cable.nodes=11",
    "environment.turbulence.model=von_karman",
    "environment.turbulence.intensity=severe",
]


def test_a_seed_gives_the_same_air_and_another_seed_other_air():
    _, first = _run([*TURBULENCE, "environment.turbulence.seed=7"])
    _, again = _run([*TURBULENCE, "environment.turbulence.seed=7"])
    _, other = _run([*TURBULENCE, "environment.turbulence.seed=8"])
    assert np.array_equal(_series(first, -1), _series(again, -1))
    assert [r.air_outputs for r in first] == [r.air_outputs for r in again]
    # severe turbulence: the tensions of two realisations differ by far more than round-off
    assert np.max(np.abs(_series(first, -1) - _series(other, -1))) > 1.0
    assert first[-1].air_outputs != other[-1].air_outputs


def test_the_wind_columns_are_the_field_at_the_aircraft_and_the_body():
    sim, records = _run(TURBULENCE)
    field = sim.env.wind_field
    for record in (records[0], records[-1]):
        expected = field.velocity(
            np.vstack([record.aircraft_position, record.body_position]), record.time
        )
        got = [
            [record.air_outputs[f"{w}_wind_{a}_m_s"] for a in "xyz"] for w in ("aircraft", "body")
        ]
        assert np.allclose(got, expected, rtol=0, atol=1e-12)
    # without a wind field there are no wind columns (the results are today's)
    _, calm = _run(["duration_s=0.2", "cable.nodes=11"])
    assert calm[-1].air_outputs == {}


def test_a_uniform_wind_is_a_galilean_change_of_frame():
    """A tailwind W at ground speed V gives the tensions of still air at V - W, through a
    speed change, when the wind enters as a field evaluated at every node and the body
    (a constant profile) rather than as the uniform wind."""
    wind = 10.0
    ramp = "{times_s = [0.0, 1.0, 2.0], values = [%g, %g, %g]}"

    def pair(dt: float) -> tuple[list, list]:
        common = ["duration_s=4.0", "cable.nodes=11", f"dt_s={dt}"]
        _, windy = _run(
            [
                *common,
                "environment.wind_profile.altitude_m=[0.0, 10000.0]",
                f"environment.wind_profile.wind_m_s=[[{wind}, 0, 0], [{wind}, 0, 0]]",
                f"tow.speed_m_s={ramp % (150.0, 150.0, 165.0)}",
            ]
        )
        still_speeds = ramp % (150.0 - wind, 150.0 - wind, 165.0 - wind)
        _, still = _run([*common, f"tow.speed_m_s={still_speeds}"])
        return windy, still

    windy, still = pair(0.1)
    for end in (0, -1):
        a, b = _series(windy, end), _series(still, end)
        assert np.ptp(a) > 50.0  # the speed change moves the tension (by 900-1250 N)
        # the equations are invariant; the box scheme only to its order: it differences
        # the velocity's components on the triad, which a change of frame changes (measured
        # 5e-5 to 7e-5 of the tension on 11 nodes, dt = 0.1 s; a wind left out of the loads
        # would be 13 %, (150 / 140)^2 - 1)
        assert np.max(np.abs(a - b)) < 1e-4 * np.max(b)
    assert windy[-1].air_outputs["body_wind_x_m_s"] == wind
    # ... and the difference falls as dt^2 (measured 0.120 -> 0.035 N at the aircraft end)
    windy_fine, still_fine = pair(0.05)
    coarse = np.max(np.abs(_series(windy, -1) - _series(still, -1)))
    fine = np.max(np.abs(_series(windy_fine, -1) - _series(still_fine, -1)))
    assert fine < coarse / 2.5


def test_a_gust_reaches_the_body_later_by_the_cable_extent_over_the_speed():
    """A 1 - cosine up-gust frozen in the air: the aircraft meets its front at start / V;
    the body, D behind, at (start + D) / V. Nothing moves before the front arrives."""
    speed, start, dt = 150.0, 300.0, 0.05
    _, records = _run(
        [
            "duration_s=7.0",
            f"dt_s={dt}",
            f"environment.gust=[{{amplitude_m_s = 5.0, start_m = {start}, length_m = 30.0}}]",
        ]
    )
    time = np.array([r.time for r in records])
    extent = records[0].aircraft_position[0] - records[0].body_position[0]
    at_aircraft, at_body = start / speed, (start + extent) / speed
    aircraft_end = np.abs(_series(records, -1) - records[0].tension[-1])
    body_end = np.abs(_series(records, 0) - records[0].tension[0])
    assert np.all(aircraft_end[time < at_aircraft - dt] == 0.0)
    assert np.all(body_end[time < at_aircraft - dt] == 0.0)
    onset_aircraft = time[np.argmax(aircraft_end > 1e-6)]
    assert at_aircraft - dt <= onset_aircraft <= at_aircraft + 2 * dt
    # at the body: the gust on the drogue and the lowest cable (the wave from above, at
    # sqrt(EA / mu) = 4700 m/s, is a small precursor)
    onset_body = time[np.argmax(body_end > 0.2 * np.max(body_end))]
    assert abs(onset_body - at_body) < 0.25
    assert abs((onset_body - onset_aircraft) - extent / speed) < 0.3


def test_a_wind_profiles_shear_changes_the_depression_as_the_steady_ode_predicts():
    """A headwind growing with height (0 at 200 m below the tow point, 15 m/s at it): the
    start (the loop's steady state in the field, kept over the steps) against the steady ODE
    integrated in the same profile, each compared with its own uniform-wind case (the wind at
    the tow point everywhere), so that the O(ds^2) of the mesh cancels."""
    profile = [
        "environment.wind_profile.altitude_m=[2800.0, 3000.0]",
        "environment.wind_profile.wind_m_s=[[0, 0, 0], [-15.0, 0, 0]]",
        "duration_s=0.5",
    ]
    uniform = ["environment.wind_m_s=[-15.0, 0, 0]", "duration_s=0.5"]
    sim, sheared = _run(profile)
    _, flat = _run(uniform)
    # the run stays in its start, the steady state in the profile
    assert abs(sheared[-1].depression[-1] - sheared[0].depression[-1]) < 1e-7

    def wind_at_depth(depth: float) -> np.ndarray:
        """The profile's table, interpolated here (not by the wind field)."""
        return np.array([np.interp(3000.0 - depth, [2800.0, 3000.0], [0.0, -15.0]), 0.0, 0.0])

    velocity = np.array([150.0, 0.0, 0.0])
    arc = sim.arc_length
    y_shear, depth_shear = steady_profile_in_shear(
        sim.cable, sim.env, sim.body, arc, velocity, wind_at_depth, rtol=1e-8
    )
    y_flat, depth_flat = steady_profile_in_shear(
        sim.cable,
        sim.env,
        sim.body,
        arc,
        velocity,
        lambda _z: np.array([-15.0, 0.0, 0.0]),
        rtol=1e-8,
    )
    ode_change = y_shear[2] - y_flat[2]  # depression, every node
    loop_change = sheared[0].depression - flat[0].depression
    assert np.max(np.abs(ode_change)) > 0.02  # the shear matters: > 1 degree somewhere
    # measured: 4e-4 of the change (31 nodes), 1.85 degrees at the body
    assert np.max(np.abs(loop_change - ode_change)) < 0.02 * np.max(np.abs(ode_change))
    body_depth_change = sheared[0].body_position[2] - flat[0].body_position[2]
    ode_depth_change = depth_shear[0] - depth_flat[0]
    assert abs(body_depth_change - ode_depth_change) < 0.02 * abs(ode_depth_change)


def test_jsbsim_flies_in_the_field():
    """A tailwind gust of the field, everywhere at once, lowers the aircraft's airspeed by
    its amplitude at first (the ground speed cannot change at once), and JSBSim's own
    turbulence is off."""
    amplitude = 8.0
    sim, records = _run(
        [
            "duration_s=2.0",
            "cable.nodes=11",
            "tow.mode=jsbsim",
            f"environment.gust=[{{amplitude_m_s = {amplitude}, direction = [1.0, 0, 0], "
            "start_s = 0.5, duration_s = 1.0}]",
        ]
    )
    assert sim.tow_point.fdm["atmosphere/turb-type"] == 0
    time = np.array([r.time for r in records])
    airspeed = np.array([r.aircraft_outputs["aircraft_airspeed_m_s"] for r in records])
    drop = airspeed[0] - airspeed[np.argmin(np.abs(time - 1.0))]  # the gust's peak
    assert abs(drop - amplitude) < 0.15 * amplitude
    assert abs(airspeed[-1] - airspeed[0]) < 0.25 * amplitude


def test_the_turbulence_benchmark_runs_its_short_version():
    """CI's short version of benchmarks/turbulence_tension.py (the note's table is the
    full one): 10 s of moderate turbulence, one row and the field's cost."""
    script = Path(__file__).resolve().parents[2] / "benchmarks" / "turbulence_tension.py"
    done = subprocess.run(
        [sys.executable, str(script), "--short"], capture_output=True, text=True, check=True
    )
    rows = [line for line in done.stdout.splitlines() if line.startswith("| prescribed")]
    assert len(rows) == 1 and "moderate" in rows[0]
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    mean, std = float(cells[3]), float(cells[4])
    assert 500.0 < mean < 1500.0 and std > 0.0  # turbulence moves the tension
    assert "field" in done.stdout.splitlines()[-1]
