"""Short real runs for the visualisation tests, in memory and as results directories.

Two fly the level-turn scenario shortened to 6 s, with the turn entered at once and a payout
ramped to 10 m/s, so that they hold a swing and a node insertion (at 523 m): one prescribed
with the point drogue (no optional column; about a second to compute), which feeds every test
of what the viewers draw, and one coupled (JSBSim flies, the 6-DOF module is towed: every
optional column; about 20 s), kept for the tests of what only it has: the body's and the
aircraft's attitude, airspeed and throttle, the module's shape. A third, a 3 s straight tow
with the motor winch (about 2 s), feeds the tests of the winch's series.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from towflight.results import StepRecord

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _real_run(
    overrides: list[str], out: Path, scenario: str = "level-turn.toml"
) -> tuple[list[StepRecord], Path]:
    """A short real run of a scenario (the level turn), in memory and as a results directory."""
    from towflight import assemble
    from towflight import scenario as scenario_io
    from towflight.runner import run_scenario

    sc = scenario_io.load(SCENARIOS / scenario, overrides)
    outcome = run_scenario(assemble.simulation(sc), sc, out, keep_records=True)
    assert outcome.status == "completed", outcome.message
    return outcome.records, out


SHORT_RUN = [
    "duration_s=6.0",
    "tow.turn_rate_rad_s={times_s=[0.5, 1.5], values=[0.0, 0.0748], interp='cosine'}",
    "tow.payout_speed_m_s={times_s=[0.5, 2.5], values=[0.0, 10.0], interp='cosine'}",
]


@pytest.fixture(scope="session")
def coupled_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[StepRecord], Path]:
    """A short coupled run: JSBSim flies, the 6-DOF module is towed (every optional column)."""
    overrides = [*SHORT_RUN, "tow.mode=jsbsim", "body.model=module", "name=coupled module turn"]
    return _real_run(overrides, tmp_path_factory.mktemp("run") / "coupled")


@pytest.fixture(scope="session")
def coupled_records(coupled_run) -> list[StepRecord]:
    """Records of the coupled module run."""
    return coupled_run[0]


@pytest.fixture(scope="session")
def coupled_results_dir(coupled_run) -> Path:
    """The coupled module run as a results directory."""
    return coupled_run[1]


@pytest.fixture(scope="session")
def drogue_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[StepRecord], Path]:
    """A short prescribed-path run with a point drogue (no optional attitude columns)."""
    return _real_run([*SHORT_RUN, "name=drogue turn"], tmp_path_factory.mktemp("run") / "drogue")


@pytest.fixture(scope="session")
def drogue_records(drogue_run) -> list[StepRecord]:
    return drogue_run[0]


@pytest.fixture(scope="session")
def drogue_results_dir(drogue_run) -> Path:
    return drogue_run[1]


#: a motor winch reeling in at once against a 200 N m torque limit (the drum holds 179 N m at
#: rest): the motor reaches its limit for part of the run and not for the rest
WINCH_RUN = [
    "duration_s=3.0",
    "winch.model=motor",
    "winch.motor_torque_limit_N_m=200.0",
    "tow.payout_speed_m_s={times_s=[0.0, 1.0, 1.0], values=[0.0, 0.0, -5.0]}",
    "name=motor winch reel-in",
]


@pytest.fixture(scope="session")
def winch_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[StepRecord], Path]:
    """A short straight drogue tow with the motor winch (the winch's columns; ~2 s)."""
    out = tmp_path_factory.mktemp("run") / "winch"
    return _real_run(WINCH_RUN, out, "winch-step-payout.toml")


@pytest.fixture(scope="session")
def winch_records(winch_run) -> list[StepRecord]:
    return winch_run[0]


@pytest.fixture(scope="session")
def winch_results_dir(winch_run) -> Path:
    return winch_run[1]
