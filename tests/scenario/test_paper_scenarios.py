"""The paper's three manoeuvres as shipped in scenarios/: shortened in CI, full with -m slow."""

from pathlib import Path

import numpy as np
import pytest

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.simulation import simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def run(name, duration=None):
    overrides = [] if duration is None else [f"duration_s={duration}"]
    sc = scenario_io.load(SCENARIOS / f"{name}.toml", overrides)
    outcome = simulate(assemble.simulation(sc))
    assert outcome.status == "completed", outcome.message
    return sc, outcome


def series(outcome, get):
    return np.array([get(r) for r in outcome.records])


def test_manoeuvre_1_shortened_payout_starts_and_tensions_drop():
    sc, outcome = run("paper-1-circle-payout", 25.0)
    t = series(outcome, lambda r: r.time)
    aircraft_end = series(outcome, lambda r: r.tension[-1])
    body_end = series(outcome, lambda r: r.tension[0])
    # the paper: as payout starts, both tensions first decrease (ours by ~10 %)
    before = t < 10.0
    assert aircraft_end[t > 15].min() < 0.95 * aircraft_end[before].min()
    assert body_end[t > 15].min() < 0.95 * body_end[before].min()
    # 500 m + 50 m (10-20 s ramp to 10 m/s) + 50 m (20-25 s): 600 m, one node more (the
    # next comes at 614 m: 1.3 elements past the ideal node at 588 m)
    assert outcome.records[-1].cable_length == pytest.approx(600.0, abs=1e-9)
    assert outcome.records[-1].node_count == 32


def test_manoeuvre_3_shortened_tensions_rise_with_retrieval():
    sc, outcome = run("paper-3-climbing-semicircle-retrieval", 25.0)
    aircraft_end = series(outcome, lambda r: r.tension[-1])
    # the paper: both tensions increase dramatically when the turn and retrieval start
    assert aircraft_end.max() > 1.15 * aircraft_end[0]
    # 75 m (cosine ramp 10-20 s) + 75 m (20-25 s at 15 m/s) reeled in
    assert outcome.records[-1].cable_length == pytest.approx(350.0, abs=1e-9)
    assert outcome.records[-1].node_count < 31


@pytest.mark.slow
def test_manoeuvre_1_full(measured):
    _, outcome = run("paper-1-circle-payout")
    last = outcome.records[-1]
    assert last.cable_length == pytest.approx(1500.0, abs=1e-9)
    assert outcome.records[0].node_count == 31 and last.node_count == 39
    measured(
        "paper 1: final tensions (aircraft, body), N",
        f"{last.tension[-1]:.0f}, {last.tension[0]:.0f}",
    )


@pytest.mark.slow
def test_manoeuvre_2_tensions_close_to_manoeuvre_1(measured):
    _, first = run("paper-1-circle-payout")
    _, second = run("paper-2-climbing-circle-payout")
    for end in (0, -1):
        a = series(first, lambda r, e=end: r.tension[e])
        b = series(second, lambda r, e=end: r.tension[e])
        difference = np.max(np.abs(b / a - 1.0))
        measured(f"paper 2 vs 1: largest tension difference, node {end}", float(difference))
        # the paper: "the effect of the aircraft climbing is minimal" (ours: about 2 %)
        assert difference < 0.05


@pytest.mark.slow
def test_manoeuvre_3_full():
    _, outcome = run("paper-3-climbing-semicircle-retrieval")
    last = outcome.records[-1]
    assert last.cable_length == pytest.approx(200.0, abs=1e-9)
    assert last.node_count == 25


@pytest.mark.integration
def test_coupled_level_turn_scenario_shortened():
    # the shipped example of the jsbsim keys: it trims, flies into the turn and feels the ISA
    sc, outcome = run("coupled-level-turn", 20.0)
    assert sc["environment"]["atmosphere"] == "isa"
    last = outcome.records[-1]
    assert last.aircraft_outputs["aircraft_roll_rad"] > 0.5  # banked right into the turn
    assert last.aircraft_position[1] > 0.0  # turning towards +y
