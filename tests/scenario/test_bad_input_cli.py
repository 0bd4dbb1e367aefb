"""Bad input at the command line: exit 2, one clear message, no traceback, before any
computation; extreme but legal scenarios end cleanly (exit 0, or 1 with the reason and the
partial results). The scenario keys themselves are covered from the schema in
tests/unit/test_bad_input.py.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import namedtuple
from pathlib import Path

import pytest

from towflight import limits
from towflight.cli import main
from towflight.results import load_timeseries

ROOT = Path(__file__).resolve().parents[2]
TURN = ROOT / "scenarios" / "level-turn.toml"
Case = namedtuple("Case", "argv message")


def run_main(argv: list[str], capsys) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err


def _bad_files(tmp_path: Path) -> dict[str, Path]:
    files = {
        "empty": tmp_path / "empty.toml",
        "binary": tmp_path / "binary.toml",
        "folder": tmp_path / "folder.toml",
        "columns": tmp_path / "columns.csv",
        "garbage": tmp_path / "garbage.csv",
        "one_row": tmp_path / "one_row.csv",
        "a_file": tmp_path / "a_file",
    }
    files["empty"].write_bytes(b"")
    files["binary"].write_bytes(bytes(range(256)) * 4)
    files["folder"].mkdir()
    files["columns"].write_text("a,b\n1,2\n")
    files["garbage"].write_text("time_s,aircraft_x_m\nzero,one,two\n")
    names = "time_s,aircraft_x_m,aircraft_y_m,aircraft_z_m,aircraft_vx_m_s,aircraft_vy_m_s"
    files["one_row"].write_text(f"{names},aircraft_vz_m_s\n0,0,0,0,150,0,0\n")
    files["a_file"].write_text("not a folder")
    return files


def _cases(tmp_path: Path) -> list[Case]:
    f = _bad_files(tmp_path)
    out = str(tmp_path / "out")
    run = ["run", str(TURN), "--out", out, "--quiet"]
    replay = [*run, "--set", "tow.mode=replay", "--set"]
    return [
        Case(["run", str(f["empty"]), "--out", out], "the file is empty"),
        Case(["run", str(f["binary"]), "--out", out], "not a text file"),
        Case(["run", str(f["folder"]), "--out", out], "is a folder, not a scenario file"),
        Case(["run", str(tmp_path / "none.toml"), "--out", out], "no such scenario file"),
        Case(["run", str(TURN), "--out", str(f["a_file"])], "is a file; a folder is needed"),
        Case(["run", str(TURN), "--out", str(f["a_file"] / "sub")], "has a file"),
        Case([*run, "--rrd", str(f["folder"])], "is a folder; give a file name"),
        Case([*run, "--rrd", str(f["a_file"] / "x.rrd")], "a_file: is a file"),
        Case([*run, "--set", "cable.nodes=100000"], "at most 165 nodes at this ratio"),
        Case([*run, "--set", "duration_s=1e12"], "at most 1e+09 steps"),
        Case([*replay, f"tow.replay_file='{f['columns']}'"], "no column time_s"),
        Case([*replay, f"tow.replay_file='{f['garbage']}'"], "cannot be read"),
        Case([*replay, f"tow.replay_file='{f['binary']}'"], "cannot be read"),
        Case([*replay, f"tow.replay_file='{f['empty']}'"], "cannot be read"),
        Case([*replay, f"tow.replay_file='{f['one_row']}'"], "at least two increasing times"),
        Case([*replay, f"tow.replay_file='{tmp_path / 'none.csv'}'"], "cannot be read"),
        Case(
            [*run, "--set", "tow.mode=jsbsim", "--set", "tow.aircraft=nosuch"], "unknown aircraft"
        ),
        Case([*run, "--set", "cable.nodes"], "expected section.key=value"),
        Case([*run, "--set", "dt_s=nan"], "dt_s: must be a number, not nan"),
        # the prescribed path refuses a speed that is not positive when it is built
        Case([*run, "--set", "tow.speed_m_s=0"], "[tow] speed_m_s must be positive"),
        Case([*run, "--resume"], "holds no run to resume"),
        Case(["plot", str(tmp_path / "none")], "no such folder"),
        Case(["view", str(f["folder"])], "not a results folder"),
        Case(["compare", str(TURN), "--out", str(f["a_file"])], "is a file"),
    ]


def test_bad_input_exits_2_with_one_message_before_computing(tmp_path, capsys):
    cases = _cases(tmp_path)
    for case in cases:
        code, err = run_main(case.argv, capsys)
        assert code == 2, (case.argv, err)
        assert case.message in err, (case.argv, err)
        assert err.count("\n") == 1 and err.startswith("towflight: error: "), err
        assert not (tmp_path / "out").exists(), case.argv  # refused before writing anything
    print(f"[measured] command-line bad-input cases: {len(cases)} (+ 4 argument types)")


@pytest.mark.parametrize(
    "argv",
    [
        ["--speedup", "nan"],
        ["--speedup", "-1"],
        ["--port", "70000"],
        ["--port", "http"],
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(["run", str(TURN), "--out", str(tmp_path / "o"), *argv])
    assert info.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_the_disk_and_memory_limits_are_said(tmp_path, capsys, monkeypatch):
    run = ["run", str(TURN), "--out", str(tmp_path / "o"), "--quiet"]
    monkeypatch.setattr(limits, "available_memory", lambda: 100_000_000)
    code, err = run_main(
        [*run, "--set", "cable.grading_ratio=1.0", "--set", "cable.nodes=5000"], capsys
    )
    assert code == 2 and "at most about 3125 nodes" in err, err
    monkeypatch.undo()
    Usage = namedtuple("Usage", "total used free")
    monkeypatch.setattr(limits.shutil, "disk_usage", lambda _: Usage(1e9, 1e9 - 1e6, 1e6))
    code, err = run_main(run, capsys)
    assert code == 2 and "the disk has 0.0 GB free" in err, err


@pytest.mark.parametrize(
    "argv",
    [
        [str(TURN), "--out", "{tmp}/file"],
        [str(ROOT / "scenarios"), "--out", "{tmp}/o"],
    ],
    ids=["out-is-a-file", "scenario-is-a-folder"],
)
def test_through_the_command_no_traceback(tmp_path, argv):
    (tmp_path / "file").write_text("x")
    argv = [a.format(tmp=tmp_path) for a in argv]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run(
        [sys.executable, "-m", "towflight.cli", "run", *argv, "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and result.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "overrides",
    [
        ["environment.air_density_kg_m3=0"],
        ["body.mass_kg=1e30"],
        ["tow.speed_m_s=3000", "duration_s=1"],
        ["dt_s=10", "duration_s=40"],
        ["tow.climb_rate_m_s=-100", "duration_s=20", "dt_s=0.5"],
    ],
    ids=["zero-density", "huge-mass", "hypersonic", "dt-10s", "dive"],
)
def test_extreme_legal_scenarios_end_cleanly(tmp_path, capsys, overrides):
    out = tmp_path / "o"
    argv = ["run", str(TURN), "--out", str(out), "--quiet"]
    for item in overrides:
        argv += ["--set", item]
    code, err = run_main(argv, capsys)
    summary = json.loads((out / "summary.json").read_text())
    assert "Traceback" not in err
    assert "traceback" not in summary
    if code == 1:
        assert summary["status"] == "failed" and summary["message"] in err
        rows = load_timeseries(out)["time_s"]
        assert rows.size == (summary["steps"] + 1 if summary["steps"] else rows.size)
    else:
        assert code == 0 and summary["status"] == "completed"
