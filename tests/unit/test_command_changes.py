"""The changes of the commanded turn and climb rates the comparison measures after."""

from __future__ import annotations

from pathlib import Path

from towflight import scenario as scenario_io
from towflight.analysis.changes import command_changes

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_changes_of_the_paper_manoeuvres(measured):
    """The breakpoints where the commanded turn or climb rate changes."""
    expected = {
        "paper-1-circle-payout.toml": [10.0, 94.0],
        "paper-2-climbing-circle-payout.toml": [10.0, 94.0],
        "paper-3-climbing-semicircle-retrieval.toml": [10.0, 52.0],
    }
    for name, times in expected.items():
        changes = command_changes(scenario_io.load(SCENARIOS / name))
        measured(f"changes of {name}, s", ", ".join(f"{c.time:g}" for c in changes))
        assert [c.time for c in changes] == times, name
    climbing = command_changes(scenario_io.load(SCENARIOS / "paper-2-climbing-circle-payout.toml"))
    # the turn and the climb start together: one change, ending when the climb ramp does
    assert "turn rate" in climbing[0].description and "climb rate" in climbing[0].description
    assert climbing[0].end == 11.0
