"""Validating a scenario's raw TOML against the keys of ``schema``: every key filled in, an
unknown key, a wrong type or a value out of range a ``ScenarioError`` naming the key and what is
allowed; the checks across keys (``check_coupling``).
"""

from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Mapping
from typing import Any

from towflight.errors import ScenarioError
from towflight.limits import check_sizes
from towflight.scenario.schema import (
    BODY_CHECKS,
    BODY_MODELS,
    SECTIONS,
    TOP_LEVEL,
    Field,
)
from towflight.schedule import INTERPOLATIONS, Schedule
from towflight.weather import WeatherConfig, WeatherConfigError
from towflight.weather import from_mapping as weather_from_mapping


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
