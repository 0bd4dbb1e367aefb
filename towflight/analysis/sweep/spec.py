"""The sweep file: parse it, check it, and list its cases.

A sweep file (TOML) names a base scenario, what each case computes, overrides shared by every
case, and either a grid or a sampled design of parameters::

    base = "level-turn.toml"      # the scenario, relative to the sweep file
    kind = "run"                  # "run" (a transient run) or "steady" (the steady solver)
    [set]                         # overrides for every case (dotted keys or tables)
    duration_s = 60.0
    [parameters]                  # a grid: every combination, the last key varying fastest
    "cable.length_m" = [500.0, 1000.0, 1500.0]
    "tow.turn_rate_rad_s" = [0.02, 0.045, 0.07]

or, instead of ``[parameters]``::

    [sample]
    method = "lhs"                # or "sobol" (n a power of two)
    n = 64
    seed = 1                      # default 0: the same file gives the same cases
    [sample.ranges]
    "cable.length_m" = { min = 500.0, max = 1500.0 }

Every parameter is a scenario key by its dotted name (``towflight keys``), checked here; for
``kind = "steady"`` the solver's own inputs ``steady.turn_rate_rad_s`` and
``steady.climb_rate_m_s`` are parameters too. A value out of range for one case is not an error
of the file: that case fails alone (its row in the results says why).
"""

from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from towflight import scenario as scenario_io
from towflight.errors import ScenarioError

KINDS = ("run", "steady")
METHODS = ("lhs", "sobol")
#: the steady solver's inputs (kind = "steady"): not scenario keys, passed to the solver
STEADY_INPUTS = {"steady.turn_rate_rad_s": 0.0, "steady.climb_rate_m_s": 0.0}
TOP_KEYS = ("base", "kind", "set", "parameters", "sample")
SAMPLE_KEYS = ("method", "n", "seed", "ranges")


@dataclass(frozen=True)
class Case:
    """One case of a sweep: its index (its folder's name) and its parameter values."""

    index: int
    parameters: dict[str, Any]

    @property
    def name(self) -> str:
        return f"case-{self.index:04d}"


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep file and its cases."""

    path: Path
    base: Path  # absolute
    kind: str
    fixed: dict[str, Any]  # the [set] overrides, by dotted key
    design: str  # "grid", "lhs" or "sobol"
    parameters: tuple[str, ...]
    cases: tuple[Case, ...]
    seed: int | None = None
    raw: dict[str, Any] = field(default_factory=dict)

    def overrides(self, case: Case) -> list[str]:
        """The ``--set`` texts of a case (the shared ones first, then the case's own), without
        the steady solver's inputs."""
        values = {**self.fixed, **case.parameters}
        return [
            f"{key}={format_value(value)}"
            for key, value in values.items()
            if key not in STEADY_INPUTS
        ]

    def steady_inputs(self, case: Case) -> dict[str, float]:
        """turn_rate_rad_s and climb_rate_m_s of a steady case (default 0)."""
        values = {**STEADY_INPUTS, **self.fixed, **case.parameters}
        return {key.split(".", 1)[1]: float(values[key]) for key in STEADY_INPUTS}


def format_value(value: Any) -> str:
    """A value as TOML text (what ``--set key=VALUE`` reads back to the same value)."""
    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file; ScenarioError (exit 2) names the key at fault."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such sweep file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot be read as text ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    try:
        return parse_sweep(raw, path)
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None


def parse_sweep(raw: dict[str, Any], path: Path) -> SweepSpec:
    """Check a parsed sweep file (``path`` locates the base scenario) and list its cases."""
    for key in raw:
        if key not in TOP_KEYS:
            raise ScenarioError(f"{key}: unknown key; a sweep file has {', '.join(TOP_KEYS)}")
    if not isinstance(raw.get("base"), str) or not raw["base"]:
        raise ScenarioError('base: the base scenario file is required, e.g. base = "turn.toml"')
    base = (path.parent / raw["base"]).resolve()
    if not base.is_file():
        raise ScenarioError(f"base: {raw['base']!r}: no such scenario file (looked for {base})")
    kind = raw.get("kind", "run")
    if kind not in KINDS:
        raise ScenarioError(f"kind: {kind!r} is not allowed; use one of {', '.join(KINDS)}")
    fixed = _flatten(raw.get("set", {}), "set")
    for key in fixed:
        _check_key(key, kind, "set")
    if ("parameters" in raw) == ("sample" in raw):
        raise ScenarioError(
            "give either [parameters] (a grid of values) or [sample] (method, n, ranges), "
            "exactly one of them"
        )
    if "parameters" in raw:
        names, cases = _grid(raw["parameters"], kind)
        design, seed = "grid", None
    else:
        design, seed, names, cases = _sample(raw["sample"], kind)
    overlap = sorted(set(names) & set(fixed))
    if overlap:
        raise ScenarioError(f"{overlap[0]}: both in [set] and a parameter; keep one")
    spec = SweepSpec(path, base, kind, fixed, design, tuple(names), tuple(cases), seed, raw)
    # the shared overrides on the base scenario must make a valid scenario by themselves
    try:
        scenario_io.load(base, spec.overrides(Case(-1, {})))
    except ScenarioError as exc:
        raise ScenarioError(f"[set] on the base scenario: {exc}") from None
    return spec


def _flatten(table: Any, where: str, prefix: str = "") -> dict[str, Any]:
    """{"cable": {"length_m": 1}} or {"cable.length_m": 1} -> {"cable.length_m": 1}; a
    schedule table (times_s, values) stays a value."""
    if not isinstance(table, dict):
        raise ScenarioError(f"[{where}]: must be a table of keys, not {table!r}")
    flat: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict) and "times_s" not in value and "values" not in value:
            flat.update(_flatten(value, where, f"{dotted}."))
        else:
            flat[dotted] = value
    return flat


def _check_key(dotted: str, kind: str, where: str) -> None:
    """A known scenario key (or a steady input for kind = "steady"), else an error naming it."""
    if dotted in STEADY_INPUTS:
        if kind != "steady":
            raise ScenarioError(f'{where}: {dotted}: only for kind = "steady"')
        return
    parts = dotted.split(".")
    if len(parts) == 1 and parts[0] in scenario_io.TOP_LEVEL:
        return
    if len(parts) == 2:
        section, key = parts
        if section in scenario_io.SECTIONS and key in scenario_io.SECTIONS[section]:
            return
        body_keys = {"model"} | {k for m in scenario_io.BODY_MODELS.values() for k in m}
        if section == "body" and key in body_keys:
            return
    sections = ", ".join([*scenario_io.SECTIONS, "body"])
    raise ScenarioError(
        f"{where}: {dotted!r} is not a scenario key (a top-level key or section.key with "
        f"section one of {sections}; `towflight keys` lists them)"
    )


def _grid(table: Any, kind: str) -> tuple[list[str], list[Case]]:
    """Every combination of the [parameters] lists (the last key varies fastest)."""
    if not isinstance(table, dict) or not table:
        raise ScenarioError("[parameters]: a table of dotted keys, each a list of values")
    names = list(_flatten(table, "parameters"))
    flat = _flatten(table, "parameters")
    for name in names:
        _check_key(name, kind, "parameters")
        values = flat[name]
        if not isinstance(values, list) or not values:
            raise ScenarioError(
                f"[parameters] {name}: must be a non-empty list of values, not {values!r}"
            )
    combos = itertools.product(*(flat[name] for name in names))
    cases = [Case(i, dict(zip(names, combo, strict=True))) for i, combo in enumerate(combos)]
    return names, cases


def _sample(table: Any, kind: str) -> tuple[str, int, list[str], list[Case]]:
    """A Latin hypercube or scrambled Sobol design over [sample.ranges] (scipy.stats.qmc)."""
    from scipy.stats import qmc

    if not isinstance(table, dict):
        raise ScenarioError("[sample]: a table with method, n, seed and ranges")
    for key in table:
        if key not in SAMPLE_KEYS:
            raise ScenarioError(f"sample.{key}: unknown key; [sample] has {', '.join(SAMPLE_KEYS)}")
    method = table.get("method")
    if method not in METHODS:
        raise ScenarioError(f"sample.method: {method!r} is not allowed; use one of lhs, sobol")
    n = table.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ScenarioError(f"sample.n: the number of cases, a positive integer (got {n!r})")
    if method == "sobol" and n & (n - 1):
        below = 1 << (n.bit_length() - 1)
        raise ScenarioError(
            f"sample.n: a Sobol design keeps its balance only for a power of two; got {n}, "
            f"use {below} or {2 * below}"
        )
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f"sample.seed: a non-negative integer (got {seed!r})")
    ranges = table.get("ranges")
    if not isinstance(ranges, dict) or not ranges:
        raise ScenarioError("sample.ranges: a table of dotted keys, each { min = .., max = .. }")
    names: list[str] = []
    lows: list[float] = []
    highs: list[float] = []
    for name, bounds in _flatten_ranges(ranges).items():
        _check_key(name, kind, "sample.ranges")
        if not isinstance(bounds, dict) or set(bounds) != {"min", "max"}:
            raise ScenarioError(f"sample.ranges {name}: must be {{ min = .., max = .. }}")
        low, high = bounds["min"], bounds["max"]
        if not all(_is_number(v) for v in (low, high)) or not low < high:
            raise ScenarioError(
                f"sample.ranges {name}: min and max are finite numbers with min < max "
                f"(got {low!r}, {high!r})"
            )
        names.append(name)
        lows.append(float(low))
        highs.append(float(high))
    if method == "lhs":
        unit = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    else:
        unit = qmc.Sobol(d=len(names), scramble=True, seed=seed).random_base2(int(math.log2(n)))
    points = qmc.scale(unit, lows, highs)
    # an integer key (cable.nodes) takes the nearest integer of its sampled value
    integer = [_field_kind(name) == "integer" for name in names]
    cases = [
        Case(
            i,
            {
                name: round(float(v)) if whole else float(v)
                for name, v, whole in zip(names, point, integer, strict=True)
            },
        )
        for i, point in enumerate(points)
    ]
    return method, seed, names, cases


def _flatten_ranges(ranges: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted keys of [sample.ranges], where a {min, max} table is a leaf."""
    flat: dict[str, Any] = {}
    for key, value in ranges.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict) and not ({"min", "max"} & set(value)):
            flat.update(_flatten_ranges(value, f"{dotted}."))
        else:
            flat[dotted] = value
    return flat


def _field_kind(dotted: str) -> str:
    """The scenario field kind of a dotted key ("number", "integer", ...), "" if not found."""
    parts = dotted.split(".")
    if len(parts) == 1:
        spec = scenario_io.TOP_LEVEL.get(parts[0])
    elif parts[0] == "body":
        specs = [m[parts[1]] for m in scenario_io.BODY_MODELS.values() if parts[1] in m]
        spec = specs[0] if specs else None
    else:
        spec = scenario_io.SECTIONS.get(parts[0], {}).get(parts[1])
    return spec.kind if spec is not None else ""


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
