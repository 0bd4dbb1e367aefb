"""The JSBSim tow point: force sign and size, kinematics, trimmed straight tow, manoeuvres."""

import math
from pathlib import Path

import numpy as np
import pytest

from towflight.errors import TowflightError
from towflight.package_data import aircraft_dir
from towflight.schedule import Schedule
from towflight.towpoint.autopilot import (
    Autopilot,
    AutopilotGains,
    ControlCommands,
    FlightMeasurement,
)
from towflight.towpoint.base import TowPoint
from towflight.towpoint.jsbsim_aircraft import (
    AircraftModelError,
    JSBSimTowPoint,
    TrimError,
)

#: every test here flies JSBSim
pytestmark = pytest.mark.integration

SPEED = 150.0
TURN_RATE = 0.0748  # rad/s: radius 150 / 0.0748 = 2005 m, bank atan(w V / g) = 48.9 deg
# a steady level-tow cable force of the 1 kN class: aft and down (the cable hangs behind)
TOW_FORCE = np.array([-900.0, 0.0, 450.0])
# WGS84 meridian radius of curvature at the equator (the default start point)


def _fly(tow_point: JSBSimTowPoint, duration: float, step: float = 0.1, force=TOW_FORCE):
    """States every ``step`` from t = step to ``duration`` (the cable step of the project)."""
    count = round(duration / step)
    return [tow_point.advance(k * step, force) for k in range(1, count + 1)]


def _fit_circle(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Least-squares circle (algebraic fit): centre x, centre y, radius."""
    matrix = np.c_[2 * x, 2 * y, np.ones_like(x)]
    c, *_ = np.linalg.lstsq(matrix, x**2 + y**2, rcond=None)
    return c[0], c[1], math.sqrt(c[2] + c[0] ** 2 + c[1] ** 2)


def test_start_is_at_the_origin_flying_north_and_quiet(capfd, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    tow_point = JSBSimTowPoint()
    _protocol_check: TowPoint = tow_point  # static check: it implements the protocol
    assert all(callable(getattr(tow_point, m)) for m in ("initial_velocity", "start", "advance"))
    state = tow_point.start(TOW_FORCE)
    np.testing.assert_allclose(tow_point.initial_velocity(), [SPEED, 0.0, 0.0])
    np.testing.assert_allclose(state.position, 0.0, atol=1e-9)
    # trimmed straight and level: the tow point moves with the aircraft at 150 m/s along +x
    # (trim residuals are below 1e-6 m/s)
    np.testing.assert_allclose(state.velocity, [SPEED, 0.0, 0.0], atol=1e-4)
    later = tow_point.advance(5.0, TOW_FORCE)
    assert not hasattr(later, "payout_speed")  # the winch is the loop's actor
    assert set(later.outputs) == {
        "aircraft_roll_rad",
        "aircraft_pitch_rad",
        "aircraft_yaw_rad",
        "aircraft_airspeed_m_s",
        "aircraft_throttle",
        "tow_force_x_N",
        "tow_force_y_N",
        "tow_force_z_N",
    }
    assert later.outputs["tow_force_z_N"] == pytest.approx(450.0)
    # no banner, no messages, no CSV in the working directory
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""
    assert list(tmp_path.iterdir()) == []


def test_default_tow_point_is_the_tail_cone() -> None:
    tow_point = JSBSimTowPoint()
    # learjet35.xml: tail cone at x = 575 in, z = 8 in; the loaded CG (airframe, crew, reel
    # and fuel in its tanks) at 290 in, -8 in to 1e-4 in (the empty CG's digits)
    np.testing.assert_allclose(tow_point.tow_point_body_m, [-7.239, 0.0, -0.4064], atol=1e-5)
    assert tow_point.mass_kg == pytest.approx(7000.0, rel=1e-3)


def test_tow_force_decelerates_the_aircraft_by_force_over_mass() -> None:
    # Throttle frozen at its trim (speed loop gains zero); the altitude hold stays on. Same
    # trimmed start, one run with a 3 kN rearward force added at t = 0, one without.
    frozen = AutopilotGains(speed_p=0.0, speed_i=0.0)
    extra = np.array([-3000.0, 0.0, 0.0])
    speeds = []
    for force in (np.zeros(3), extra):
        tow_point = JSBSimTowPoint(gains=frozen)
        tow_point.start(np.zeros(3))
        states = _fly(tow_point, 1.0, force=force)
        speeds.append(states[-1].outputs["aircraft_airspeed_m_s"])
        assert states[-1].outputs["aircraft_throttle"] == pytest.approx(
            tow_point.trim_controls.throttle
        )
    mass = tow_point.mass_kg
    expected = -3000.0 / mass * 1.0  # m/s after 1 s: -0.43
    # the drag falls as the speed drops (dD/dV ~ 2 D / V = 90 N per m/s, so 20 N on average
    # against 3000 N) and the elevator moves a little: 2 % covers both; a wrong sign, a
    # force in N taken for lbf (x 4.45) or in the wrong frame fails by far more
    assert speeds[1] - speeds[0] == pytest.approx(expected, rel=0.02)


def test_each_step_hands_jsbsim_the_new_cable_force_and_reports_it() -> None:
    # the trim writes the force with magnitude 1; each step then writes only the three
    # components (lbf, local NED): the magnitude must still be 1, the components the new
    # force's, and the state's outputs the force the step was flown with
    tow_point = JSBSimTowPoint()
    tow_point.start(TOW_FORCE)
    for k, force in enumerate(([-1234.5, 67.8, 321.0], [-880.25, -12.5, 402.0]), start=1):
        state = tow_point.advance(0.1 * k, np.array(force))
        assert tow_point.fdm["external_reactions/tow/magnitude"] == 1.0
        for axis, value in zip("xyz", force, strict=True):
            lbf = tow_point.fdm[f"external_reactions/tow/{axis}"]
            assert lbf == pytest.approx(value / 4.4482216, rel=1e-12)
            assert state.outputs[f"tow_force_{axis}_N"] == value


def test_tow_point_velocity_is_the_derivative_of_its_position() -> None:
    # in the roll-in and the turn the pitch and yaw rates reach 0.05-0.08 rad/s, so omega x r at
    # the tail, 7.24 m behind the CG, is ~ 0.5 m/s: an error in that term (sign, frame, lever
    # arm) would show
    tow_point = JSBSimTowPoint(turn_rate_rad_s=Schedule((0.5, 0.5), (0.0, TURN_RATE)))
    tow_point.start(TOW_FORCE)
    dt = tow_point.dt
    fdm = tow_point.fdm
    states, cg_velocities = [], []
    for k in range(1, round(8.0 / dt)):
        states.append(tow_point.advance(k * dt, TOW_FORCE))
        ecef = [fdm[f"velocities/ecef-{axis}-fps"] * 0.3048 for axis in "xyz"]
        cg_velocities.append(tow_point.frame.vector_from_ecef(np.array(ecef)))
    positions = np.array([s.position for s in states])
    velocities = np.array([s.velocity for s in states])
    central = (positions[2:] - positions[:-2]) / (2 * dt)
    # make sure the rotation term is large enough here for the check to mean something
    rotation_term = np.linalg.norm(velocities - np.array(cg_velocities), axis=1)
    assert np.max(rotation_term) > 0.3
    # a central difference over 2/120 s is exact to O(h^2 jerk) ~ 1e-3 m/s here (measured
    # 1.2e-3); 5e-3 m/s is 1 % of the omega x r term
    np.testing.assert_allclose(central, velocities[1:-1], atol=5e-3)


def test_straight_tow_from_a_trimmed_start_stays_steady() -> None:
    tow_point = JSBSimTowPoint()
    tow_point.start(TOW_FORCE)
    fdm = tow_point.fdm
    altitude0 = fdm["position/h-sl-meters"]
    states = _fly(tow_point, 60.0)
    speed = np.array([s.outputs["aircraft_airspeed_m_s"] for s in states])
    heading = np.array([s.outputs["aircraft_yaw_rad"] for s in states])
    positions = np.array([s.position for s in states])
    # A trim converged to JSBSim's tolerances leaves accelerations of order 1e-4 m/s^2; over
    # 60 s the autopilot holds the result to (measured) 3e-4 m/s, 3 mm, 1.4e-6 rad. The bounds
    # are 30x those, still 100x tighter than anything a mis-trim (a wrong force, the wrong
    # sign of the moment) produces.
    assert np.max(np.abs(speed - SPEED)) < 0.01
    assert abs(fdm["position/h-sl-meters"] - altitude0) < 0.1
    assert np.max(np.abs(np.unwrap(heading))) < 5e-5
    assert np.max(np.abs(positions[:, 1])) < 0.1
    # along track: 9 km in 60 s
    assert positions[-1, 0] == pytest.approx(SPEED * 60.0, abs=0.5)
    # flat earth, as the cable model assumes: the fixed frame's z is the altitude change, so
    # the tow point of a level flight stays at z = 0 (in the start's tangent plane it would
    # sink by x^2 / (2 (M + h)) = 6.39 m); the autopilot holds altitude to millimetres
    assert np.max(np.abs(positions[:, 2])) < 0.03
    # the vertical velocity is the altitude rate too: no 0.2 m/s curvature drift at 9 km
    velocities = np.array([s.velocity for s in states])
    assert np.max(np.abs(velocities[:, 2])) < 0.01


def test_level_turn_radius_and_bank() -> None:
    tow_point = JSBSimTowPoint(turn_rate_rad_s=Schedule((2.0, 2.0), (0.0, TURN_RATE)))
    tow_point.start(TOW_FORCE)
    fdm = tow_point.fdm
    altitude0 = fdm["position/h-sl-meters"]
    states, altitudes = [], []
    for k in range(1, 801):
        states.append(tow_point.advance(0.1 * k, TOW_FORCE))
        altitudes.append(fdm["position/h-sl-meters"])
    t = np.array([s.time for s in states])
    positions = np.array([s.position for s in states])
    roll = np.array([s.outputs["aircraft_roll_rad"] for s in states])
    bank = math.atan(TURN_RATE * SPEED / 9.80665)
    # roll-in at the 12 deg/s bank-rate limit: 90 % of 48.9 deg is reached after about 3.7 s
    # of command ramp plus the roll loop's lag; 3-6 s brackets a rate-limited roll-in and fails
    # for an instantaneous one or a sluggish one
    roll_in = t[np.argmax(roll > 0.9 * bank)] - 2.0
    assert 3.0 < roll_in < 6.0
    after = t > 20.0  # roll-in done, transients settled (measured: within 0.5 m by t = 30 s)
    _, _, radius = _fit_circle(positions[after, 0], positions[after, 1])
    # the project's requirement: within 2 % of 2005 m (measured error 0.02 %)
    assert radius == pytest.approx(SPEED / TURN_RATE, rel=0.02)
    # coordinated-turn bank within 1 deg (the tow force and sideslip trim shift it by ~0.2 deg)
    assert np.mean(roll[after]) == pytest.approx(bank, abs=math.radians(1.0))
    # altitude held through the roll-in (measured peak 1.0 m; a missing turn compensation or
    # pitch-rate bias gives 5-13 m)
    assert np.max(np.abs(np.array(altitudes) - altitude0)) < 3.0


def test_climb_at_five_metres_per_second() -> None:
    tow_point = JSBSimTowPoint(climb_rate_m_s=Schedule((2.0, 2.0), (0.0, 5.0)))
    tow_point.start(TOW_FORCE)
    fdm = tow_point.fdm
    t, altitude, speed, reference = [], [], [], []
    for k in range(1, 401):
        state = tow_point.advance(0.1 * k, TOW_FORCE)
        t.append(state.time)
        altitude.append(fdm["position/h-sl-meters"])
        speed.append(state.outputs["aircraft_airspeed_m_s"])
        reference.append(tow_point.autopilot.altitude_reference_m)
    t, altitude, reference = np.array(t), np.array(altitude), np.array(reference)
    # the reference integrates the schedule exactly: 5 m/s (t - 2 s), t being the time of the
    # last control update, one JSBSim step before the end
    assert reference[-1] - reference[0] == pytest.approx(5.0 * (40.0 - tow_point.dt - 2.0))
    late = t > 20.0
    rate = np.polyfit(t[late], altitude[late], 1)[0]
    # steady climb rate to 1 % (measured 5.000); altitude lag behind the step at most 4 m
    # (measured 3.3 m: about 0.65 s of lag) and below 0.2 m once settled
    assert rate == pytest.approx(5.0, rel=0.01)
    assert np.max(np.abs(altitude - reference)) < 4.0
    assert np.max(np.abs(altitude[late] - reference[late])) < 0.2
    # the speed hold keeps the airspeed within 1.5 m/s while the throttle comes up (measured 0.9)
    assert np.max(np.abs(np.array(speed) - SPEED)) < 1.5


def test_bundled_global5000_loads_with_a_tow_point_and_trims(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    tow_point = JSBSimTowPoint("global5000")
    # the XML copy lives in a temporary folder outside the repository
    model_dir = Path(tow_point._aircraft_path)
    repository = aircraft_dir().resolve().parent
    assert repository not in model_dir.parents and model_dir != repository
    assert (model_dir / "global5000" / "global5000.xml").is_file()
    # default tail point: AERORP x + horizontal tail arm = 790.8 in + 31 ft, at the CG height
    assert tow_point.fdm["external_reactions/tow/location-x-in"] == pytest.approx(1162.8)
    state = tow_point.start(TOW_FORCE)
    np.testing.assert_allclose(state.velocity, [SPEED, 0.0, 0.0], atol=1e-3)
    # jsbsim-notes.md: the stock model trims there at alpha 4.9 deg, throttle 0.64; the 1 kN
    # force adds ~1 % of its 36 t weight-class drag, so the throttle rises a little
    assert tow_point.trim_report["alpha_deg"] == pytest.approx(4.9, abs=0.2)
    assert 0.64 < tow_point.trim_report["throttle"] < 0.70
    states = _fly(tow_point, 5.0)
    assert states[-1].outputs["aircraft_airspeed_m_s"] == pytest.approx(SPEED, abs=0.05)
    assert list(tmp_path.iterdir()) == []  # its <output> block was removed: no CSV here


def test_trim_failure_is_a_towflight_error_with_a_remedy() -> None:
    # jsbsim-notes.md: the bundled c310 cannot trim at 150 m/s
    tow_point = JSBSimTowPoint("c310")
    with pytest.raises(TrimError, match="Lower the tow force") as info:
        tow_point.start(TOW_FORCE)
    assert isinstance(info.value, TowflightError)


def test_unknown_aircraft() -> None:
    with pytest.raises(AircraftModelError, match="unknown aircraft"):
        JSBSimTowPoint("no-such-aircraft")


def test_bank_command_is_rate_limited() -> None:
    # pure autopilot: a step in the turn rate is turned into a bank command ramp at 12 deg/s
    pilot = Autopilot(
        Schedule.constant(SPEED), Schedule((0.0, 0.0), (0.0, TURN_RATE)), Schedule.constant(0.0)
    )
    pilot.reset(0.0, 3000.0, ControlCommands(0.6, 0.0, 0.0, 0.0), roll_rad=0.0)
    dt = 1.0 / 120.0
    for k in range(1, 121):
        pilot.update(FlightMeasurement(k * dt, SPEED, 3000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert pilot.bank_command_rad == pytest.approx(math.radians(12.0), rel=1e-9)
