"""Coupled-mode tow point: JSBSim flies the towing aircraft, with the cable force acting on it.

``JSBSimTowPoint`` implements the ``TowPoint`` protocol. The aircraft is a JSBSim model: our own
``learjet35``, or any aircraft bundled with the jsbsim package by name (for example
``global5000``), given a tow force at load time (``jsbsim_model``).

Each cable step, ``advance`` holds the cable force constant (written to JSBSim in lbf in its
LOCAL, north-east-down frame), steps JSBSim at its own rate (default 1/120 s, so a 0.1 s cable
step is 12 JSBSim steps), runs the autopilot before every JSBSim step, and returns the tow
point's position and velocity in the fixed frame.

Its parts: loading the model (``jsbsim_model``), the start's trim (``jsbsim_trim``), the
property nodes of the per-step loop (``jsbsim_nodes``), the per-step flight and the tow
point's state (``jsbsim_flight``), the autopilot (``autopilot``, compiled in
``autopilot_kernel``).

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
from collections.abc import Sequence

import jsbsim
import numpy as np

from towflight.schedule import Schedule
from towflight.towpoint import jsbsim_model
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot import (
    Autopilot,
    AutopilotGains,
    ControlCommands,
    Saturation,
)
from towflight.towpoint.base import TowPointState
from towflight.towpoint.jsbsim_flight import Flight, write_tow_force
from towflight.towpoint.jsbsim_model import (
    POD_TOW_POINTS_IN,
    REEL_WEIGHT_LBS,
    TOW_FORCE_NAME,
    TOW_POINT_NAMES,
    AircraftModelError,
)
from towflight.towpoint.jsbsim_nodes import PropertyNodes
from towflight.towpoint.jsbsim_trim import (
    TrimError,
    initial_flight_path_angle,
    set_initial_conditions,
    trim,
    trim_report,
    trimmed_controls,
)
from towflight.weather.field import WindField

__all__ = [
    "GAINS_FOR_AIRCRAFT",
    "POD_TOW_POINTS_IN",
    "REEL_WEIGHT_LBS",
    "TOW_FORCE_NAME",
    "TOW_POINT_NAMES",
    "AircraftModelError",
    "JSBSimTowPoint",
    "TrimError",
]

# Autopilot gains for models other than learjet35 (which flies with the defaults). The
# global5000 needs a softer climb-rate loop (its pitch loop oscillates with a 35 s period at the
# learjet's gains) and more turn compensation; with these it flies the 0.0748 rad/s turn at
# 150 m/s with the radius within 0.1 % and the altitude within 1.7 m, and the 5 m/s climb.
GAINS_FOR_AIRCRAFT: dict[str, AutopilotGains] = {
    "global5000": AutopilotGains(
        climb_p=0.02, climb_i=0.006, pitch_rate_damping=0.3, turn_compensation=0.25
    ),
}


class JSBSimTowPoint:
    """A tow point on an aircraft flown by JSBSim under the schedules' autopilot.

    Args:
        aircraft: ``learjet35`` (or another folder of the repository's ``aircraft/``), or the
            name of an aircraft bundled with jsbsim (e.g. ``global5000``).
        tow_point_body_m: the tow point's offset from the centre of gravity, body axes
            (x forward, y right, z down), m. Default: the model's own tow point (learjet35:
            the tail cone, 7.24 m aft of and 0.41 m above the CG), or for a bundled model the
            tail point of ``jsbsim_model._default_tail_location``.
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
        self._aircraft_path, self._temporary_dir = jsbsim_model.find_model(aircraft, self)
        self._logger = jsbsim_model.QuietLogger()
        self.fdm = self._load()
        self.autopilot: Autopilot | None = None
        self.trim_controls: ControlCommands | None = None
        self.trim_report: dict[str, float] = {}
        self.wind_field = wind_field
        self._flight: Flight | None = None

    def _load(self) -> jsbsim.FGFDMExec:
        return jsbsim_model.load_model(
            self.aircraft, self._aircraft_path, self._logger, self.dt, self.tow_point
        )

    # ------------------------------------------------------------- properties
    @property
    def engine_count(self) -> int:
        return int(self.fdm.get_propulsion().get_num_engines())

    @property
    def mass_kg(self) -> float:
        return float(units.slugs_to_kilograms(self.fdm["inertia/mass-slugs"]))

    def _cg_in(self) -> np.ndarray:
        return jsbsim_model.cg_in(self.fdm)

    @property
    def tow_point_body_m(self) -> np.ndarray:
        """The tow point's offset from the CG in body axes, m (x forward, y right, z down)."""
        return units.structural_offset_to_body(
            jsbsim_model.tow_location_in(self.fdm), self._cg_in()
        )

    @property
    def saturations(self) -> list[Saturation]:
        """When the autopilot reached a limit (which, from when to when); [] before start."""
        return [] if self.autopilot is None else list(self.autopilot.saturation.intervals)

    @property
    def frame(self) -> units.FixedFrame | None:
        """The fixed frame (the start's local NED, origin at the tow point); None before
        start."""
        return None if self._flight is None else self._flight.frame

    @property
    def _steps(self) -> int:
        """JSBSim's steps flown since the start."""
        return 0 if self._flight is None else self._flight.steps

    # --------------------------------------------------------------- protocol
    def initial_velocity(self) -> np.ndarray:
        """The velocity over the ground at t = 0, m/s: the commanded airspeed along +x (tilted
        up by a climb at t = 0) plus the wind."""
        speed = self.speed_m_s(0.0)
        gamma = initial_flight_path_angle(speed, self.climb_rate_m_s(0.0))
        return speed * np.array([math.cos(gamma), 0.0, -math.sin(gamma)]) + self.wind_m_s

    def start(self, tow_force: np.ndarray) -> TowPointState:
        """Trim at t = 0 in straight flight with the steady cable force (N, fixed frame)."""
        if self.autopilot is not None:  # a second start: begin from a fresh model
            self.fdm = self._load()
        f = self.fdm
        nodes = PropertyNodes(f, self.engine_count)
        set_initial_conditions(
            f,
            altitude_m=self.altitude_m,
            latitude_deg=self.latitude_deg,
            longitude_deg=self.longitude_deg,
            wind_m_s=self.wind_m_s,
            ground_velocity_m_s=self.initial_velocity(),
            turbulence_off=self.wind_field is not None,
            engine_count=self.engine_count,
            logger=self._logger,
        )
        if self._requested_tow_point is not None:
            location = units.body_offset_to_structural(self._requested_tow_point, self._cg_in())
            for axis, value in zip("xyz", location, strict=True):
                f[f"{jsbsim_model.TOW}/location-{axis}-in"] = float(value)

        tow_force = np.asarray(tow_force, dtype=float)
        # at the start the aircraft's local NED is the fixed frame
        write_tow_force(nodes, tow_force)
        trim(
            f,
            f"{self.aircraft!r} at {self.speed_m_s(0.0):g} m/s, {self.altitude_m:g} m, climb "
            f"{self.climb_rate_m_s(0.0):g} m/s with a tow force of "
            f"{float(np.linalg.norm(tow_force)):.0f} N",
            self._logger,
        )
        self.trim_controls = trimmed_controls(f)
        self.trim_report = trim_report(f)
        self.autopilot = Autopilot(
            self.speed_m_s, self.turn_rate_rad_s, self.climb_rate_m_s, self.gains
        )
        self._flight = Flight(
            f, nodes, self.autopilot, self.tow_point_body_m, self.dt, self.wind_field
        )
        self._flight.force_fixed = tow_force.copy()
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
        flight = self._flight
        if flight is None:
            raise RuntimeError("call start() before advance()")
        target_steps = round(time / self.dt)
        if target_steps < flight.steps:
            raise ValueError(
                f"time {time} s is before the tow point's time {flight.steps * self.dt} s"
            )
        flight.write_force(tow_force)
        flight.fly_to_step(target_steps)
        return flight.state(time)

    # ---------------------------------------------------------------- helpers
    def _write_force(self, force_fixed_n: np.ndarray) -> None:
        assert self._flight is not None
        self._flight.write_force(force_fixed_n)

    def _state(self, time: float) -> TowPointState:
        assert self._flight is not None
        return self._flight.state(time)
