"""The learjet35 model against its sourced figures: mass and inertia with the fuel in its
tanks, control travel, alpha limits (trim down to the stall), the reel pods' asymmetric pull,
the autopilot flying with them, the wind JSBSim flies in and the saturation log."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from towflight.package_data import aircraft_dir
from towflight.schedule import Schedule
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot import Autopilot, ControlCommands, FlightMeasurement
from towflight.towpoint.jsbsim_aircraft import (
    JSBSimTowPoint,
    TrimError,
)

#: every test here flies JSBSim
pytestmark = pytest.mark.integration

XML = aircraft_dir() / "learjet35" / "learjet35.xml"
SLUG_LB = 32.174049  # lb per slug (standard gravity)
TOW_FORCE = np.array([-900.0, 0.0, 450.0])
POD_FORCE = np.array([-4800.0, 0.0, 2400.0])  # a 5.4 kN pull: the wire's breaking strength


def _masses(reel: int) -> tuple[float, np.ndarray, list[tuple[float, np.ndarray]]]:
    """Empty weight, empty CG and the (weight, location) of every point mass and tank, lb and
    in, read from the XML (the reel's weight on point mass ``reel``)."""
    root = ET.parse(XML).getroot()
    balance = root.find("mass_balance")

    def location(element):
        return np.array([float(element.find(f"location/{a}").text) for a in "xyz"])

    empty_cg = np.array([float(balance.find(f"location/{a}").text) for a in "xyz"])
    items = []
    for index, mass in enumerate(balance.findall("pointmass")):
        weight = float(mass.find("weight").text)
        if index >= 2:  # the reel: 350 lb where the cable leaves
            weight = 350.0 if index == reel else 0.0
        items.append((weight, location(mass)))
    for tank in root.findall("propulsion/tank"):
        items.append((float(tank.find("contents").text), location(tank)))
    return float(balance.find("emptywt").text), empty_cg, items


@pytest.mark.parametrize("tow_point, reel", [("tail", 2), ("left_pod", 3)])
def test_mass_cg_and_inertia_are_the_sum_of_their_parts(tow_point, reel, measured):
    """JSBSim's whole-aircraft mass, CG and inertia against a hand sum of the XML's parts
    (airframe, crew, reel, the fuel in five tanks: m r^2 about the loaded CG), and the roll
    inertia against the sourced range (Roskam's Learjet 24/25 scaled to 7 t: 28,000-45,000
    slug ft2; the full tip tanks alone give about 27,000)."""
    tow = JSBSimTowPoint(tow_point=tow_point)
    f = tow.fdm
    empty, empty_cg, items = _masses(reel)
    weight = empty + sum(w for w, _ in items)
    cg = (empty * empty_cg + sum(w * r for w, r in items)) / weight
    ixx = (
        7700.0
        + sum(w / SLUG_LB * ((r[1] - cg[1]) ** 2 + (r[2] - cg[2]) ** 2) for w, r in items) / 144
    )
    izz = (
        24400.0
        + sum(w / SLUG_LB * ((r[0] - cg[0]) ** 2 + (r[1] - cg[1]) ** 2) for w, r in items) / 144
    )
    assert f["inertia/weight-lbs"] == pytest.approx(weight, rel=1e-9)
    np.testing.assert_allclose(tow._cg_in(), cg, atol=1e-6)
    # the empty airframe's own offset from the loaded CG is not shifted by JSBSim: within 1 %
    assert f["inertia/ixx-slugs_ft2"] == pytest.approx(ixx, rel=0.01)
    assert f["inertia/izz-slugs_ft2"] == pytest.approx(izz, rel=0.01)
    measured(f"learjet35 {tow_point}: Ixx, slug ft2", f["inertia/ixx-slugs_ft2"])
    measured(f"learjet35 {tow_point}: Iyy, slug ft2", f["inertia/iyy-slugs_ft2"])
    measured(f"learjet35 {tow_point}: Izz, slug ft2", f["inertia/izz-slugs_ft2"])
    assert 28000.0 < f["inertia/ixx-slugs_ft2"] < 45000.0
    if tow_point == "tail":
        np.testing.assert_allclose(cg, [290.0, 0.0, -8.0], atol=1e-3)


def test_control_travel_is_the_type_certificate_s():
    tow = JSBSimTowPoint()
    f = tow.fdm
    travel = {}
    for command, position in (
        ("fcs/elevator-cmd-norm", "fcs/elevator-pos-rad"),
        ("fcs/aileron-cmd-norm", "fcs/aileron-pos-rad"),
        ("fcs/rudder-cmd-norm", "fcs/rudder-pos-rad"),
    ):
        for value in (-1.0, 1.0):
            f[command] = value
            f.run()
            travel[(position, value)] = math.degrees(f[position])
        f[command] = 0.0
    assert travel[("fcs/elevator-pos-rad", -1.0)] == pytest.approx(-16.0, abs=0.01)  # up
    assert travel[("fcs/elevator-pos-rad", 1.0)] == pytest.approx(15.0, abs=0.01)  # down
    assert travel[("fcs/aileron-pos-rad", 1.0)] == pytest.approx(18.0, abs=0.01)
    assert travel[("fcs/rudder-pos-rad", -1.0)] == pytest.approx(-30.0, abs=0.1)  # yaw damper
    assert travel[("fcs/rudder-pos-rad", 1.0)] == pytest.approx(30.0, abs=0.1)


def test_trim_works_down_to_the_stall(measured):
    """The lift table peaks at 14.3 deg (CL 1.25): at 7 t and 3000 m that is about 121 KCAS.
    With the alpha limits the trim works down to 122.5 KCAS (73 m/s) and refuses below."""
    tow = JSBSimTowPoint(speed_m_s=Schedule.constant(73.0))
    tow.start(TOW_FORCE)
    kcas = tow.fdm["velocities/vc-kts"]
    measured("learjet35: slowest trim tried, KCAS", kcas)
    measured("learjet35: its alpha, deg", tow.trim_report["alpha_deg"])
    assert kcas < 123.0 and tow.trim_report["alpha_deg"] < 14.33
    with pytest.raises(TrimError):
        JSBSimTowPoint(speed_m_s=Schedule.constant(72.0)).start(TOW_FORCE)


def _trim(tow_point: str, force: np.ndarray) -> dict[str, float]:
    tow = JSBSimTowPoint(tow_point=tow_point)
    tow.start(force)
    f = tow.fdm
    return {
        "aileron": f["fcs/aileron-pos-rad"],
        "rudder": f["fcs/rudder-pos-rad"],
        "roll": f["attitude/phi-rad"],
        "beta": f["aero/beta-rad"],
        "throttle": f["fcs/throttle-cmd-norm"],
    }


def test_a_pod_pulls_one_sided_and_the_two_sides_mirror(measured):
    """The cable on the left pod yaws the nose left (the trim needs nose-right rudder:
    negative in JSBSim's convention) and its weight rolls the left wing down (right aileron);
    the right pod is the mirror image, the tail tow point needs neither."""
    left, right, tail = (_trim(p, POD_FORCE) for p in ("left_pod", "right_pod", "tail"))
    for key in ("aileron", "rudder", "roll", "beta"):
        assert left[key] == pytest.approx(-right[key], rel=1e-6, abs=1e-9)
        assert abs(tail[key]) < 1e-6
    assert left["rudder"] < -math.radians(2.0) and left["aileron"] > math.radians(1.0)
    assert left["throttle"] > tail["throttle"]  # the pod's drag
    for key in ("aileron", "rudder", "roll"):
        measured(f"left pod, 5.4 kN: trim {key}, deg", math.degrees(left[key]))


def test_the_pod_drag_moment_is_its_drag_times_its_arm():
    """The pod's yaw moment over its drag is the pod's 9.83 ft lateral arm (JSBSim output)."""
    tow = JSBSimTowPoint(tow_point="right_pod")
    tow.start(TOW_FORCE)
    f = tow.fdm
    drag = f["aero/qbar-psf"] * f["towflight/pod-cda-sqft"]
    assert f["aero/force/drag_pod"] == pytest.approx(drag, rel=1e-12)
    assert f["aero/moment/yaw_pod"] == pytest.approx(9.833 * drag, rel=1e-12)
    assert f["aero/moment/pitch_pod"] == pytest.approx(-2.667 * drag, rel=1e-12)


@pytest.mark.parametrize(
    "tow_point", ["left_pod", pytest.param("right_pod", marks=pytest.mark.slow)]
)
def test_the_autopilot_flies_a_level_turn_with_a_pod(tow_point, measured):
    """The 0.0748 rad/s turn with a one-sided 5.4 kN pull trailing behind: radius within 0.5 %
    of 2005 m once rolled in (t > 25 s), altitude within 3 m through the roll-in, the line
    held on the straight leg before it (the trim's bank is the autopilot's starting bank)."""
    tow = JSBSimTowPoint(tow_point=tow_point, turn_rate_rad_s=Schedule((5.0, 5.0), (0.0, 0.0748)))
    state = tow.start(POD_FORCE)
    f = tow.fdm
    altitude0 = f["position/h-sl-meters"]
    states, altitude = [], []
    for k in range(1, 601):
        # the cable trails behind: its pull turns with the ground track
        track = state.velocity[:2] / np.linalg.norm(state.velocity[:2])
        force = np.array([*(POD_FORCE[0] * track), POD_FORCE[2]])
        state = tow.advance(0.1 * k, force)
        states.append(state)
        altitude.append(f["position/h-sl-meters"])
    t = np.array([s.time for s in states])
    xy = np.array([s.position[:2] for s in states])
    after = t > 25.0
    matrix = np.c_[2 * xy[after, 0], 2 * xy[after, 1], np.ones(after.sum())]
    c, *_ = np.linalg.lstsq(matrix, (xy[after] ** 2).sum(axis=1), rcond=None)
    radius = math.sqrt(c[2] + c[0] ** 2 + c[1] ** 2)
    measured(f"{tow_point} turn: radius, m", radius)
    measured(
        f"{tow_point} turn: max altitude error, m", np.max(np.abs(np.array(altitude) - altitude0))
    )
    measured(f"{tow_point} straight leg: max lateral offset, m", np.max(np.abs(xy[t < 5, 1])))
    assert radius == pytest.approx(150.0 / 0.0748, rel=0.005)
    assert np.max(np.abs(np.array(altitude) - altitude0)) < 3.0
    assert np.max(np.abs(xy[t < 5, 1])) < 0.5


def test_jsbsim_flies_in_the_scenario_s_wind():
    """A 10 m/s headwind with a 5 m/s crosswind: the ground velocity is the airspeed along the
    heading plus the wind, JSBSim's own airspeed is the commanded one."""
    tow = JSBSimTowPoint(wind_m_s=(-10.0, 5.0, 0.0))
    state = tow.start(TOW_FORCE)
    f = tow.fdm
    np.testing.assert_allclose(state.velocity, [140.0, 5.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(tow.initial_velocity(), [140.0, 5.0, 0.0])
    assert f["velocities/vt-fps"] * units.METRES_PER_FOOT == pytest.approx(150.0, abs=1e-6)
    assert f["atmosphere/wind-north-fps"] * units.METRES_PER_FOOT == pytest.approx(-10.0)
    assert f["atmosphere/wind-east-fps"] * units.METRES_PER_FOOT == pytest.approx(5.0)
    later = tow.advance(10.0, TOW_FORCE)
    assert later.outputs["aircraft_airspeed_m_s"] == pytest.approx(150.0, abs=0.05)
    assert later.velocity[0] == pytest.approx(140.0, abs=0.1)


def test_saturation_is_logged_from_when_to_when():
    """The speed loop at full throttle while the airspeed is 30 m/s short, then released."""
    autopilot = Autopilot(
        Schedule((1.0, 1.0), (150.0, 180.0)), Schedule.constant(0.0), Schedule.constant(0.0)
    )
    autopilot.reset(0.0, 3000.0, ControlCommands(0.6, 0.0, 0.0, 0.0), 0.0)
    for k in range(1, 301):
        time = k * 0.01
        airspeed = 150.0 if time < 2.0 else 180.0
        autopilot.update(FlightMeasurement(time, airspeed, 3000.0, 0.0, 0, 0, 0, 0, 0, 0))
    entries = [s.as_dict() for s in autopilot.saturation.intervals]
    assert entries == [{"limit": "throttle_full", "start_s": 1.0, "end_s": 2.0}]
    assert "throttle at full" in autopilot.saturation.intervals[0].describe()
