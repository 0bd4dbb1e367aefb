"""The [cable] and [winch] keys are declared from their models' field metadata
(towflight/parameters.py): every field has its key, a key reaches its field, and the model and
the scenario refuse a bad value with the same words."""

from __future__ import annotations

from dataclasses import fields

import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.cable.properties import CableProperties
from towflight.errors import ModelError, ScenarioError
from towflight.winch.constant_tension import TensionLoop
from towflight.winch.drum import DrumParameters

MODELS = [
    (CableProperties, "cable", scenario_io.CABLE_FIELDS),
    (DrumParameters, "winch", scenario_io.DRUM_FIELDS),
    (TensionLoop, "winch", scenario_io.TENSION_LOOP_FIELDS),
]


@pytest.mark.parametrize(("model", "section", "names"), MODELS)
def test_every_field_has_one_key_with_its_default_and_unit(model, section, names) -> None:
    assert sorted(names.values()) == sorted(item.name for item in fields(model))
    for key, name in names.items():
        spec = scenario_io.SECTIONS[section][key]
        item = next(item for item in fields(model) if item.name == name)
        assert spec.default == item.default, key
        assert item.metadata["description"] in spec.doc, key
        if item.metadata["unit"]:
            assert f", {item.metadata['unit']}" in spec.doc, key


def test_a_key_reaches_its_field() -> None:
    sc = scenario_io.load_default(
        [
            "cable.compliance_1_N=2e-6",
            "cable.axial_damping_N_s=100.0",
            "winch.model=constant_tension",
            "winch.max_jerk_m_s3=3.0",
            "winch.tension_loop_damper_N_s_m=20.0",
        ]
    )
    sim = assemble.simulation(sc)
    assert (sim.cable.compliance, sim.cable.axial_damping) == (2e-6, 100.0)
    assert sim.winch.params.max_jerk == 3.0
    assert sim.winch.loop.design_damper == 20.0


@pytest.mark.parametrize(
    ("model", "field", "value", "key", "problem"),
    [
        (CableProperties, "length", -1.0, "cable.length_m", "must be positive"),
        (CableProperties, "compliance", 0.5, "cable.compliance_1_N", "must be between"),
        (CableProperties, "inertia_form", "x", "cable.inertia_form", "use one of material"),
        (DrumParameters, "friction", -1.0, "winch.friction_N_m_s", "must be zero or positive"),
        (TensionLoop, "frequency", 0.0, "winch.tension_loop_frequency_rad_s", "must be positive"),
    ],
)
def test_the_model_and_the_scenario_refuse_alike(model, field, value, key, problem) -> None:
    with pytest.raises(ModelError, match=problem) as refused:
        model(**{field: value})
    assert refused.value.parameter == field
    with pytest.raises(ScenarioError, match=problem) as caught:
        scenario_io.load_default([f"{key}={value!r}".replace("'", '"')])
    assert key.split(".")[1] in str(caught.value)


def test_a_model_error_names_the_key() -> None:
    """A ModelError raised by the model (past the key's own check) names the key, not the
    field (``build_model``)."""
    with pytest.raises(ScenarioError, match=r"^\[winch\] tension_loop_damper_N_s_m = -1"):
        scenario_io.build_model(
            TensionLoop,
            "winch",
            {"tension_loop_damper_N_s_m": -1.0},
            scenario_io.TENSION_LOOP_FIELDS,
        )
