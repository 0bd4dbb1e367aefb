"""Scenario files: TOML in, a validated plain dictionary out.

Every key is declared below with its type, default, allowed range and meaning; an unknown key,
a wrong type or a value out of range raises ``ScenarioError`` naming the key and what is
allowed (a typo must not pass silently). The result has every key filled in, so it can be
written back as the resolved scenario of a run. It knows the models' parameters (the keys of
the module, the cable and the winch are their parameter dataclasses' fields, declared from the
fields' metadata by ``model_keys``) and turns a model's own ``ModelError`` into a message
naming the key (``build_model``), but builds no simulation: ``towflight.assemble`` turns a
validated scenario into one.

The package: ``schema`` (the keys), ``validation`` (checking a raw scenario against them), and
here loading a file with its ``--set`` overrides.
"""

from __future__ import annotations

import copy
import re
import tomllib
from pathlib import Path
from typing import Any

from towflight.errors import ScenarioError
from towflight.package_data import DEFAULT_SCENARIO, scenario_file
from towflight.scenario.schema import (
    BODY_CHECKS,
    BODY_MODELS,
    CABLE_FIELDS,
    DRUM_FIELDS,
    SECTIONS,
    TENSION_LOOP_FIELDS,
    TOP_LEVEL,
    WEATHER_SECTIONS,
    Field,
    build_model,
    model_keys,
)
from towflight.scenario.validation import (
    MAX_MAGNITUDE,
    _is_number,
    check_coupling,
    validate,
    weather,
)
from towflight.schedule import Schedule

__all__ = [
    "BODY_CHECKS",
    "BODY_MODELS",
    "CABLE_FIELDS",
    "DRUM_FIELDS",
    "MAX_MAGNITUDE",
    "SECTIONS",
    "TENSION_LOOP_FIELDS",
    "TOP_LEVEL",
    "WEATHER_SECTIONS",
    "Field",
    "ScenarioError",
    "apply_overrides",
    "build_model",
    "check_coupling",
    "load",
    "load_default",
    "model_keys",
    "parse_override",
    "schedule",
    "validate",
    "weather",
]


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
