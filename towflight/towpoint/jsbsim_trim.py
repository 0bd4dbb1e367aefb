"""The JSBSim aircraft's start: initial conditions and the trim with the steady cable force.

The start is straight flight at the climb angle of the climb-rate schedule at t = 0, heading
north (the fixed frame is the start's local NED), trimmed by JSBSim's full trim with the cable
force already applied. Fuel is frozen (``propulsion/fuel_freeze``), so the mass and CG stay
those of the trim: a tow mission of a few minutes burns about 1-2 % of the mass, which the
autopilot absorbs.
"""

from __future__ import annotations

import math

import jsbsim
import numpy as np

from towflight.errors import TowflightError
from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot import ControlCommands
from towflight.towpoint.jsbsim_model import QuietLogger, last_messages


class TrimError(TowflightError):
    """JSBSim could not trim the aircraft at the requested start conditions."""


def initial_flight_path_angle(speed_m_s: float, climb_rate_m_s: float) -> float:
    """The climb angle of a climb rate at an airspeed, rad."""
    ratio = climb_rate_m_s / speed_m_s if speed_m_s > 0 else 0.0
    if abs(ratio) >= 1.0:
        raise TrimError("the climb rate at t = 0 exceeds the speed: lower it")
    return math.asin(ratio)


def set_initial_conditions(
    fdm: jsbsim.FGFDMExec,
    *,
    altitude_m: float,
    latitude_deg: float,
    longitude_deg: float,
    wind_m_s: np.ndarray,
    ground_velocity_m_s: np.ndarray,
    turbulence_off: bool,
    engine_count: int,
    logger: QuietLogger,
) -> None:
    """The start's initial conditions, run, with the engines running, the gear up and the
    fuel frozen; ``logger`` holds JSBSim's messages, quoted if it rejects them."""
    f = fdm
    f["ic/h-sl-ft"] = units.metres_to_feet(altitude_m)
    f["ic/lat-geod-deg"] = latitude_deg
    f["ic/long-gc-deg"] = longitude_deg
    # The scenario's wind, in the start's NED axes (= the fixed frame's): run_ic copies the
    # initial condition's wind to the atmosphere (atmosphere/wind-*-fps), where the trim
    # and the flight keep it. The start is given by its velocity over the ground (the
    # airspeed along north plus the wind), which JSBSim turns into an airspeed of exactly
    # the commanded one; setting ic/vt-fps with a wind instead gives a wrong airspeed in
    # JSBSim 1.3.3 (measured: 170 m/s for 150 asked in a 10 m/s headwind).
    wind_fps = units.metres_to_feet(wind_m_s)
    f["ic/vw-mag-fps"] = float(math.hypot(wind_fps[0], wind_fps[1]))
    f["ic/vw-dir-deg"] = math.degrees(math.atan2(wind_fps[1], wind_fps[0]))
    if turbulence_off:
        f["atmosphere/turb-type"] = 0  # none: the aircraft flies in the field's gusts only
    f["ic/psi-true-deg"] = 0.0  # north: the fixed frame is the start's local NED
    f["ic/phi-deg"] = 0.0
    ground_fps = units.metres_to_feet(ground_velocity_m_s)
    for axis, value in zip(("vn", "ve", "vd"), ground_fps, strict=True):
        f[f"ic/{axis}-fps"] = float(value)
    if not f.run_ic():
        raise TrimError(f"JSBSim rejected the initial conditions ({last_messages(logger)})")
    for i in range(engine_count):
        f[f"propulsion/engine[{i}]/set-running"] = 1
    f["gear/gear-cmd-norm"] = 0.0
    f["gear/gear-pos-norm"] = 0.0
    f["propulsion/fuel_freeze"] = 1


def trim(fdm: jsbsim.FGFDMExec, describe: str, logger: QuietLogger) -> None:
    """JSBSim's full trim; ``describe`` is the start (aircraft, speed, altitude, climb, force)
    for the message if it fails, with JSBSim's last messages from ``logger``."""
    try:
        fdm.do_trim(1)
    except jsbsim.TrimFailureError as error:
        raise TrimError(
            f"JSBSim could not trim {describe} ({error}; {last_messages(logger)}). Lower the "
            "tow force or the climb rate, choose a speed and altitude inside the aircraft's "
            "envelope (learjet35 with a 1 kN tow force trims from 73 m/s at 3000 m and from "
            "140 m/s at 12000 m up to its M_MO 0.81), or another aircraft."
        ) from error


def trimmed_controls(fdm: jsbsim.FGFDMExec) -> ControlCommands:
    """The trim's control positions (the autopilot's integrators start from them)."""
    return ControlCommands(
        throttle=fdm["fcs/throttle-cmd-norm"],
        elevator=fdm["fcs/elevator-cmd-norm"],
        aileron=fdm["fcs/aileron-cmd-norm"],
        rudder=fdm["fcs/rudder-cmd-norm"],
    )


def trim_report(fdm: jsbsim.FGFDMExec) -> dict[str, float]:
    """What the trim found: angle of attack, throttle, pitch trim, elevator, pitch."""
    return {
        "alpha_deg": fdm["aero/alpha-deg"],
        "throttle": fdm["fcs/throttle-cmd-norm"],
        "pitch_trim_norm": fdm["fcs/pitch-trim-cmd-norm"],
        "elevator_rad": fdm["fcs/elevator-pos-rad"],
        "pitch_deg": fdm["attitude/theta-deg"],
    }
