"""The worked example (issue 14 section 3): the Learjet gunnery tow's wire is 1.3 mm steel as
its comments derive it, and its sweep is the 27-case grid the docs show."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from towflight import scenario as scenario_io
from towflight.analysis.sweep.spec import load_sweep

ROOT = Path(__file__).resolve().parents[2]
STEEL_DENSITY_KG_M3 = 7850.0
STEEL_MODULUS_PA = 207e9
BREAKING_STRENGTH_N = 1200 * 4.4482216  # 1,200 lbf (tug-and-missions.md): "about 5.3 kN"


def test_the_wire_is_1_3_mm_steel():
    sc = scenario_io.load(ROOT / "scenarios" / "learjet-gunnery-tow.toml")
    cable = sc["cable"]
    area = math.pi * cable["diameter_m"] ** 2 / 4.0
    assert cable["diameter_m"] == 0.0013
    assert cable["mass_per_length_kg_m"] == pytest.approx(STEEL_DENSITY_KG_M3 * area, rel=1e-4)
    assert cable["compliance_1_N"] == pytest.approx(1.0 / (STEEL_MODULUS_PA * area), rel=1e-4)
    # the strain at break (1.9 %) is small: the cable model's regime of small strain
    assert BREAKING_STRENGTH_N * cable["compliance_1_N"] < 0.02
    assert sc["body"]["mass_kg"] == pytest.approx(170 * 0.45359237, abs=0.2)
    assert sc["tow"]["mode"] == "jsbsim" and sc["tow"]["tow_point"] == "right_pod"


def test_the_sweep_spans_the_mission():
    spec = load_sweep(ROOT / "sweeps" / "learjet-gunnery.toml")
    assert spec.kind == "steady" and len(spec.cases) == 27
    lengths = {case.parameters["cable.length_m"] for case in spec.cases}
    speeds = {case.parameters["tow.speed_m_s"] for case in spec.cases}
    assert min(lengths) == 4000.0 and max(lengths) == 6600.0 and max(speeds) == 180.0
    runs = load_sweep(ROOT / "sweeps" / "learjet-gunnery-runs.toml")
    assert runs.kind == "run" and 'tow.mode="prescribed"' in runs.overrides(runs.cases[0])
