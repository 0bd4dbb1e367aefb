"""The scenario keys: every key with its type, default, allowed range and meaning.

The sections of a scenario file (``TOP_LEVEL``, ``SECTIONS``, the weather tables, the body
models), the range checks they use, and the module's keys built from ``ModuleParameters``'
field metadata (``model_keys``); a model's own ``ModelError`` becomes a message naming the key
(``build_model``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from typing import Any

from towflight.body.module_parameters import ModuleParameters
from towflight.errors import ModelError, ScenarioError
from towflight.winch.constant_tension import TensionLoop
from towflight.winch.drum import DrumParameters


@dataclass(frozen=True)
class Field:
    """One scenario key.

    kind: "number", "integer", "string", "schedule" (a number or a breakpoint table),
    "vector" (three numbers), "numbers" (a list of numbers) or "vectors" (a list of three
    numbers each). ``check`` returns an error text for a bad value, or "".
    """

    kind: str
    default: Any
    doc: str
    check: Callable[[Any], str] | None = None
    choices: tuple[str, ...] = ()


def positive(value: float) -> str:
    return "" if value > 0 else "must be positive"


def non_negative(value: float) -> str:
    return "" if value >= 0 else "must be zero or positive"


def at_least(limit: float) -> Callable[[float], str]:
    def check(value: float) -> str:
        return "" if value >= limit else f"must be at least {limit}"

    return check


def between_open(low: float, high: float) -> Callable[[float], str]:
    """low < value <= high."""

    def check(value: float) -> str:
        if low < value <= high:
            return ""
        lower = "positive" if low == 0.0 else f"above {low}"
        return f"must be {lower}" if value <= low else f"must be at most {high:g}"

    return check


def between(low: float, high: float) -> Callable[[float], str]:
    def check(value: float) -> str:
        return "" if low <= value <= high else f"must be between {low} and {high}"

    return check


TOP_LEVEL: dict[str, Field] = {
    "name": Field("string", "", "a short name for the run (default: the file name)"),
    "description": Field("string", "", "what the scenario is"),
    "duration_s": Field("number", 150.0, "simulated time, s", positive),
    "dt_s": Field("number", 0.1, "time step, s (the paper: 0.1 s)", positive),
    "output_dt_s": Field(
        "number",
        "dt_s",
        "time between the levels written to the results, s: a whole multiple of dt_s "
        "(default: dt_s, every step)",
        positive,
    ),
}

#: the winch keys' defaults (docs/winch.md gives their sources)
DRUM, TENSION_LOOP = DrumParameters(), TensionLoop()

SECTIONS: dict[str, dict[str, Field]] = {
    "environment": {
        "air_density_kg_m3": Field(
            "number", 1.22, "air density rho, kg/m^3 (water: 1000)", between(0.0, 2000.0)
        ),
        "gravity_m_s2": Field("number", 9.81, "gravitational acceleration g, m/s^2", non_negative),
        "wind_m_s": Field("vector", [0.0, 0.0, 0.0], "uniform wind (x, y, z), m/s, fixed frame"),
        "atmosphere": Field(
            "string",
            "auto",
            "uniform: the cable and body see air_density_kg_m3 everywhere; isa: the standard "
            "atmosphere, each node and the body at its own altitude (tow.altitude_m at the "
            "fixed frame's origin, minus z); auto: isa in jsbsim mode (the JSBSim aircraft "
            "flies in the standard atmosphere), else uniform",
            choices=("auto", "uniform", "isa"),
        ),
    },
    "cable": {
        "length_m": Field(
            "number", 500.0, "unstretched length L at t = 0, m", between_open(0.0, 1e6)
        ),
        "diameter_m": Field(
            "number", 0.002, "unstretched diameter d_0, m (a thin cable)", between_open(0.0, 1.0)
        ),
        "mass_per_length_kg_m": Field(
            "number", 0.030, "mass per unstretched length mu, kg/m", positive
        ),
        "compliance_1_N": Field(
            "number", 1.516e-6, "e = 1/(EA), 1/N (steel: 1.516e-6)", between(0.0, 1e-2)
        ),
        "drag_coeff_tangential": Field(
            "number", 0.01, "tangential drag coefficient c_t", between(0.0, 10.0)
        ),
        "drag_coeff_normal": Field(
            "number", 0.5, "normal drag coefficient c_n", between(0.0, 10.0)
        ),
        "nodes": Field(
            "integer", 31, "nodes on the cable at t = 0 (the paper: 31 at 500 m)", at_least(3)
        ),
        "grading_ratio": Field(
            "number",
            1.15,
            "length ratio of adjacent elements, from the body end",
            between(1.0, 2.0),
        ),
        "inertia_form": Field(
            "string",
            "material",
            "inertia of (1)-(6): material (mu dV/dt, the derivation) or printed (the paper)",
            choices=("material", "printed"),
        ),
        "axial_damping_N_s": Field(
            "number",
            0.0,
            "Kelvin-Voigt material damping c in T = strain/e + c d(strain)/dt, N s (0: the "
            "paper's elastic cable). A mode of angular frequency w gets the damping ratio "
            "c e w / 2, so c = 2 zeta / (e w) = eta / (e w) for a loss factor eta measured at w. "
            "No published axial damping ratio of steel wire rope or polyester/HMPE rope was "
            "found in the sources searched (docs/derivation.md, 'Material damping'): take eta "
            "from a test of your rope. On the paper's 500 m steel tow (first axial mode "
            "1.0 Hz with the 31 kg drogue) c = 4500 gives zeta = 2 %",
            non_negative,
        ),
    },
    "tow": {
        "mode": Field(
            "string",
            "prescribed",
            "tow point driver: prescribed (the paper: the schedules are the path), jsbsim "
            "(JSBSim flies the schedules and feels the cable), replay (a recorded path)",
            choices=("prescribed", "jsbsim", "replay"),
        ),
        "speed_m_s": Field("schedule", 150.0, "flight-path speed of the tow point, m/s"),
        "turn_rate_rad_s": Field("schedule", 0.0, "turn rate, rad/s (positive turns right)"),
        "climb_rate_m_s": Field("schedule", 0.0, "climb rate, m/s (positive climbs)"),
        "payout_speed_m_s": Field(
            "schedule",
            0.0,
            "winch speed u_c, m/s (positive pays out); with [winch] model = motor, the "
            "drum's speed command",
        ),
        "aircraft": Field(
            "string",
            "learjet35",
            "jsbsim mode: the aircraft, learjet35 (aircraft/) or one bundled with jsbsim, e.g. "
            "global5000",
        ),
        "altitude_m": Field(
            "number",
            3000.0,
            "jsbsim mode: start altitude above sea level, m",
            between(0.0, 15000.0),
        ),
        "tow_point_m": Field(
            "vector",
            [],
            "jsbsim mode: tow point from the aircraft's centre of gravity, body axes (x forward, "
            "y right, z down), m; [] for the aircraft model's own",
        ),
        "tow_point": Field(
            "string",
            "tail",
            "jsbsim mode: where the cable leaves the aircraft: tail (the model's own, learjet35: "
            "the tail cone), left_pod or right_pod (learjet35: an underwing reel pod, one-sided, "
            "with the pod's mass and drag); tow_point_m, if given, overrides tail",
            choices=("tail", "left_pod", "right_pod"),
        ),
        "jsbsim_dt_s": Field(
            "number", 1.0 / 120.0, "jsbsim mode: JSBSim's own time step, s", between(1e-4, 0.05)
        ),
        "replay_file": Field(
            "string",
            "",
            "replay mode: a timeseries.csv with time_s, aircraft_{x,y,z}_m and "
            "aircraft_v{x,y,z}_m_s (e.g. of a jsbsim run); relative to the scenario file",
        ),
    },
    "winch": {
        "model": Field(
            "string",
            "schedule",
            "what sets the payout speed u_c (docs/winch.md): schedule (the paper: "
            "tow.payout_speed_m_s is u_c), motor (tow.payout_speed_m_s is the command of a "
            "drum with inertia, torque and acceleration limits, a speed controller and a slip "
            "clutch), constant_tension (the drum holds tension_setpoint_N at the aircraft end)",
            choices=("schedule", "motor", "constant_tension"),
        ),
        "inertia_kg_m2": Field(
            "number", DRUM.inertia, "drum with its wound cable, J, kg m^2", positive
        ),
        "radius_m": Field("number", DRUM.radius, "drum radius r, m", positive),
        "friction_N_m_s": Field(
            "number", DRUM.friction, "viscous bearing friction c, N m s/rad", non_negative
        ),
        "motor_torque_limit_N_m": Field(
            "number", DRUM.motor_torque_limit, "motor torque limit either way, N m", positive
        ),
        "max_acceleration_m_s2": Field(
            "number", DRUM.max_acceleration, "largest |du_c/dt| commanded, m/s^2", positive
        ),
        "max_jerk_m_s3": Field(
            "number",
            DRUM.max_jerk,
            "motor and constant_tension: largest |d^2u_c/dt^2| of the drum's speed reference, "
            "m/s^3 (rounds a ramp's corners over max_acceleration_m_s2 / max_jerk_m_s3 s); "
            "0: no limit",
            non_negative,
        ),
        "max_tension_N": Field(
            "number",
            DRUM.max_tension,
            "the slip clutch (brake) slips above this tension and the cable runs out, N",
            positive,
        ),
        "speed_loop_frequency_rad_s": Field(
            "number",
            DRUM.speed_loop_frequency,
            "natural frequency of the drum's speed loop, rad/s",
            positive,
        ),
        "speed_loop_damping": Field(
            "number", DRUM.speed_loop_damping, "damping ratio of the drum's speed loop", positive
        ),
        "tension_setpoint_N": Field(
            "number",
            TENSION_LOOP.tension_setpoint,
            "constant_tension: the tension held at the aircraft end, N",
            positive,
        ),
        "max_speed_m_s": Field(
            "number",
            TENSION_LOOP.max_speed,
            "constant_tension: the largest payout or reel-in speed, m/s",
            positive,
        ),
        "tension_loop_damper_N_s_m": Field(
            "number",
            TENSION_LOOP.design_damper,
            "constant_tension: the cable's damping of payout speed b the tension loop is "
            "designed for, N s/m (measured on the 500 m drogue tow, docs/winch.md)",
            positive,
        ),
        "tension_loop_frequency_rad_s": Field(
            "number",
            TENSION_LOOP.frequency,
            "constant_tension: the rate the tension error closes at against that b, rad/s",
            positive,
        ),
        "tension_loop_rolloff_rad_s": Field(
            "number",
            TENSION_LOOP.rolloff,
            "constant_tension: the low-pass on the tension error, rad/s (well below the "
            "cable's stretching mode)",
            positive,
        ),
        "tension_loop_damping": Field(
            "number",
            TENSION_LOOP.damping,
            "constant_tension: the low-pass's damping ratio",
            positive,
        ),
    },
    "solver": {
        "method": Field(
            "string", "broyden", "per-step nonlinear solver", choices=("broyden", "newton")
        ),
        "tolerance": Field("number", 1e-10, "scaled residual at convergence", between(1e-14, 1e-3)),
        "max_iterations": Field("integer", 60, "iterations allowed per step", at_least(1)),
        "time_scheme": Field(
            "string",
            "box",
            "time levels of cable and body: box (the paper's centred scheme, no numerical "
            "dissipation) or generalized_alpha (second order too, damps the highest "
            "frequencies by rho_infinity per step; cable and body together)",
            choices=("box", "generalized_alpha"),
        ),
        "rho_infinity": Field(
            "number",
            0.5,
            "generalized_alpha: amplitude kept per step by the highest frequencies "
            "(1: none damped, the box scheme; 0: removed in one step)",
            between(0.0, 1.0),
        ),
    },
}


def positive_components(value: list[float]) -> str:
    return "" if all(v > 0 for v in value) else "must have positive components"


#: the weather's tables inside [environment] (docs/weather.md, towflight/weather/): named
#: "environment.<table>", each key set as ``--set environment.<table>.<key>=...``. The gust
#: is an array of tables ([[environment.gust]], or one [environment.gust] table); its keys
#: without a default are left out when not given.
WEATHER_SECTIONS: dict[str, dict[str, Field]] = {
    "environment.wind_profile": {
        "altitude_m": Field(
            "numbers",
            [],
            "wind profile: altitudes above sea level, m, strictly increasing ([]: no profile, "
            "the uniform wind_m_s); replaces wind_m_s",
        ),
        "wind_m_s": Field(
            "vectors",
            [],
            "wind profile: the wind (x, y, z), m/s, fixed frame, at each altitude_m (linear "
            "between rows, held beyond the ends)",
        ),
    },
    "environment.gust": {
        "amplitude_m_s": Field("number", None, "1 - cosine gust: its peak V_m, m/s (required)"),
        "direction": Field(
            "vector", [0.0, 0.0, -1.0], "the gust velocity's direction, fixed frame (up-gust)"
        ),
        "start_m": Field(
            "number",
            None,
            "gust in space: its front's distance along front_normal at t = 0, m (the front "
            "drifts with the mean wind)",
        ),
        "length_m": Field("number", None, "gust in space: its whole length 2 d_m, m", positive),
        "front_normal": Field(
            "vector", [1.0, 0.0, 0.0], "gust in space: the normal of its front (the heading)"
        ),
        "start_s": Field("number", None, "gust in time (everywhere at once): its start, s"),
        "duration_s": Field("number", None, "gust in time: its duration, s", positive),
    },
    "environment.turbulence": {
        "model": Field(
            "string",
            "none",
            "continuous turbulence, frozen in the air and carried by the mean wind: none, "
            "dryden or von_karman (MIL-F-8785C / MIL-HDBK-1797 spectra)",
            choices=("none", "dryden", "von_karman"),
        ),
        "intensity": Field(
            "string",
            "",
            "the specification's level, sigma by height (at 3000 m: light 1.84, moderate "
            '2.88, severe 7.05 m/s); "" when sigma_m_s is given',
            choices=("", "light", "moderate", "severe"),
        ),
        "sigma_m_s": Field(
            "vector",
            [],
            "explicit intensities [sigma_u, sigma_v, sigma_w], m/s, instead of intensity",
            positive_components,
        ),
        "length_scale_m": Field(
            "vector",
            [],
            "scale lengths [L_u, L_v, L_w], m ([]: the specification's at tow.altitude_m)",
            positive_components,
        ),
        "seed": Field("integer", 0, "random seed: same seed, same air", non_negative),
        "modes": Field(
            "integer",
            510,
            "random Fourier modes (cost ~ points x modes; the variance is exact for any)",
            at_least(3),
        ),
        "shortest_wavelength_m": Field(
            "number", 1.0, "the finest scale the field represents, m", positive
        ),
    },
}

SECTIONS.update(WEATHER_SECTIONS)

#: body keys depend on the body model
BODY_MODELS: dict[str, dict[str, Field]] = {
    "drogue": {
        "mass_kg": Field("number", 31.0, "mass, kg (the paper's module: 31 kg)", positive),
        "drag_area_m2": Field(
            "number", 0.05, "drag coefficient times reference area C_D S, m^2", positive
        ),
    },
}


def model_keys(model: type) -> dict[str, Field]:
    """The scenario keys of a model's parameter dataclass: one per field (the key is the
    field's name, which carries its unit), its default, and its meaning from the field's
    metadata (``body.module_parameters.parameter``)."""
    keys: dict[str, Field] = {}
    for item in dataclass_fields(model):
        meta = item.metadata
        doc = f"{meta['description']}, {meta['unit']}" if meta["unit"] else meta["description"]
        if meta["choices"]:
            keys[item.name] = Field("string", item.default, doc, choices=meta["choices"])
        else:
            keys[item.name] = Field("number", float(item.default), doc)
    return keys


def build_model(model: type, section: str, values: Mapping[str, Any]) -> Any:
    """The model ``model`` from a section's validated values: each key to the field of its
    name; a ``ModelError`` becomes a ``ScenarioError`` naming the key (exit 2)."""
    names = {item.name for item in dataclass_fields(model)}
    try:
        return model(**{key: value for key, value in values.items() if key in names})
    except ModelError as exc:
        raise ScenarioError(f"[{section}] {exc.parameter} {exc.problem}") from None


BODY_MODELS["module"] = model_keys(ModuleParameters)

#: whole-body checks beyond single keys (they raise ScenarioError naming the key)
BODY_CHECKS: dict[str, Callable[[dict[str, Any]], Any]] = {
    "module": lambda keys: build_model(ModuleParameters, "body", keys),
}
