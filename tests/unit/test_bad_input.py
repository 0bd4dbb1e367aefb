"""Bad input, generated from the scenario schema (towflight/scenario.py declares every key).

Every key gets values of the wrong type, NaN and infinities, and the values its own range check
refuses: each must be refused with a ScenarioError that names the key (the CLI prints it and
exits 2, tests/scenario/test_robustness.py). Extreme values the checks accept must end cleanly:
refused with a ScenarioError, or a run that completes or fails with a reason, never an internal
error. A key added to the schema is covered the day it is added.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.errors import ScenarioError
from towflight.scenario import BODY_MODELS, SECTIONS, TOP_LEVEL, Field
from towflight.simulation import Run

NAN, INF = math.nan, math.inf

WRONG: dict[str, list[Any]] = {
    "number": ["text", True, [1.0], {"a": 1.0}, NAN, INF, -INF, 1e300, -1e300],
    "integer": ["text", True, 1.5, [3], NAN, INF, -INF],
    "string": [1.0, True, [], {"a": 1}],
    "schedule": [
        "text",
        True,
        [1.0],
        NAN,
        INF,
        -INF,
        1e300,
        {"times_s": [0.0], "values": [NAN]},
        {"times_s": [0.0], "values": [INF]},
        {"times_s": [0.0, 1.0], "values": [1.0]},
        {"times_s": [1.0, 0.0], "values": [1.0, 1.0]},
        {"times_s": [], "values": []},
        {"times_s": [0.0], "values": [1.0], "interp": "spline"},
        {"times_s": [0.0], "values": [1.0], "extra": 1},
    ],
    "vector": ["text", 1.0, [1.0, 2.0], [NAN, 0.0, 0.0], [INF, 0.0, 0.0], [1.0, 2.0, 3.0, 4.0]],
    "numbers": ["text", 1.0, [NAN], [INF], ["a"], {"a": 1.0}],
    "vectors": ["text", 1.0, [1.0, 2.0, 3.0], [[1.0, 2.0]], [[NAN, 0.0, 0.0]], [["a", 0, 0]]],
}
#: probes of each range check; the ones a check refuses must be refused by validate
PROBES: dict[str, list[Any]] = {
    "number": [-1e100, -1.0, 0.0, 1e-300, 1e-6, 0.5, 1.5, 2.5, 1e6, 1e100],
    "integer": [-(10**18), -1, 0, 1, 2, 3, 10**6, 10**18],
}


def fields() -> Iterator[tuple[str, tuple[str, ...], str, Field]]:
    """(body model, section path, key, spec) of every key of the schema."""
    for key, spec in TOP_LEVEL.items():
        yield "drogue", (), key, spec
    for section, section_fields in SECTIONS.items():
        for key, spec in section_fields.items():
            yield "drogue", tuple(section.split(".")), key, spec
    for model, model_fields in BODY_MODELS.items():
        for key, spec in model_fields.items():
            yield model, ("body",), key, spec


def scenario_with(model: str, path: tuple[str, ...], key: str, value: Any) -> dict[str, Any]:
    raw: dict[str, Any] = {"body": {"model": model}}
    node = raw
    for part in path:
        node = node.setdefault(part, {})
    node[key] = value
    return raw


def _cases() -> tuple[list, list, list]:
    wrong, refused, legal = [], [], []
    for model, path, key, spec in fields():
        label = ".".join((*path, key))
        for value in WRONG[spec.kind]:
            wrong.append(pytest.param(model, path, key, value, id=f"{label}={value!r}"))
        if spec.kind == "string" and spec.choices:
            wrong.append(pytest.param(model, path, key, "no-such", id=f"{label}=no-such"))
        if spec.kind in ("number", "schedule") and spec.check is None:
            # no range of its own (a model or the run decides): the extremes must end cleanly
            for value in (-1e100, 0.0, 1e100):
                legal.append(pytest.param(model, path, key, value, id=f"{label}={value!r}"))
            continue
        if spec.check is None or spec.kind not in PROBES:
            continue
        accepted = []
        for value in PROBES[spec.kind]:
            if spec.check(value):
                refused.append(pytest.param(model, path, key, value, id=f"{label}={value!r}"))
            else:
                accepted.append(value)
        for value in {accepted[0], accepted[-1]} if accepted else ():
            legal.append(pytest.param(model, path, key, value, id=f"{label}={value!r}"))
    return wrong, refused, legal


WRONG_CASES, REFUSED_CASES, LEGAL_CASES = _cases()


def test_the_generated_cases_cover_every_key():
    keys = {(model, path, key) for model, path, key, _ in fields()}
    wrong = {tuple(case.values[:3]) for case in WRONG_CASES}
    assert keys == wrong
    print(
        f"[measured] bad-input cases generated from the schema: {len(WRONG_CASES)} wrong "
        f"values, {len(REFUSED_CASES)} out of range, {len(LEGAL_CASES)} extreme but legal, "
        f"over {len(keys)} keys"
    )


def _assert_refused_naming(raw: dict[str, Any], key: str) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_io.validate(raw)
    message = str(info.value)
    assert key in message, message
    assert "\n" not in message


@pytest.mark.parametrize(("model", "path", "key", "value"), WRONG_CASES)
def test_a_wrong_value_is_refused_naming_the_key(model, path, key, value):
    _assert_refused_naming(scenario_with(model, path, key, value), key)


@pytest.mark.parametrize(("model", "path", "key", "value"), REFUSED_CASES)
def test_a_value_out_of_range_is_refused_naming_the_key(model, path, key, value):
    _assert_refused_naming(scenario_with(model, path, key, value), key)


@pytest.mark.parametrize(("model", "path", "key", "value"), LEGAL_CASES)
def test_an_extreme_legal_value_ends_cleanly(model, path, key, value):
    """Refused (ScenarioError, naming what is wrong) or simulated for a step, ending
    completed or failed with a reason: never an internal error or an exception."""
    if model == "module":
        raw_keys = scenario_with(model, path, key, value)["body"]
        raw = {"body": raw_keys}
    else:
        raw = scenario_with(model, path, key, value)
    if key not in ("dt_s", "duration_s", "output_dt_s"):
        raw.setdefault("dt_s", 0.1)
        raw["duration_s"] = 2 * raw["dt_s"]
    elif key == "dt_s":
        raw["duration_s"] = 2 * value
    elif key == "output_dt_s":
        raw["dt_s"] = value
        raw["duration_s"] = 2 * value
    else:
        raw["dt_s"] = value / 2
    if key != "nodes":
        raw.setdefault("cable", {})["nodes"] = 5  # a small mesh: the cost is the run's
    try:
        sc = scenario_io.validate(raw)
        sim = assemble.simulation(sc)
    except ScenarioError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    sim.duration = sim.dt  # an extreme run is checked over one step
    outcome = Run(sim).run()
    assert outcome.status in ("completed", "failed")
    assert not outcome.message.startswith("internal error"), outcome.traceback
    if outcome.status == "failed":
        assert outcome.message
