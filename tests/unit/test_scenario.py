"""Scenario files: defaults, overrides and every kind of mistake, each with its message."""

import pytest

from towflight import scenario as scenario_io
from towflight.errors import ScenarioError

GOOD = """
duration_s = 20.0
dt_s = 0.1
[cable]
nodes = 31
[body]
model = "drogue"
drag_area_m2 = 0.05
[tow]
turn_rate_rad_s = { times_s = [10.0, 10.0], values = [0.0, 0.0748] }
"""


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_are_filled_in_and_name_comes_from_the_file(tmp_path):
    sc = scenario_io.load(write(tmp_path, GOOD, "my-turn.toml"))
    assert sc["name"] == "my-turn"
    assert sc["cable"]["length_m"] == 500.0 and sc["cable"]["grading_ratio"] == 1.15
    assert sc["environment"]["air_density_kg_m3"] == 1.22
    assert sc["tow"]["turn_rate_rad_s"] == {
        "times_s": [10.0, 10.0],
        "values": [0.0, 0.0748],
        "interp": "linear",
    }
    assert sc["tow"]["speed_m_s"] == 150.0


def test_overrides_are_read_as_toml_and_bare_words_as_strings(tmp_path):
    sc = scenario_io.load(
        write(tmp_path, GOOD),
        [
            "cable.nodes=41",
            "dt_s=0.05",
            "body.model=drogue",
            "tow.speed_m_s={times_s=[0, 5], values=[150, 160]}",
        ],
    )
    assert sc["cable"]["nodes"] == 41 and sc["dt_s"] == 0.05 and sc["body"]["model"] == "drogue"
    assert sc["tow"]["speed_m_s"]["values"] == [150.0, 160.0]


@pytest.mark.parametrize(
    "text, overrides, message",
    [
        ("duraton_s = 5.0", [], "duraton_s: unknown key (did you mean 'duration_s'?)"),
        ("[cable]\nlenght_m = 5.0", [], "[cable] lenght_m: unknown key (did you mean 'length_m'?)"),
        ("[cabel]\nlength_m = 5.0", [], "cabel: unknown key (did you mean 'cable'?)"),
        ('[cable]\nlength_m = "long"', [], "[cable] length_m: must be a number"),
        ("[cable]\nlength_m = -5.0", [], "[cable] length_m: must be positive (got -5.0)"),
        ("[cable]\nnodes = 30.5", [], "[cable] nodes: must be an integer"),
        ("[cable]\nnodes = 2", [], "[cable] nodes: must be at least 3"),
        ("[cable]\ngrading_ratio = 0.9", [], "[cable] grading_ratio: must be between 1.0 and 2.0"),
        (
            '[body]\nmodel = "sphere"',
            [],
            "[body] model: 'sphere' is not allowed; use one of drogue",
        ),
        ("[body]\nwingspan_m = 2.0", [], "[body] wingspan_m: unknown key"),
        ('[tow]\nmode = "towed"', [], "[tow] mode: 'towed' is not allowed"),
        ("[tow]\nspeed_m_s = { times_s = [5.0, 1.0], values = [1.0, 2.0] }", [], "non-decreasing"),
        ("[tow]\nspeed_m_s = { times_s = [1.0], values = [1.0, 2.0] }", [], "equal length"),
        (
            "[tow]\nspeed_m_s = { times = [1.0], values = [1.0] }",
            [],
            "speed_m_s.times: unknown key",
        ),
        (
            '[tow]\nspeed_m_s = { times_s = [1.0], values = [1.0], interp = "spline" }',
            [],
            "interp: 'spline' is not allowed",
        ),
        ("[tow]\nspeed_m_s = { values = [1.0] }", [], "needs times_s"),
        ("[environment]\nwind_m_s = [1.0, 2.0]", [], "wind_m_s: must be a list of three numbers"),
        ("duration_s = 1.0\ndt_s = 2.0", [], "dt_s (2.0) is longer than duration_s (1.0)"),
        ("[cable\nnodes = 3", [], "not valid TOML"),
        ("# defaults", ["cable.nodes"], "expected section.key=value"),
        ("# defaults", ["cable..nodes=3"], "is malformed"),
        ("", [], "the file is empty"),
        (
            "# defaults",
            ["solver.method=bisection"],
            "[solver] method: 'bisection' is not allowed; use one of broyden, chord, newton",
        ),
        (
            "[cable]\ncompliance_1_N = true",
            [],
            "[cable] compliance_1_N: must be a number, not True",
        ),
    ],
)
def test_mistakes_are_named_with_what_is_allowed(tmp_path, text, overrides, message):
    with pytest.raises(ScenarioError) as info:
        scenario_io.load(write(tmp_path, text), overrides)
    assert message in str(info.value)
    assert str(tmp_path / "s.toml") in str(info.value)  # the file is named too


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        scenario_io.load(tmp_path / "nope.toml")


def test_unknown_key_lists_the_allowed_ones(tmp_path):
    with pytest.raises(ScenarioError) as info:
        scenario_io.load(write(tmp_path, "[cable]\nnode = 3"))
    assert "allowed keys are: length_m, diameter_m" in str(info.value)


def test_default_is_the_papers_manoeuvre_1_file():
    from pathlib import Path

    repository = Path(__file__).resolve().parents[2]
    shipped = scenario_io.load(repository / "scenarios" / "paper-1-circle-payout.toml")
    assert scenario_io.load_default() == shipped
    assert shipped["tow"]["payout_speed_m_s"]["values"] == [0.0, 10.0, 10.0, 0.0]
    with pytest.raises(ScenarioError, match=r"^the default scenario: \[cable\] nodes: must be"):
        scenario_io.load_default(["cable.nodes=1"])
