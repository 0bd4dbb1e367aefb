"""The sweep file (towflight/analysis/sweep/spec.py), the run metrics of its rows and its
steady cases (the real solver, 11 nodes): no cluster, no transient run."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from towflight import cli
from towflight import scenario as scenario_io
from towflight.analysis.metrics import run_summary
from towflight.analysis.sweep import execute
from towflight.analysis.sweep.spec import load_sweep
from towflight.errors import ScenarioError, TowflightError

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def sweep_file(tmp_path: Path, body: str, base: str | None = None) -> Path:
    base = base if base is not None else str(SCENARIOS / "level-turn.toml")
    path = tmp_path / "sweep.toml"
    path.write_text(f'base = "{base}"\n{body}', encoding="utf-8")
    return path


def test_grid_is_every_combination_last_key_fastest(tmp_path):
    spec = load_sweep(
        sweep_file(
            tmp_path,
            '[set]\nduration_s = 5.0\n[parameters]\n"cable.length_m" = [400.0, 600.0]\n'
            '"tow.turn_rate_rad_s" = [0.02, 0.04, 0.06]\n',
        )
    )
    assert spec.design == "grid" and spec.parameters == ("cable.length_m", "tow.turn_rate_rad_s")
    got = [
        (c.parameters["cable.length_m"], c.parameters["tow.turn_rate_rad_s"]) for c in spec.cases
    ]
    assert got == [(a, b) for a in (400.0, 600.0) for b in (0.02, 0.04, 0.06)]
    assert [c.index for c in spec.cases] == list(range(6))
    assert spec.cases[4].name == "case-0004"
    # the overrides reproduce the values through the scenario loader
    sc = scenario_io.load(spec.base, spec.overrides(spec.cases[4]))
    assert sc["cable"]["length_m"] == 600.0 and sc["tow"]["turn_rate_rad_s"] == 0.04
    assert sc["duration_s"] == 5.0


def test_set_accepts_tables_and_strings(tmp_path):
    spec = load_sweep(
        sweep_file(
            tmp_path,
            '[set]\nname = "swept turn"\n[set.cable]\nnodes = 11\n'
            '[parameters]\n"body.drag_area_m2" = [0.04]\n',
        )
    )
    sc = scenario_io.load(spec.base, spec.overrides(spec.cases[0]))
    assert sc["name"] == "swept turn" and sc["cable"]["nodes"] == 11


def lhs_spec(tmp_path, seed: int, n: int = 10, method: str = "lhs"):
    return load_sweep(
        sweep_file(
            tmp_path,
            f'[sample]\nmethod = "{method}"\nn = {n}\nseed = {seed}\n[sample.ranges]\n'
            '"cable.length_m" = { min = 300.0, max = 800.0 }\n'
            '"cable.nodes" = { min = 11, max = 41 }\n',
        )
    )


def test_latin_hypercube_fills_each_stratum_once(tmp_path):
    spec = lhs_spec(tmp_path, seed=3)
    lengths = np.array([c.parameters["cable.length_m"] for c in spec.cases])
    assert len(spec.cases) == 10 and spec.design == "lhs"
    # one sample in each tenth of the range: the Latin hypercube property
    strata = np.floor((lengths - 300.0) / 50.0).astype(int)
    assert sorted(strata) == list(range(10))
    nodes = [c.parameters["cable.nodes"] for c in spec.cases]
    assert all(isinstance(k, int) and 11 <= k <= 41 for k in nodes)
    # reproducible with its seed, different with another
    again = lhs_spec(tmp_path, seed=3)
    assert [c.parameters for c in again.cases] == [c.parameters for c in spec.cases]
    other = lhs_spec(tmp_path, seed=4)
    assert [c.parameters for c in other.cases] != [c.parameters for c in spec.cases]


def test_sobol_design_in_range_and_balanced(tmp_path):
    spec = lhs_spec(tmp_path, seed=1, n=16, method="sobol")
    lengths = np.array([c.parameters["cable.length_m"] for c in spec.cases])
    assert spec.design == "sobol" and len(lengths) == 16
    assert lengths.min() >= 300.0 and lengths.max() <= 800.0
    # a scrambled Sobol net of 2^4 points: each half (and quarter) of a range holds its share
    for bins in (2, 4):
        counts = np.bincount(
            np.floor((lengths - 300.0) / (500.0 / bins)).astype(int), minlength=bins
        )
        assert list(counts) == [16 // bins] * bins


@pytest.mark.parametrize(
    ("body", "named"),
    [
        ('knd = "run"\n[parameters]\n"cable.length_m" = [1.0]\n', "knd"),
        ('kind = "transient"\n[parameters]\n"cable.length_m" = [1.0]\n', "kind"),
        ('[parameters]\n"cable.lenght_m" = [1.0]\n', "cable.lenght_m"),
        ('[parameters]\n"winch.length_m" = [1.0]\n', "winch.length_m"),
        ('[parameters]\n"cable.length_m" = 500.0\n', "cable.length_m"),
        ('[parameters]\n"cable.length_m" = []\n', "cable.length_m"),
        ("[set]\nduration_s = 5.0\n", "exactly one"),
        ('[parameters]\n"dt_s" = [0.1]\n[sample]\nmethod = "lhs"\n', "exactly one"),
        (
            '[sample]\nmethod = "halton"\nn = 4\n[sample.ranges]\ndt_s = {min=0.05, max=0.1}\n',  # noqa: E501
            "method",
        ),
        (
            '[sample]\nmethod = "sobol"\nn = 10\n[sample.ranges]\ndt_s = {min=0.05, max=0.1}\n',  # noqa: E501
            "sample.n",
        ),
        (
            '[sample]\nmethod = "lhs"\nn = 0\n[sample.ranges]\ndt_s = {min=0.05, max=0.1}\n',  # noqa: E501
            "sample.n",
        ),
        ('[sample]\nmethod = "lhs"\nn = 4\n[sample.ranges]\ndt_s = {min=0.2, max=0.1}\n', "dt_s"),
        (
            '[sample]\nmethod = "lhs"\nn = 4\nsed = 1\n[sample.ranges]\ndt_s = {min=0.05, max=0.1}\n',  # noqa: E501
            "sample.sed",
        ),
        ('[set]\n"cable.length_m" = -3.0\n[parameters]\ndt_s = [0.1]\n', "length_m"),
        ("[set]\ndt_s = 0.1\n[parameters]\ndt_s = [0.1]\n", "dt_s"),
        ('[parameters]\n"steady.turn_rate_rad_s" = [0.05]\n', "steady.turn_rate_rad_s"),
    ],
)
def test_bad_sweep_files_name_the_key(tmp_path, body, named):
    with pytest.raises(ScenarioError, match=None) as info:
        load_sweep(sweep_file(tmp_path, body))
    assert named in str(info.value)


def test_missing_base_names_base(tmp_path):
    with pytest.raises(ScenarioError, match="base"):
        load_sweep(sweep_file(tmp_path, "[parameters]\ndt_s = [0.1]\n", base="nowhere.toml"))


def test_steady_inputs_are_parameters_of_a_steady_sweep(tmp_path):
    spec = load_sweep(
        sweep_file(
            tmp_path,
            'kind = "steady"\n[parameters]\n"steady.turn_rate_rad_s" = [0.0, 0.05]\n'
            '"cable.length_m" = [500.0]\n',
        )
    )
    case = spec.cases[1]
    assert spec.steady_inputs(case) == {"turn_rate_rad_s": 0.05, "climb_rate_m_s": 0.0}
    assert spec.overrides(case) == ["cable.length_m=500.0"]


def test_cli_bad_sweep_file_exits_2_naming_the_key(tmp_path, capsys):
    path = sweep_file(tmp_path, '[parameters]\n"cable.lenght_m" = [1.0]\n')
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "cable.lenght_m" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def circle_timeseries(aircraft_radius: float, body_radius: float, depth: float) -> dict:
    """The aircraft and the body on circles about (100, -50) at the same angular rate, the
    body lagging 0.3 rad; tension a known ripple."""
    time = np.linspace(0.0, 80.0, 801)
    angle = 0.06 * time
    centre = np.array([100.0, -50.0])
    return {
        "time_s": time,
        "tension_aircraft_end_N": 1500.0 + 100.0 * np.sin(time),
        "tension_body_end_N": 800.0 + 10.0 * np.cos(time),
        "aircraft_x_m": centre[0] + aircraft_radius * np.cos(angle),
        "aircraft_y_m": centre[1] + aircraft_radius * np.sin(angle),
        "aircraft_z_m": np.full_like(time, -1000.0),
        "body_x_m": centre[0] + body_radius * np.cos(angle - 0.3),
        "body_y_m": centre[1] + body_radius * np.sin(angle - 0.3),
        "body_z_m": np.full_like(time, -1000.0 + depth),
    }


def test_run_summary_of_an_orbit_about_an_offset_centre():
    """The sweep row's names (the issue's columns); the body's radius about the aircraft's
    fitted centre, its lag on the orbit, over the last quarter (60-80 s)."""
    row = run_summary(circle_timeseries(2000.0, 1700.0, 120.0)).as_dict()
    assert row["aircraft_orbit_radius_m"] == pytest.approx(2000.0, rel=1e-9)
    assert row["body_orbit_radius_m"] == pytest.approx(1700.0, rel=1e-9)
    assert row["body_inside_m"] == pytest.approx(300.0, rel=1e-6)
    assert row["body_lag_angle_rad"] == pytest.approx(0.3, rel=1e-9)
    assert row["body_lag_distance_m"] == pytest.approx(0.3 * 1700.0, rel=1e-9)
    assert row["body_below_aircraft_m"] == pytest.approx(120.0)
    assert row["tension_aircraft_end_max_N"] == pytest.approx(1600.0, abs=0.1)
    assert row["tension_aircraft_end_min_N"] == pytest.approx(1400.0, abs=0.1)
    assert row["tension_body_end_max_N"] == pytest.approx(810.0, abs=0.01)
    assert row["simulated_time_s"] - row["tail_start_s"] == pytest.approx(20.0)


def test_run_summary_of_a_left_turn_and_of_straight_flight():
    """Mirrored (y -> -y: a left turn about (100, 50)) the body still lags +0.3 rad; straight,
    the aircraft's tail does not turn: no orbit, but the depth is measured."""
    data = circle_timeseries(2000.0, 1700.0, 120.0)
    for point in ("aircraft", "body"):
        data[f"{point}_y_m"] = -data[f"{point}_y_m"]
    left = run_summary(data)
    assert left.body_lag_angle == pytest.approx(0.3, rel=1e-9)
    assert left.body_orbit_radius == pytest.approx(1700.0, rel=1e-9)
    data = circle_timeseries(2000.0, 1700.0, 50.0)
    data["aircraft_x_m"] = 150.0 * data["time_s"]
    data["aircraft_y_m"] = np.zeros_like(data["time_s"])
    straight = run_summary(data)
    assert math.isnan(straight.aircraft_orbit_radius) and math.isnan(straight.body_inside)
    assert math.isnan(straight.body_lag_angle)
    assert straight.body_below_aircraft == pytest.approx(50.0)


def steady_case(tmp_path: Path, rate: float = 0.3) -> tuple[list, Path]:
    spec = load_sweep(
        sweep_file(
            tmp_path,
            f'kind = "steady"\n[set]\n"cable.nodes" = 11\n[parameters]\n'
            f'"steady.turn_rate_rad_s" = [{rate}]\n"cable.length_m" = [400.0]\n',
        )
    )
    _function, *arguments = execute._task(spec, tmp_path / "out", spec.cases[0])
    return arguments, tmp_path / "out" / "case-0000"


def test_steady_case_runs_the_real_solver(tmp_path):
    """The row is steady.json's numbers (the case's own file), the parameters applied; the
    same tow solved directly gives the same state."""
    from towflight.analysis.steady_tow import steady

    arguments, case_dir = steady_case(tmp_path)
    row = execute.run_case(*arguments)
    assert row["status"] == "completed", row["message"]
    written = json.loads((case_dir / "steady.json").read_text())
    assert (case_dir / "steady_cable.csv").is_file()
    numbers = {k for k, v in written.items() if not isinstance(v, list | str)} - {"wall_time_s"}
    assert numbers <= set(row) and all(row[k] == written[k] for k in numbers)
    assert row["turn_rate_rad_s"] == 0.3 and row["steady.turn_rate_rad_s"] == 0.3
    direct = steady(
        scenario_io.load(SCENARIOS / "level-turn.toml", ["cable.nodes=11", "cable.length_m=400"]),
        0.3,
    ).summary
    assert row["tension_aircraft_end_N"] == pytest.approx(direct["tension_aircraft_end_N"])
    # V / W is the aircraft's radius; the body hangs below and trails it
    assert row["aircraft_orbit_radius_m"] == pytest.approx(150.0 / 0.3)
    inside = row["aircraft_orbit_radius_m"] - row["body_orbit_radius_m"]
    assert row["body_inside_m"] == pytest.approx(inside, rel=1e-12)
    assert row["body_below_aircraft_m"] > 0 and row["body_lag_angle_rad"] > 0
    assert json.loads((case_dir / "row.json").read_text()) == row


def test_steady_case_without_a_steady_state_is_a_failed_row(tmp_path):
    """At W = 1 rad/s (a 150 m circle for 400 m of cable) the continuation stalls: a failed
    row carrying the solver's reason, and no steady.json."""
    arguments, case_dir = steady_case(tmp_path, rate=1.0)
    row = execute.run_case(*arguments)
    assert row["status"] == "failed"
    assert "did not converge" in row["message"] and "stalled at W" in row["message"]
    assert not (case_dir / "steady.json").exists()
    assert json.loads((case_dir / "row.json").read_text()) == row


def test_missing_dask_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(TowflightError, match=r"towflight\[sweep\]"), execute._client(None, 1):
        pass


def test_cli_workers_with_scheduler_is_refused(tmp_path, capsys):
    path = sweep_file(tmp_path, '[parameters]\n"cable.length_m" = [400.0]\n')
    argv = ["sweep", str(path), "--out", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:1"]
    assert cli.main([*argv, "--workers", "2"]) == 2
    assert "--workers" in capsys.readouterr().err
