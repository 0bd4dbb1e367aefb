"""Coupled-mode tow point: JSBSim flies the towing aircraft, with the cable force acting on it.

``JSBSimTowPoint`` implements the ``TowPoint`` protocol. The aircraft is a JSBSim model: our own
``learjet35`` (repository folder ``aircraft/``, shipped in the package:
``package_data.aircraft_dir``), or any aircraft bundled with the jsbsim package
by name (for example ``global5000``). Bundled models carry no tow point, so at load time a copy
of the model's XML with an ``<external_reactions>`` force named ``tow`` inserted (and its
``<output>`` blocks removed, so it writes no CSV) is written to a temporary folder outside the
repository, beside links to the model's other files; JSBSim's own engine and systems folders are
used unchanged. The temporary folder is deleted when the tow point is garbage collected.

Each cable step, ``advance`` holds the cable force constant (written to JSBSim in lbf in its
LOCAL, north-east-down frame), steps JSBSim at its own rate (default 1/120 s, so a 0.1 s cable
step is 12 JSBSim steps), runs the autopilot before every JSBSim step, and returns the tow
point's position and velocity in the fixed frame.

Choices made here:
- Fixed frame: the local NED axes at the start point (the start heading is north, so x is the
  initial heading), origin at the tow point at t = 0, on a flat earth as the cable model
  assumes: x, y are the point's ECEF offset rotated into the start's axes
  (``jsbsim_units.FixedFrame``), z is minus its altitude change, the velocity and the cable
  force are in the local NED axes. (In the start's tangent plane a level flight would sink by
  x^2 / 2R, 6.4 m after 9 km, while gravity in the cable model stays along +z.)
- Start: straight flight at the climb angle of ``climb_rate_m_s(0)``, trimmed by JSBSim's full
  trim with the steady cable force applied. A non-zero turn rate at t = 0 is flown from the
  trimmed straight start on (a roll-in), as ``initial_velocity`` is along +x.
- Fuel: frozen (``propulsion/fuel_freeze``), so the mass and CG stay those of the trim; a tow
  mission of a few minutes burns about 1-2 % of the mass, which the autopilot would absorb.
- The default start point is latitude 0, longitude 0: heading north there, the Coriolis
  acceleration of straight flight vanishes (the earth's rotation axis is along the velocity).
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import jsbsim
import numpy as np

from towflight.errors import TowflightError
from towflight.package_data import aircraft_dir
from towflight.rotation import body_to_fixed
from towflight.schedule import Schedule
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot import (
    Autopilot,
    AutopilotGains,
    ControlCommands,
    Saturation,
)
from towflight.towpoint.base import TowPointState
from towflight.weather.field import WindField

TOW_FORCE_NAME = "tow"
_TOW = f"external_reactions/{TOW_FORCE_NAME}"

# Autopilot gains for models other than learjet35 (which flies with the defaults). The
# global5000 needs a softer climb-rate loop (its pitch loop oscillates with a 35 s period at the
# learjet's gains) and more turn compensation; with these it flies the 0.0748 rad/s turn at
# 150 m/s with the radius within 0.1 % and the altitude within 1.7 m, and the 5 m/s climb.
GAINS_FOR_AIRCRAFT: dict[str, AutopilotGains] = {
    "global5000": AutopilotGains(
        climb_p=0.02, climb_i=0.006, pitch_rate_damping=0.3, turn_compensation=0.25
    ),
}


#: named tow points besides the model's own ("tail"): the cable's exit at the tail of an
#: underwing reel pod, structural frame (in), with the pod's side for the model's pod switch
#: (towflight/pod-side: its drag and the reel's mass, aircraft/learjet35/README.md)
POD_TOW_POINTS_IN: dict[str, dict[str, tuple[tuple[float, float, float], int]]] = {
    "learjet35": {
        "left_pod": ((345.0, -118.0, -40.0), -1),
        "right_pod": ((345.0, 118.0, -40.0), 1),
    },
}
TOW_POINT_NAMES = ("tail", "left_pod", "right_pod")
#: the reel's point masses of learjet35.xml: tail cone, left pod, right pod
_REEL_POINTMASS = {"tail": 2, "left_pod": 3, "right_pod": 4}
REEL_WEIGHT_LBS = 350.0


class AircraftModelError(TowflightError):
    """The aircraft model is unknown or does not load."""


class TrimError(TowflightError):
    """JSBSim could not trim the aircraft at the requested start conditions."""


class _SubstepNodes:
    """The properties the per-step loop reads (the autopilot's measurement, in
    ``Autopilot.update_values``'s order) and writes (the controls), as bound methods of their
    cached property nodes."""

    _READ = (
        "velocities/vt-fps",
        "position/h-sl-meters",
        "velocities/v-down-fps",
        "attitude/phi-rad",
        "velocities/p-rad_sec",
        "velocities/q-rad_sec",
        "velocities/r-rad_sec",
        "velocities/psidot-rad_sec",
        "aero/beta-rad",
        "velocities/v-east-fps",
        "velocities/v-north-fps",
    )
    _SURFACES = ("fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/rudder-cmd-norm")

    def __init__(self, fdm: jsbsim.FGFDMExec, engine_count: int) -> None:
        self.fdm = fdm
        manager = fdm.get_property_manager()

        def node(name: str) -> jsbsim.FGPropertyNode:
            found = manager.get_node(name)
            if found is None:
                raise AircraftModelError(f"the model has no property {name!r}")
            return found

        self.reads = tuple(node(name).get_double_value for name in self._READ)
        self.throttles = tuple(
            node(f"fcs/throttle-cmd-norm[{i}]").set_double_value for i in range(engine_count)
        )
        self.surfaces = tuple(node(name).set_double_value for name in self._SURFACES)


class _QuietLogger(jsbsim.FGLogger):
    """Keeps JSBSim's messages (the last few, for error messages) instead of printing them."""

    def __init__(self) -> None:
        super().__init__()
        self.messages: list[str] = []
        self._current: list[str] = []

    def set_level(self, level: object) -> None:
        self._current = []

    def file_location(self, filename: str, line: int) -> None:
        self._current.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:
        self._current.append(message)

    def format(self, format: object) -> None:  # noqa: A002 - the name is JSBSim's
        pass

    def flush(self) -> None:
        text = "".join(self._current).strip()
        if text:
            self.messages = [*self.messages[-19:], text]
        self._current = []


def _remove_folder(path: str) -> None:
    shutil.rmtree(path, ignore_errors=True)


# inches per unit of the length units JSBSim's XML accepts
_INCHES_PER = {
    "IN": 1.0,
    "FT": units.METRES_PER_FOOT / units.METRES_PER_INCH,
    "M": 1.0 / units.METRES_PER_INCH,
}


def _length_in(element: ET.Element, default_unit: str) -> float:
    """A length element (its own ``unit`` attribute, else ``default_unit``) in inches."""
    return float(element.text or 0.0) * _INCHES_PER[element.get("unit", default_unit).upper()]


def _location_in(location: ET.Element) -> np.ndarray:
    """A ``<location>`` element (unit on the element, default inches) in inches."""
    factor = _INCHES_PER[location.get("unit", "IN").upper()]
    return np.array([float(location.findtext(axis, "0")) * factor for axis in "xyz"])


def _default_tail_location(root: ET.Element) -> tuple[float, float, float]:
    """A tail tow point for a model without one, structural frame, in.

    On the centreline at the height of the empty CG, at the aerodynamic reference point plus the
    horizontal tail arm (the tail's quarter chord, near the aft end of the fuselage: for the
    global5000, 1163 in from its nose against a length of 96.9 ft = 1163 in).
    """
    aerorp = root.find("metrics/location[@name='AERORP']")
    arm = root.find("metrics/htailarm")
    if aerorp is None or arm is None:
        raise AircraftModelError(
            "the model has no AERORP location or horizontal tail arm to place a default tail "
            "tow point: pass tow_point_body_m"
        )
    reference = _location_in(aerorp)
    cg = root.find("mass_balance/location[@name='CG']")
    height = _location_in(cg)[2] if cg is not None else reference[2]
    return (float(reference[0] + _length_in(arm, "FT")), 0.0, float(height))


def _write_tow_model_copy(source_dir: Path, name: str) -> str:
    """Copy of a bundled model with the tow force inserted, in a new temporary folder.

    Returns the temporary folder (to be used as the aircraft path). The model's other files
    (autopilot, systems, init files) are symbolic links to the originals, not copies.
    """
    tree = ET.parse(source_dir / f"{name}.xml")
    root = tree.getroot()
    for output in root.findall("output"):
        root.remove(output)
    for old in root.findall("external_reactions"):
        for force in old.findall("force"):
            if force.get("name") == TOW_FORCE_NAME:
                old.remove(force)
    x, y, z = _default_tail_location(root)
    reactions = root.find("external_reactions")
    if reactions is None:
        reactions = ET.Element("external_reactions")
        # JSBSim reads the sections by name, but keep the usual order: before propulsion
        children = list(root)
        index = next((i for i, c in enumerate(children) if c.tag == "propulsion"), len(children))
        root.insert(index, reactions)
    force = ET.SubElement(
        reactions, "force", {"name": TOW_FORCE_NAME, "frame": "LOCAL", "unit": "LBS"}
    )
    location = ET.SubElement(force, "location", {"unit": "IN"})
    direction = ET.SubElement(force, "direction")
    for parent, values in ((location, (x, y, z)), (direction, (-1.0, 0.0, 0.0))):
        for axis, value in zip("xyz", values, strict=True):
            ET.SubElement(parent, axis).text = f"{value:.6f}"

    folder = tempfile.mkdtemp(prefix="towflight-jsbsim-")
    model_dir = Path(folder) / name
    model_dir.mkdir()
    tree.write(model_dir / f"{name}.xml", encoding="utf-8", xml_declaration=True)
    for entry in source_dir.iterdir():
        if entry.name != f"{name}.xml":
            (model_dir / entry.name).symlink_to(entry)
    return folder


class JSBSimTowPoint:
    """A tow point on an aircraft flown by JSBSim under the schedules' autopilot.

    Args:
        aircraft: ``learjet35`` (or another folder of the repository's ``aircraft/``), or the
            name of an aircraft bundled with jsbsim (e.g. ``global5000``).
        tow_point_body_m: the tow point's offset from the centre of gravity, body axes
            (x forward, y right, z down), m. Default: the model's own tow point (learjet35:
            the tail cone, 7.24 m aft of and 0.41 m above the CG), or for a bundled model the
            tail point of ``_default_tail_location``.
        altitude_m: start altitude above sea level.
        speed_m_s, turn_rate_rad_s, climb_rate_m_s: the autopilot's schedules (true airspeed;
            positive turn rate turns right, towards +y; positive climb rate climbs).
        dt: JSBSim's time step, s.
        latitude_deg, longitude_deg: the start point (geodetic latitude).
        gains: autopilot gains; default: ``GAINS_FOR_AIRCRAFT`` or ``AutopilotGains()``.
        tow_point: "tail" (the model's own tow point) or, for learjet35, "left_pod" or
            "right_pod": the cable leaves an underwing reel pod (3.0 m out, 1.4 m behind and
            0.8 m below the CG), whose mass and drag the model then carries.
        wind_m_s: the uniform wind in the fixed frame (north, east, down at the start), m/s:
            JSBSim flies in it (its ``atmosphere/wind-*-fps``), as the cable and body do.
        wind_field: a wind that varies in space and time (``towflight.weather``), or None:
            before every JSBSim step the wind at the aircraft (at that step's middle, the
            position extrapolated from the last cable level) is set in JSBSim's
            ``atmosphere/wind-{north,east,down}-fps`` and JSBSim's own turbulence is
            switched off, so the aircraft flies in the air the cable and body see;
            ``wind_m_s`` is then the field's horizontal wind at the start (the trim's).
    """

    def __init__(
        self,
        aircraft: str = "learjet35",
        *,
        tow_point_body_m: Sequence[float] | None = None,
        altitude_m: float = 3000.0,
        speed_m_s: Schedule | None = None,
        turn_rate_rad_s: Schedule | None = None,
        climb_rate_m_s: Schedule | None = None,
        dt: float = 1.0 / 120.0,
        latitude_deg: float = 0.0,
        longitude_deg: float = 0.0,
        gains: AutopilotGains | None = None,
        wind_m_s: Sequence[float] = (0.0, 0.0, 0.0),
        tow_point: str = "tail",
        wind_field: WindField | None = None,
    ) -> None:
        self.aircraft = aircraft
        self.altitude_m = float(altitude_m)
        self.speed_m_s = speed_m_s or Schedule.constant(150.0)
        self.turn_rate_rad_s = turn_rate_rad_s or Schedule.constant(0.0)
        self.climb_rate_m_s = climb_rate_m_s or Schedule.constant(0.0)
        self.dt = float(dt)
        self.latitude_deg = float(latitude_deg)
        self.longitude_deg = float(longitude_deg)
        self.gains = gains or GAINS_FOR_AIRCRAFT.get(aircraft, AutopilotGains())
        self.wind_m_s = np.asarray(wind_m_s, dtype=float)
        if self.wind_m_s.shape != (3,) or self.wind_m_s[2] != 0.0:
            raise ValueError(
                "wind_m_s must have three components (north, east, down), m/s, the last zero "
                "(JSBSim's initial condition takes no vertical wind)"
            )
        self._requested_tow_point = (
            None if tow_point_body_m is None else np.asarray(tow_point_body_m, dtype=float)
        )
        if self._requested_tow_point is not None and self._requested_tow_point.shape != (3,):
            raise ValueError("tow_point_body_m must have three components (x, y, z), m")
        if not 0.0 < self.dt <= 0.05:
            raise ValueError(f"dt must be in (0, 0.05] s, not {dt}")

        self.tow_point = tow_point
        pods = POD_TOW_POINTS_IN.get(aircraft, {})
        if tow_point != "tail" and tow_point not in pods:
            allowed = ", ".join(["tail", *pods])
            raise AircraftModelError(
                f"tow point {tow_point!r} is not available on {aircraft!r}: use {allowed}"
            )
        if tow_point != "tail" and self._requested_tow_point is not None:
            raise ValueError("give either a named tow point or tow_point_body_m, not both")
        self._temporary_dir: str | None = None
        self._aircraft_path = self._find_model()
        self._logger = _QuietLogger()
        self.fdm = self._load()
        self.autopilot: Autopilot | None = None
        self.frame: units.FixedFrame | None = None
        self.trim_controls: ControlCommands | None = None
        self.trim_report: dict[str, float] = {}
        self._steps = 0
        self._force_fixed = np.zeros(3)
        self._origin_altitude_m = 0.0
        self.wind_field = wind_field
        #: the last state's (time, position, velocity), for the wind within a cable step
        self._last_fix: tuple[float, np.ndarray, np.ndarray] | None = None

    # ----------------------------------------------------------------- loading
    def _find_model(self) -> str:
        """The aircraft path to give JSBSim (a folder holding ``<name>/<name>.xml``)."""
        name = self.aircraft
        own = aircraft_dir()  # our own models: <package>/aircraft/<name>/<name>.xml
        if (own / name / f"{name}.xml").is_file():
            return str(own)
        bundled = Path(jsbsim.get_default_root_dir()) / "aircraft" / name
        if (bundled / f"{name}.xml").is_file():
            self._temporary_dir = _write_tow_model_copy(bundled, name)
            weakref.finalize(self, _remove_folder, self._temporary_dir)
            return self._temporary_dir
        raise AircraftModelError(
            f"unknown aircraft {name!r}: neither {own / name} nor a model "
            f"bundled with jsbsim ({bundled.parent}); use 'learjet35' or e.g. 'global5000'"
        )

    def _load(self) -> jsbsim.FGFDMExec:
        # JSBSim prints its banner unless JSBSIM_DEBUG=0 is set before the constructor runs;
        # its other messages go to the logger (installed per thread)
        os.environ.setdefault("JSBSIM_DEBUG", "0")
        jsbsim.set_logger(self._logger)
        root = jsbsim.get_default_root_dir()
        fdm = jsbsim.FGFDMExec(root)
        fdm.set_debug_level(0)
        loaded = fdm.load_model_with_paths(
            self.aircraft,
            self._aircraft_path,
            os.path.join(root, "engine"),
            os.path.join(root, "systems"),
        )
        if not loaded or not fdm.get_property_manager().hasNode(f"{_TOW}/magnitude"):
            raise AircraftModelError(
                f"JSBSim could not load {self.aircraft!r} with a tow force "
                f"({self._last_messages()}); check the model's XML"
            )
        fdm.disable_output()  # no CSV or socket output, whatever the model asks for
        fdm.set_dt(self.dt)
        if self.aircraft in POD_TOW_POINTS_IN:
            self._fit_reel(fdm)
        # the mass balance (CG) is only computed by run_ic: run it once with the default
        # conditions so that the CG and the tow point offset are known before start()
        fdm.run_ic()
        return fdm

    def _fit_reel(self, fdm: jsbsim.FGFDMExec) -> None:
        """Put the reel's mass where the cable leaves, and for a pod its drag and the tow force's
        location (before the first run_ic, which computes the mass balance)."""
        for name, index in _REEL_POINTMASS.items():
            weight = REEL_WEIGHT_LBS if name == self.tow_point else 0.0
            fdm[f"inertia/pointmass-weight-lbs[{index}]"] = weight
        if self.tow_point == "tail":
            fdm["towflight/pod-side"] = 0.0
            return
        location, side = POD_TOW_POINTS_IN[self.aircraft][self.tow_point]
        fdm["towflight/pod-side"] = float(side)
        for axis, value in zip("xyz", location, strict=True):
            fdm[f"{_TOW}/location-{axis}-in"] = value

    def _last_messages(self) -> str:
        return " | ".join(self._logger.messages[-3:]) or "no message from JSBSim"

    # ------------------------------------------------------------- properties
    @property
    def engine_count(self) -> int:
        return int(self.fdm.get_propulsion().get_num_engines())

    @property
    def mass_kg(self) -> float:
        return float(units.slugs_to_kilograms(self.fdm["inertia/mass-slugs"]))

    def _cg_in(self) -> np.ndarray:
        f = self.fdm
        return np.array([f["inertia/cg-x-in"], f["inertia/cg-y-in"], f["inertia/cg-z-in"]])

    def _tow_location_in(self) -> np.ndarray:
        f = self.fdm
        return np.array([f[f"{_TOW}/location-{a}-in"] for a in "xyz"])

    @property
    def tow_point_body_m(self) -> np.ndarray:
        """The tow point's offset from the CG in body axes, m (x forward, y right, z down)."""
        return units.structural_offset_to_body(self._tow_location_in(), self._cg_in())

    @property
    def saturations(self) -> list[Saturation]:
        """When the autopilot reached a limit (which, from when to when); [] before start."""
        return [] if self.autopilot is None else list(self.autopilot.saturation.intervals)

    # --------------------------------------------------------------- protocol
    def initial_velocity(self) -> np.ndarray:
        """The velocity over the ground at t = 0, m/s: the commanded airspeed along +x (tilted
        up by a climb at t = 0) plus the wind."""
        speed = self.speed_m_s(0.0)
        gamma = self._initial_flight_path_angle()
        return speed * np.array([math.cos(gamma), 0.0, -math.sin(gamma)]) + self.wind_m_s

    def _initial_flight_path_angle(self) -> float:
        speed = self.speed_m_s(0.0)
        ratio = self.climb_rate_m_s(0.0) / speed if speed > 0 else 0.0
        if abs(ratio) >= 1.0:
            raise TrimError("the climb rate at t = 0 exceeds the speed: lower it")
        return math.asin(ratio)

    def start(self, tow_force: np.ndarray) -> TowPointState:
        """Trim at t = 0 in straight flight with the steady cable force (N, fixed frame)."""
        if self.autopilot is not None:  # a second start: begin from a fresh model
            self.fdm = self._load()
        f = self.fdm
        speed = self.speed_m_s(0.0)
        f["ic/h-sl-ft"] = units.metres_to_feet(self.altitude_m)
        f["ic/lat-geod-deg"] = self.latitude_deg
        f["ic/long-gc-deg"] = self.longitude_deg
        # The scenario's wind, in the start's NED axes (= the fixed frame's): run_ic copies the
        # initial condition's wind to the atmosphere (atmosphere/wind-*-fps), where the trim
        # and the flight keep it. The start is given by its velocity over the ground (the
        # airspeed along north plus the wind), which JSBSim turns into an airspeed of exactly
        # the commanded one; setting ic/vt-fps with a wind instead gives a wrong airspeed in
        # JSBSim 1.3.3 (measured: 170 m/s for 150 asked in a 10 m/s headwind).
        wind_fps = units.metres_to_feet(self.wind_m_s)
        f["ic/vw-mag-fps"] = float(math.hypot(wind_fps[0], wind_fps[1]))
        f["ic/vw-dir-deg"] = math.degrees(math.atan2(wind_fps[1], wind_fps[0]))
        if self.wind_field is not None:
            f["atmosphere/turb-type"] = 0  # none: the aircraft flies in the field's gusts only
        f["ic/psi-true-deg"] = 0.0  # north: the fixed frame is the start's local NED
        f["ic/phi-deg"] = 0.0
        ground_fps = units.metres_to_feet(self.initial_velocity())
        for axis, value in zip(("vn", "ve", "vd"), ground_fps, strict=True):
            f[f"ic/{axis}-fps"] = float(value)
        if not f.run_ic():
            raise TrimError(f"JSBSim rejected the initial conditions ({self._last_messages()})")
        for i in range(self.engine_count):
            f[f"propulsion/engine[{i}]/set-running"] = 1
        f["gear/gear-cmd-norm"] = 0.0
        f["gear/gear-pos-norm"] = 0.0
        f["propulsion/fuel_freeze"] = 1
        if self._requested_tow_point is not None:
            location = units.body_offset_to_structural(self._requested_tow_point, self._cg_in())
            for axis, value in zip("xyz", location, strict=True):
                f[f"{_TOW}/location-{axis}-in"] = float(value)

        # at the start the aircraft's local NED is the fixed frame
        self._write_force(np.asarray(tow_force, dtype=float), np.asarray(tow_force, dtype=float))
        try:
            f.do_trim(1)
        except jsbsim.TrimFailureError as error:
            force_n = float(np.linalg.norm(tow_force))
            raise TrimError(
                f"JSBSim could not trim {self.aircraft!r} at {speed:g} m/s, "
                f"{self.altitude_m:g} m, climb {self.climb_rate_m_s(0.0):g} m/s with a tow force "
                f"of {force_n:.0f} N ({error}; {self._last_messages()}). Lower the tow force or "
                "the climb rate, choose a speed and altitude inside the aircraft's envelope "
                "(learjet35 with a 1 kN tow force trims from 73 m/s at 3000 m and from "
                "140 m/s at 12000 m up to its M_MO 0.81), or another aircraft."
            ) from error

        self._steps = 0
        lat0 = f["position/lat-geod-rad"]
        lon0 = f["position/long-gc-rad"]
        origin = self._tow_point_ecef_m(lat0, lon0)
        self.frame = units.FixedFrame(origin, lat0, lon0)
        r_body, body_to_ecef = self._tow_offset_and_body_to_ecef(lat0, lon0)
        offset_ned = units.ecef_to_ned_matrix(lat0, lon0) @ body_to_ecef @ r_body
        self._origin_altitude_m = f["position/h-sl-meters"] - offset_ned[2]
        self.trim_controls = ControlCommands(
            throttle=f["fcs/throttle-cmd-norm"],
            elevator=f["fcs/elevator-cmd-norm"],
            aileron=f["fcs/aileron-cmd-norm"],
            rudder=f["fcs/rudder-cmd-norm"],
        )
        self.trim_report = {
            "alpha_deg": f["aero/alpha-deg"],
            "throttle": f["fcs/throttle-cmd-norm"],
            "pitch_trim_norm": f["fcs/pitch-trim-cmd-norm"],
            "elevator_rad": f["fcs/elevator-pos-rad"],
            "pitch_deg": f["attitude/theta-deg"],
        }
        self.autopilot = Autopilot(
            self.speed_m_s, self.turn_rate_rad_s, self.climb_rate_m_s, self.gains
        )
        self.autopilot.reset(
            0.0,
            f["position/h-sl-meters"],
            self.trim_controls,
            f["attitude/phi-rad"],
            math.atan2(f["velocities/v-east-fps"], f["velocities/v-north-fps"]),
        )
        return self._state(0.0)

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        """Fly to ``time`` (s) with the cable force ``tow_force`` (N, fixed frame) held constant.

        JSBSim steps at its own rate; the state is that of the last JSBSim step at or before
        ``time`` plus dt/2, so a cable step that is a whole number of JSBSim steps is exact.
        """
        if self.autopilot is None or self.frame is None:
            raise RuntimeError("call start() before advance()")
        # flat earth, as the cable model assumes (gravity along +z everywhere): the fixed
        # frame's axes are the local NED axes wherever the aircraft is, so the force goes to
        # JSBSim's LOCAL frame unrotated
        force = np.asarray(tow_force, dtype=float)
        self._write_force(force, force)
        target_steps = round(time / self.dt)
        if target_steps < self._steps:
            raise ValueError(
                f"time {time} s is before the tow point's time {self._steps * self.dt} s"
            )
        self._fly_to_step(target_steps)
        return self._state(time)

    # ---------------------------------------------------------------- helpers
    def _set_wind(self, time: float) -> None:
        """JSBSim's wind for its next step: the field's at the aircraft at ``time``."""
        assert self.wind_field is not None and self._last_fix is not None
        fix_time, position, velocity = self._last_fix
        where = position + (time - fix_time) * velocity
        wind_fps = units.metres_to_feet(self.wind_field.velocity(where.reshape(1, 3), time)[0])
        f = self.fdm
        f["atmosphere/wind-north-fps"] = float(wind_fps[0])
        f["atmosphere/wind-east-fps"] = float(wind_fps[1])
        f["atmosphere/wind-down-fps"] = float(wind_fps[2])

    def _write_force(self, force_fixed_n: np.ndarray, force_local_n: np.ndarray) -> None:
        """The cable force: magnitude 1 and the components in lbf (JSBSim scales by both)."""
        self._force_fixed = force_fixed_n.copy()
        f = self.fdm
        lbf = units.newtons_to_pounds(force_local_n)
        f[f"{_TOW}/magnitude"] = 1.0
        f[f"{_TOW}/x"] = float(lbf[0])
        f[f"{_TOW}/y"] = float(lbf[1])
        f[f"{_TOW}/z"] = float(lbf[2])

    def _fly_to_step(self, target_steps: int) -> None:
        """JSBSim's steps up to step number ``target_steps``, the autopilot before each one.

        This runs at the flight model's rate (12 times a 0.1 s cable step), so the property
        nodes are looked up once per model (``_substep_nodes``) and read and written directly
        (0.46 us a read against 1.11 us by name), and the autopilot gets plain floats.
        """
        assert self.autopilot is not None
        update = self.autopilot.update_values
        run = self.fdm.run
        nodes = self._substep_nodes()
        vt, h_sl, v_down, phi, p, q, r, psidot, beta, v_east, v_north = nodes.reads
        throttles, elevator, aileron, rudder = nodes.throttles, *nodes.surfaces
        metres_per_foot = units.METRES_PER_FOOT
        atan2 = math.atan2
        dt = self.dt
        steps = self._steps
        set_wind = self._set_wind if self.wind_field is not None else None
        while steps < target_steps:
            if set_wind is not None:  # the field's wind at the aircraft, mid-step
                set_wind((steps + 0.5) * dt)
            throttle, elevator_cmd, aileron_cmd, rudder_cmd = update(
                steps * dt,
                vt() * metres_per_foot,
                h_sl(),
                -v_down() * metres_per_foot,
                phi(),
                p(),
                q(),
                r(),
                psidot(),
                beta(),
                # the start heads north: the track angle from north is the one from the start
                atan2(v_east(), v_north()),
            )
            for set_throttle in throttles:
                set_throttle(throttle)
            elevator(elevator_cmd)
            aileron(aileron_cmd)
            rudder(rudder_cmd)
            run()
            steps += 1
            self._steps = steps

    def _substep_nodes(self) -> _SubstepNodes:
        """The property nodes of the per-step loop, for the current model (a second start
        loads a fresh one)."""
        nodes = self.__dict__.get("_substep_nodes_cache")
        if nodes is None or nodes.fdm is not self.fdm:
            nodes = _SubstepNodes(self.fdm, self.engine_count)
            self.__dict__["_substep_nodes_cache"] = nodes
        return nodes

    def _tow_offset_and_body_to_ecef(self, lat: float, lon: float) -> tuple[np.ndarray, np.ndarray]:
        """The tow point's offset from the CG (body axes, m) and the body-to-ECEF rotation."""
        f = self.fdm
        body_to_ned = body_to_fixed(
            f["attitude/psi-rad"], f["attitude/theta-rad"], f["attitude/phi-rad"]
        )
        body_to_ecef = units.ecef_to_ned_matrix(lat, lon).T @ body_to_ned
        return self.tow_point_body_m, body_to_ecef

    def _tow_point_ecef_m(self, lat: float, lon: float) -> np.ndarray:
        f = self.fdm
        cg = units.METRES_PER_FOOT * np.array(
            [f["position/ecef-x-ft"], f["position/ecef-y-ft"], f["position/ecef-z-ft"]]
        )
        r_body, body_to_ecef = self._tow_offset_and_body_to_ecef(lat, lon)
        return cg + body_to_ecef @ r_body

    def _state(self, time: float) -> TowPointState:
        f = self.fdm
        lat, lon = f["position/lat-geod-rad"], f["position/long-gc-rad"]
        r_body, body_to_ecef = self._tow_offset_and_body_to_ecef(lat, lon)
        body_to_ned = units.ecef_to_ned_matrix(lat, lon) @ body_to_ecef
        cg = units.METRES_PER_FOOT * np.array(
            [f["position/ecef-x-ft"], f["position/ecef-y-ft"], f["position/ecef-z-ft"]]
        )
        offset_ned = body_to_ned @ r_body
        assert self.frame is not None
        # Flat earth, as the cable model assumes: the horizontal position is the start's NED
        # projection of the point, the vertical is its altitude change (a level flight stays at
        # z = const instead of sinking by x^2 / 2R below the start's tangent plane), and the
        # velocity is taken in the local NED axes: the earth's curvature over a run (a few
        # tenths of a degree of the vertical) is below what the cable model resolves.
        position = self.frame.position_from_ecef(cg + body_to_ecef @ r_body)
        altitude = f["position/h-sl-meters"] - offset_ned[2]
        position[2] = self._origin_altitude_m - altitude
        # velocity relative to the earth: CG velocity (local NED) plus omega x r, with omega
        # the body rates relative to the earth (JSBSim's p, q, r)
        v_cg = units.METRES_PER_FOOT * np.array(
            [f["velocities/v-north-fps"], f["velocities/v-east-fps"], f["velocities/v-down-fps"]]
        )
        omega = np.array(
            [f["velocities/p-rad_sec"], f["velocities/q-rad_sec"], f["velocities/r-rad_sec"]]
        )
        velocity = v_cg + body_to_ned @ np.cross(omega, r_body)
        self._last_fix = (float(time), position.copy(), velocity.copy())
        force = self._force_fixed
        outputs = {
            "aircraft_roll_rad": f["attitude/phi-rad"],
            "aircraft_pitch_rad": f["attitude/theta-rad"],
            # heading in (-pi, pi], continuous through the start's heading (north)
            "aircraft_yaw_rad": math.remainder(f["attitude/psi-rad"], 2.0 * math.pi),
            "aircraft_airspeed_m_s": f["velocities/vt-fps"] * units.METRES_PER_FOOT,
            "aircraft_throttle": f["fcs/throttle-cmd-norm"],
            "tow_force_x_N": float(force[0]),
            "tow_force_y_N": float(force[1]),
            "tow_force_z_N": float(force[2]),
        }
        return TowPointState(
            time=float(time),
            position=position,
            velocity=velocity,
            outputs=outputs,
        )
