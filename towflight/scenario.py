"""Scenario files: TOML in, a validated plain dictionary out.

Every key is declared below with its type, default, allowed range and meaning; an unknown key,
a wrong type or a value out of range raises ``ScenarioError`` naming the key and what is
allowed (a typo must not pass silently). The result has every key filled in, so it can be
written back as the resolved scenario of a run. It knows the models' parameters (the module's keys
are the fields of ``ModuleParameters``, declared from their metadata by ``model_keys``) and
turns a model's own ``ModelError`` into a message naming the key (``build_model``), but builds
no simulation: ``towflight.assemble`` turns a validated scenario into one.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import Any

from towflight.body.module_parameters import ModuleParameters
from towflight.errors import ModelError, ScenarioError
from towflight.limits import check_sizes
from towflight.package_data import DEFAULT_SCENARIO, scenario_file
from towflight.schedule import INTERPOLATIONS, Schedule
from towflight.weather import WeatherConfig, WeatherConfigError
from towflight.weather import from_mapping as weather_from_mapping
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


def _describe(kind: str) -> str:
    return {
        "number": "a number",
        "integer": "an integer",
        "string": "a string",
        "schedule": "a number or a table {times_s = [...], values = [...], interp = ...}",
        "vector": "a list of three numbers",
        "numbers": "a list of numbers",
        "vectors": "a list of [x, y, z] lists",
    }[kind]


#: no input is larger than this: products of two inputs stay finite in double precision
MAX_MAGNITUDE = 1e100


def _is_number(value: Any) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and abs(value) <= MAX_MAGNITUDE
    )


def _unknown_key(where: str, key: str, allowed: Mapping[str, Any]) -> ScenarioError:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return ScenarioError(f"{where}{key}: unknown key{hint}; allowed keys are: {', '.join(allowed)}")


def _validate_schedule(label: str, value: Any) -> Any:
    if _is_number(value):
        return float(value)
    if not isinstance(value, dict):
        raise ScenarioError(f"{label}: must be {_describe('schedule')}, not {value!r}")
    allowed = {"times_s": None, "values": None, "interp": None}
    for key in value:
        if key not in allowed:
            raise _unknown_key(f"{label}.", key, allowed)
    for key in ("times_s", "values"):
        if key not in value:
            raise ScenarioError(f"{label}: a schedule table needs {key} (a list of numbers)")
        items = value[key]
        if not isinstance(items, list) or not items or not all(_is_number(v) for v in items):
            raise ScenarioError(f"{label}.{key}: must be a non-empty list of numbers")
    interp = value.get("interp", "linear")
    if interp not in INTERPOLATIONS:
        raise ScenarioError(
            f"{label}.interp: {interp!r} is not allowed; use one of {', '.join(INTERPOLATIONS)}"
        )
    try:
        Schedule(tuple(map(float, value["times_s"])), tuple(map(float, value["values"])), interp)
    except ValueError as exc:
        raise ScenarioError(f"{label}: {exc}") from exc
    return {
        "times_s": [float(v) for v in value["times_s"]],
        "values": [float(v) for v in value["values"]],
        "interp": interp,
    }


def _validate_value(label: str, spec: Field, value: Any) -> Any:
    kind = spec.kind
    if kind == "schedule":
        resolved = _validate_schedule(label, value)
        values = [resolved] if _is_number(resolved) else resolved["values"]
        if spec.check:
            for v in values:
                problem = spec.check(v)
                if problem:
                    raise ScenarioError(f"{label}: {problem} (got {v})")
        return resolved
    if kind == "number":
        if not _is_number(value):
            if isinstance(value, float) and math.isfinite(value):
                raise ScenarioError(
                    f"{label}: {value!r} is larger than any input may be ({MAX_MAGNITUDE:g})"
                )
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
        value = float(value)
    elif kind == "integer":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int) or isinstance(value, bool):
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
    elif kind == "string":
        if not isinstance(value, str):
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
        if spec.choices and value not in spec.choices:
            raise ScenarioError(
                f"{label}: {value!r} is not allowed; use one of "
                f"{', '.join(c or chr(34) * 2 for c in spec.choices)}"
            )
    elif kind == "vector":
        empty_allowed = spec.default == [] and value == []
        if not empty_allowed and not (
            isinstance(value, list) and len(value) == 3 and all(_is_number(v) for v in value)
        ):
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
        value = [float(v) for v in value]
    elif kind == "numbers":
        if not isinstance(value, list) or not all(_is_number(v) for v in value):
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
        value = [float(v) for v in value]
    elif kind == "vectors":
        if not isinstance(value, list) or not all(
            isinstance(v, list) and len(v) == 3 and all(_is_number(c) for c in v) for v in value
        ):
            raise ScenarioError(f"{label}: must be {_describe(kind)}, not {value!r}")
        value = [[float(c) for c in v] for v in value]
    if spec.check:
        problem = spec.check(value)
        if problem:
            raise ScenarioError(f"{label}: {problem} (got {value})")
    return value


def _subtables(section: str) -> dict[str, dict[str, Field]]:
    """The tables declared inside ``section`` ("environment.turbulence" -> "turbulence")."""
    prefix = f"{section}."
    return {
        name.removeprefix(prefix): fields
        for name, fields in SECTIONS.items()
        if name.startswith(prefix)
    }


def _fill_tables(label: str, fields: dict[str, Field], given: Any) -> list[dict[str, Any]]:
    """An array of tables ([[environment.gust]]; one table is an array of one): each key
    checked, the defaults filled in, and keys without a default left out unless given."""
    entries = [given] if isinstance(given, dict) else given
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ScenarioError(f"[{label}]: must be an array of tables [[{label}]], not {given!r}")
    resolved = []
    for i, entry in enumerate(entries):
        where = f"[{label}][{i}]" if len(entries) > 1 else f"[{label}]"
        for key in entry:
            if key not in fields:
                raise _unknown_key(f"{where} ", key, fields)
        table = {}
        for key, spec in fields.items():
            if key in entry:
                table[key] = _validate_value(f"{where} {key}", spec, entry[key])
            elif spec.default is not None:
                table[key] = copy.deepcopy(spec.default)
        resolved.append(table)
    return resolved


def _fill_with_subtables(section: str, given: Any) -> dict[str, Any]:
    """A section with its declared tables (``_subtables``) filled in as well."""
    subtables = _subtables(section)
    fields = SECTIONS[section]
    if not subtables or not isinstance(given, dict):
        return _fill_section(section, fields, given)
    for key in given:
        if key not in fields and key not in subtables:
            raise _unknown_key(f"[{section}] ", key, {**fields, **subtables})
    resolved = _fill_section(
        section, fields, {k: v for k, v in given.items() if k not in subtables}
    )
    for name, sub_fields in subtables.items():
        label = f"{section}.{name}"
        if name == "gust":
            resolved[name] = _fill_tables(label, sub_fields, given.get(name, []))
        else:
            resolved[name] = _fill_section(label, sub_fields, given.get(name, {}))
    return resolved


def weather(environment: Mapping[str, Any]) -> WeatherConfig:
    """The weather of a validated [environment] section (``towflight.weather``): the keys
    left at their "none given" defaults ("" and []) are left out; a combination the weather
    refuses raises ScenarioError naming the key."""
    table: dict[str, Any] = {"wind_m_s": environment["wind_m_s"]}
    profile = environment["wind_profile"]
    if profile["altitude_m"] or profile["wind_m_s"]:
        table["wind_profile"] = profile
    table["gust"] = environment["gust"]
    table["turbulence"] = {k: v for k, v in environment["turbulence"].items() if v not in ("", [])}
    try:
        return weather_from_mapping(table)
    except WeatherConfigError as exc:
        raise ScenarioError(str(exc)) from None


def _fill_section(label: str, fields: dict[str, Field], given: Any) -> dict[str, Any]:
    if not isinstance(given, dict):
        raise ScenarioError(f"[{label}]: must be a table of keys, not {given!r}")
    for key in given:
        if key not in fields:
            raise _unknown_key(f"[{label}] ", key, fields)
    return {
        key: _validate_value(f"[{label}] {key}", spec, given.get(key, copy.deepcopy(spec.default)))
        for key, spec in fields.items()
    }


def validate(raw: Mapping[str, Any]) -> dict[str, Any]:
    """Check every key of a parsed scenario and fill in the defaults."""
    allowed = {**TOP_LEVEL, **{k: v for k, v in SECTIONS.items() if "." not in k}, "body": None}
    for key in raw:
        if key not in allowed:
            raise _unknown_key("", key, allowed)
    resolved: dict[str, Any] = {}
    for key, spec in TOP_LEVEL.items():
        # a default naming another key (output_dt_s: dt_s) takes that key's value
        default = spec.default
        if isinstance(default, str):
            default = resolved.get(default, default)
        resolved[key] = _validate_value(key, spec, raw.get(key, default))
    for section in SECTIONS:
        if "." not in section:  # a table inside a section is filled with its section
            resolved[section] = _fill_with_subtables(section, raw.get(section, {}))
    body = raw.get("body", {})
    if not isinstance(body, dict):
        raise ScenarioError(f"[body]: must be a table of keys, not {body!r}")
    model = body.get("model", "drogue")
    if model not in BODY_MODELS:
        raise ScenarioError(
            f"[body] model: {model!r} is not allowed; use one of {', '.join(BODY_MODELS)}"
        )
    fields = {"model": Field("string", "drogue", "towed body model"), **BODY_MODELS[model]}
    # keys of the other body models are checked and kept but unused, so that one file can
    # switch models with --set body.model=...; a key no model knows is still an error
    others = {
        key: spec
        for name, model_fields in BODY_MODELS.items()
        if name != model
        for key, spec in model_fields.items()
        if key not in fields
    }
    for key in body:
        if key not in fields and key not in others:
            raise _unknown_key("[body] ", key, {**fields, **others})
    resolved["body"] = _fill_section("body", fields, {k: v for k, v in body.items() if k in fields})
    for key in body:
        if key in others:
            resolved["body"][key] = _validate_value(f"[body] {key}", others[key], body[key])
    check = BODY_CHECKS.get(model)
    if check is not None:
        check({k: v for k, v in resolved["body"].items() if k in BODY_MODELS[model]})
    tow = resolved["tow"]
    weather(resolved["environment"])  # the weather's own checks, naming the key
    check_coupling(resolved)
    if tow["mode"] == "replay" and not tow["replay_file"]:
        raise ScenarioError('[tow] replay_file: mode = "replay" needs the recorded timeseries.csv')
    if resolved["dt_s"] > resolved["duration_s"]:
        raise ScenarioError(
            f"dt_s ({resolved['dt_s']}) is longer than duration_s ({resolved['duration_s']})"
        )
    every = resolved["output_dt_s"] / resolved["dt_s"]
    if every < 1.0 - 1e-9 or abs(every - round(every)) > 1e-9 * every:
        raise ScenarioError(
            f"output_dt_s ({resolved['output_dt_s']}) must be a whole multiple of dt_s "
            f"({resolved['dt_s']})"
        )
    check_sizes(resolved)
    return resolved


def check_coupling(resolved: dict[str, Any]) -> None:
    """Resolve ``atmosphere = "auto"`` and refuse what a flown aircraft cannot match."""
    env, tow = resolved["environment"], resolved["tow"]
    jsbsim = tow["mode"] == "jsbsim"
    if env["atmosphere"] == "auto":
        env["atmosphere"] = "isa" if jsbsim else "uniform"
    if not jsbsim:
        return
    if env["atmosphere"] != "isa":
        raise ScenarioError(
            f'[environment] atmosphere = "{env["atmosphere"]}" with [tow] mode = "jsbsim": '
            "JSBSim flies in the standard atmosphere, so the cable and body must too; use "
            'atmosphere = "isa" (or "auto"), or tow.mode = "prescribed"'
        )
    if env["wind_m_s"][2] != 0.0:
        raise ScenarioError(
            f'[environment] wind_m_s = {env["wind_m_s"]} with [tow] mode = "jsbsim": '
            "JSBSim's initial condition takes no vertical wind, so the aircraft could not fly "
            "in the air the cable sees; give a horizontal wind (z = 0)"
        )
    if any(row[2] != 0.0 for row in env["wind_profile"]["wind_m_s"]):
        raise ScenarioError(
            "[environment.wind_profile] wind_m_s has a vertical component with [tow] mode = "
            '"jsbsim": JSBSim\'s initial condition takes no vertical wind; give horizontal rows '
            "(z = 0); gusts and turbulence may blow vertically"
        )
    if tow["tow_point"] != "tail" and tow["tow_point_m"]:
        raise ScenarioError(
            f'[tow] tow_point = "{tow["tow_point"]}" and [tow] tow_point_m = '
            f"{tow['tow_point_m']}: give one of them (tow_point_m moves the tail tow point)"
        )
    ratio = resolved["dt_s"] / tow["jsbsim_dt_s"]
    if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0):
        raise ScenarioError(
            f"dt_s = {resolved['dt_s']:g} s is not a whole multiple of [tow] jsbsim_dt_s = "
            f"{tow['jsbsim_dt_s']:g} s ({ratio:.6g} JSBSim steps per cable step): the aircraft "
            "state would be up to a JSBSim step off the cable's time; choose dt_s = n * "
            "jsbsim_dt_s"
        )


def parse_override(text: str) -> tuple[list[str], Any]:
    """``section.key=value`` -> (["section", "key"], value); the value read as TOML.

    A value that is not valid TOML (a bare word) is taken as a string, so
    ``--set body.model=drogue`` works without quotes.
    """
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected section.key=value, e.g. cable.nodes=41")
    path, value_text = text.split("=", 1)
    keys = [k.strip() for k in path.strip().split(".")]
    if not all(keys):
        raise ScenarioError(f"--set {text!r}: the key {path!r} is malformed")
    try:
        value = tomllib.loads(f"value = {value_text.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        value = value_text.strip()
    return keys, value


_INDEXED = re.compile(r"^(\w+)\[(\d+)\]$")


def apply_overrides(raw: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``--set`` overrides to a parsed (not yet validated) scenario."""
    raw = copy.deepcopy(raw)
    for text in overrides:
        keys, value = parse_override(text)
        node = raw
        for key in keys[:-1]:
            indexed = _INDEXED.match(key)
            if indexed:  # an entry of an array of tables: environment.gust[0].start_m
                name, index = indexed.group(1), int(indexed.group(2))
                entries = node.setdefault(name, [])
                if isinstance(entries, dict):
                    entries = node[name] = [entries]
                if not isinstance(entries, list):
                    raise ScenarioError(f"--set {text!r}: {name} is not an array of tables")
                entries.extend({} for _ in range(index + 1 - len(entries)))
                child = entries[index]
            else:
                child = node.setdefault(key, {})
            if not isinstance(child, dict):
                raise ScenarioError(f"--set {text!r}: {key} is not a section")
            node = child
        node[keys[-1]] = value
    return raw


def load(path: str | Path, overrides: list[str] | None = None) -> dict[str, Any]:
    """Read, override and validate a scenario file."""
    path = Path(path)
    if path.is_dir():
        raise ScenarioError(f"{path}: is a folder, not a scenario file (a .toml file)")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{path}: not a text file (a scenario is TOML text)") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if not text.strip():
        raise ScenarioError(
            f"{path}: the file is empty; a scenario needs at least its keys' values "
            "(`towflight keys` lists them)"
        )
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    try:
        scenario = validate(apply_overrides(raw, overrides or []))
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    if not scenario["name"]:
        scenario["name"] = path.stem
    replay = scenario["tow"]["replay_file"]
    if replay and not Path(replay).is_absolute():
        scenario["tow"]["replay_file"] = str((path.parent / replay).resolve())
    return scenario


def load_default(overrides: list[str] | None = None) -> dict[str, Any]:
    """The default scenario (the paper's manoeuvre 1, shipped in the package), overridden and
    validated."""
    path = scenario_file(DEFAULT_SCENARIO)
    try:
        return load(path, overrides)
    except ScenarioError as exc:
        # say "the default scenario" rather than a path inside the installed package
        raise ScenarioError(f"the default scenario: {str(exc).removeprefix(f'{path}: ')}") from None


def schedule(value: Any) -> Schedule:
    """A ``Schedule`` from a validated scenario value."""
    if _is_number(value):
        return Schedule.constant(float(value))
    return Schedule(tuple(value["times_s"]), tuple(value["values"]), value["interp"])
