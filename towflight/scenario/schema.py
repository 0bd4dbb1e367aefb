"""The scenario keys: every key with its type, default, allowed range and meaning.

The sections of a scenario file (``TOP_LEVEL``, ``SECTIONS``, the weather tables, the body
models). The keys of a model's parameters are declared from its fields' metadata
(``model_keys``, ``towflight.parameters``): the module's ``[body]`` keys (``ModuleParameters``,
the key its field's name), the cable's ``[cable]`` keys (``CableProperties``, ``CABLE_FIELDS``)
and the drum's and tension loop's ``[winch]`` keys (``DRUM_FIELDS``, ``TENSION_LOOP_FIELDS``);
``build_model`` builds such a model from a section and turns its ``ModelError`` into a message
naming the key.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from typing import Any

from towflight.body.module_parameters import ModuleParameters
from towflight.cable.properties import CableProperties
from towflight.errors import ModelError, ScenarioError
from towflight.parameters import (
    at_least,
    between,
    describe,
    non_negative,
    positive,
)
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

#: the [cable] keys of ``CableProperties``' fields (key: field); the mesh's keys (nodes,
#: grading_ratio) are not the cable's: they stand after the drag coefficients (``SECTIONS``)
CABLE_FIELDS = {
    "length_m": "length",
    "diameter_m": "diameter",
    "mass_per_length_kg_m": "mass_per_length",
    "compliance_1_N": "compliance",
    "drag_coeff_tangential": "drag_coeff_tangential",
    "drag_coeff_normal": "drag_coeff_normal",
    "inertia_form": "inertia_form",
    "axial_damping_N_s": "axial_damping",
}
#: the [winch] keys of ``DrumParameters``' fields (motor and constant_tension; the defaults and
#: their sources: docs/winch.md)
DRUM_FIELDS = {
    "inertia_kg_m2": "inertia",
    "radius_m": "radius",
    "friction_N_m_s": "friction",
    "motor_torque_limit_N_m": "motor_torque_limit",
    "max_acceleration_m_s2": "max_acceleration",
    "max_jerk_m_s3": "max_jerk",
    "max_tension_N": "max_tension",
    "speed_loop_frequency_rad_s": "speed_loop_frequency",
    "speed_loop_damping": "speed_loop_damping",
}
#: the [winch] keys of ``TensionLoop``'s fields (constant_tension)
TENSION_LOOP_FIELDS = {
    "tension_setpoint_N": "tension_setpoint",
    "max_speed_m_s": "max_speed",
    "tension_loop_damper_N_s_m": "design_damper",
    "tension_loop_frequency_rad_s": "frequency",
    "tension_loop_rolloff_rad_s": "rolloff",
    "tension_loop_damping": "damping",
}


def model_keys(
    model: type, names: Mapping[str, str] | None = None, context: str = ""
) -> dict[str, Field]:
    """The scenario keys of a model's parameter dataclass (``towflight.parameters``): one per
    field named in ``names`` (key: field; default every field, the key its name, which
    carries its unit), with the field's default, meaning (after ``context``, the models that
    use it, when given) and range or choices from its metadata."""
    by_name = {item.name: item for item in dataclass_fields(model)}
    keys: dict[str, Field] = {}
    for key, name in (names or {name: name for name in by_name}).items():
        item = by_name[name]
        meta = item.metadata
        doc = f"{context}: {describe(meta)}" if context else describe(meta)
        if meta["choices"]:
            keys[key] = Field("string", item.default, doc, choices=meta["choices"])
        else:
            keys[key] = Field("number", float(item.default), doc, meta["check"])
    return keys


def insert_after(keys: dict[str, Field], anchor: str, more: dict[str, Field]) -> dict[str, Field]:
    """``keys`` with ``more`` after the key ``anchor`` (the order a section is written in)."""
    items = list(keys.items())
    at = [key for key, _ in items].index(anchor) + 1
    return dict([*items[:at], *more.items(), *items[at:]])


def build_model(
    model: type, section: str, values: Mapping[str, Any], names: Mapping[str, str] | None = None
) -> Any:
    """The model ``model`` from a section's validated values: each key in ``names`` (key:
    field; default: the keys named as the model's fields) to its field; a ``ModelError``
    becomes a ``ScenarioError`` naming the key (exit 2)."""
    if names is None:
        names = {item.name: item.name for item in dataclass_fields(model)}
    keys = {name: key for key, name in names.items()}
    try:
        return model(**{name: values[key] for key, name in names.items() if key in values})
    except ModelError as exc:
        key = keys.get(exc.parameter, exc.parameter)
        raise ScenarioError(f"[{section}] {key} {exc.problem}") from None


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
    "cable": insert_after(
        model_keys(CableProperties, CABLE_FIELDS),
        "drag_coeff_normal",
        {
            "nodes": Field(
                "integer", 31, "nodes on the cable at t = 0 (the paper: 31 at 500 m)", at_least(3)
            ),
            "grading_ratio": Field(
                "number",
                1.15,
                "length ratio of adjacent elements, from the body end",
                between(1.0, 2.0),
            ),
        },
    ),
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
        "jsbsim_process": Field(
            "string",
            "same",
            "jsbsim mode: where JSBSim flies: same (in the simulation's process), separate (a "
            "forked process of its own: the same results bit for bit; slower than same on every "
            "measurement of the project's two-core machine, busy or idle)",
            choices=("same", "separate"),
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
        **model_keys(DrumParameters, DRUM_FIELDS, context="motor and constant_tension"),
        **model_keys(TensionLoop, TENSION_LOOP_FIELDS, context="constant_tension"),
    },
    "solver": {
        "method": Field(
            "string",
            "chord",
            "per-step nonlinear solver: chord (the kept Jacobian's LU without rank-one "
            "updates: on the cable's steps as few iterations as Broyden's, each cheaper), "
            "broyden (the paper's) or newton",
            choices=("broyden", "chord", "newton"),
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


BODY_MODELS["module"] = model_keys(ModuleParameters)

#: whole-body checks beyond single keys (they raise ScenarioError naming the key)
BODY_CHECKS: dict[str, Callable[[dict[str, Any]], Any]] = {
    "module": lambda keys: build_model(ModuleParameters, "body", keys),
}
