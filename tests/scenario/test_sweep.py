"""`towflight sweep` end to end: a local Dask cluster of two workers, --resume, and an existing
cluster (`dask scheduler` plus `dask worker` started here on 127.0.0.1).

Tiny cases (11 nodes, 2 simulated seconds) keep the cost to the clusters' start-up and the
workers' first import; one case is deliberately bad (a negative cable length) and must come out
as its own row while the others complete.
"""

from __future__ import annotations

import csv
import json
import os
import socket
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from towflight import cli
from towflight.analysis.sweep import execute
from towflight.analysis.sweep.table import read_table

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "level-turn.toml"


def write_sweep(tmp_path: Path, lengths: str = "[300.0, 500.0, -5.0, 400.0]") -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(
        f'base = "{BASE}"\nkind = "run"\n[set]\nduration_s = 2.0\n"cable.nodes" = 11\n'
        '"tow.turn_rate_rad_s" = 0.06\n'
        f'[parameters]\n"cable.length_m" = {lengths}\n',
        encoding="utf-8",
    )
    return path


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_local_cluster_sweep_failed_case_and_resume(tmp_path, capsys):
    sweep, out = write_sweep(tmp_path), tmp_path / "out"
    code = cli.main(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--quiet"])
    assert code == 1  # one case failed; the sweep itself finished
    rows = read_csv(out / "results.csv")
    assert [r["case"] for r in rows] == ["case-0000", "case-0001", "case-0002", "case-0003"]
    assert [r["status"] for r in rows] == ["completed", "completed", "bad input", "completed"]
    assert "length_m" in rows[2]["message"] and "positive" in rows[2]["message"]
    for row in (rows[0], rows[1], rows[3]):
        assert row["worker"].startswith("tcp://127.0.0.1:")
        assert float(row["wall_time_s"]) > 0
        assert float(row["simulated_time_s"]) == pytest.approx(2.0)
        # the row's peak is the case's own timeseries' peak
        series = read_csv(out / row["case"] / "timeseries.csv")
        peak = max(float(s["tension_aircraft_end_N"]) for s in series)
        assert float(row["tension_aircraft_end_max_N"]) == pytest.approx(peak)
        recorded = tomllib.loads((out / row["case"] / "scenario.toml").read_text())
        assert recorded["cable"]["length_m"] == float(row["cable.length_m"])
        assert recorded["cable"]["nodes"] == 11 and recorded["duration_s"] == 2.0
    # physics, not bookkeeping: more cable (weight and drag) pulls harder at the aircraft
    tensions = {
        float(r["cable.length_m"]): float(r["tension_aircraft_end_max_N"])
        for r in rows
        if r["status"] == "completed"
    }
    assert tensions[300.0] < tensions[400.0] < tensions[500.0]
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["cases"] == 4 and summary["failed"] == 1 and len(summary["workers"]) == 2
    assert {r["worker"] for r in rows} <= set(summary["workers"])
    parquet = read_table(out)
    assert parquet["cable.length_m"] == [300.0, 500.0, -5.0, 400.0]
    assert parquet["status"] == [r["status"] for r in rows]
    case = json.loads((out / "case-0001" / "case.json").read_text())
    assert case["parameters"] == {"cable.length_m": 500.0}

    # without --resume the folder is refused; with it, only the case without a row runs again
    assert cli.main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err
    (out / "case-0003" / "row.json").unlink()
    before = {r["case"]: r for r in rows}
    code = cli.main(
        ["sweep", str(sweep), "--out", str(out), "--workers", "1", "--resume", "--quiet"]
    )
    assert code == 1
    again = read_csv(out / "results.csv")
    for row in again[:3]:
        assert row == before[row["case"]]  # re-read, not recomputed (same wall time, worker)
    assert again[3]["status"] == "completed"
    assert float(again[3]["tension_aircraft_end_max_N"]) == pytest.approx(
        float(before["case-0003"]["tension_aircraft_end_max_N"]), rel=1e-12
    )
    assert json.loads((out / "sweep.json").read_text())["resumed"] == 3

    # a changed sweep file is not resumed into the same folder
    changed = write_sweep(tmp_path, "[300.0, 600.0]")
    assert cli.main(["sweep", str(changed), "--out", str(out), "--resume", "--quiet"]) == 2

    # towflight plot on the sweep folder: a figure per metric
    assert cli.main(["plot", str(out)]) == 0
    assert (out / "figures" / "sweep_tension_aircraft_end_max_N.png").stat().st_size > 0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_worker(address: str, timeout_s: float = 60.0) -> None:
    from distributed import Client

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with Client(address, timeout="5s") as client:
                client.wait_for_workers(1, timeout=max(1.0, deadline - time.monotonic()))
                return
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                raise


def test_sweep_on_an_existing_cluster(tmp_path):
    scheduler_port, worker_port = free_port(), free_port()
    address = f"tcp://127.0.0.1:{scheduler_port}"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    logs = [open(tmp_path / name, "w") for name in ("scheduler.log", "worker.log")]  # noqa: SIM115
    dask = [sys.executable, "-m", "dask"]
    processes = [
        subprocess.Popen(
            [
                *dask,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(scheduler_port),
                "--no-dashboard",
            ],
            env=env,
            stdout=logs[0],
            stderr=subprocess.STDOUT,
        )
    ]
    try:
        processes.append(
            subprocess.Popen(
                [
                    *dask,
                    "worker",
                    address,
                    "--host",
                    "127.0.0.1",
                    "--worker-port",
                    str(worker_port),
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--name",
                    "towflight-test-worker",
                ],
                env=env,
                stdout=logs[1],
                stderr=subprocess.STDOUT,
            )
        )
        wait_for_worker(address)
        out = tmp_path / "out"
        sweep = write_sweep(tmp_path, "[300.0, -5.0]")
        code = cli.main(["sweep", str(sweep), "--out", str(out), "--scheduler", address, "--quiet"])
        assert code == 1
        rows = read_csv(out / "results.csv")
        assert [r["status"] for r in rows] == ["completed", "bad input"]
        assert {r["worker"] for r in rows} == {f"tcp://127.0.0.1:{worker_port}"}
        summary = json.loads((out / "sweep.json").read_text())
        assert summary["scheduler"] == address
        assert summary["workers"] == [f"tcp://127.0.0.1:{worker_port}"]
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in reversed(processes):
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        for log in logs:
            log.close()


def test_unreachable_scheduler_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(execute, "CONNECT_TIMEOUT_S", 1.0)
    address = f"tcp://127.0.0.1:{free_port()}"
    sweep = write_sweep(tmp_path, "[300.0]")
    code = cli.main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--scheduler", address])
    assert code == 2
    assert "cannot connect" in capsys.readouterr().err


def test_steady_sweep_through_the_api(tmp_path):
    """towflight.sweep over the real steady solver on a local cluster of one worker: the
    table is the rows (steady.json's keys), a turn with no steady state is a failed row with
    the solver's reason, and a straight case has no orbit (null radii)."""
    import towflight

    sweep = tmp_path / "steady.toml"
    sweep.write_text(
        f'base = "{BASE}"\nkind = "steady"\n[set]\n"cable.nodes" = 11\n'
        '[parameters]\n"steady.turn_rate_rad_s" = [0.0, 0.3, 1.0]\n',
        encoding="utf-8",
    )
    frame = towflight.sweep(sweep, tmp_path / "out", workers=1)
    assert list(frame["status"]) == ["completed", "completed", "failed"]
    assert "did not converge" in frame["message"][2]
    assert frame.attrs["cases"] == 3 and frame.attrs["failed"] == 1
    for k in (0, 1):
        written = json.loads((tmp_path / "out" / f"case-000{k}" / "steady.json").read_text())
        assert frame["tension_aircraft_end_N"][k] == written["tension_aircraft_end_N"]
        assert frame["turn_rate_rad_s"][k] == frame["steady.turn_rate_rad_s"][k]
    assert frame["aircraft_orbit_radius_m"].isna()[0]
    assert frame["aircraft_orbit_radius_m"][1] == pytest.approx(150.0 / 0.3)
    # turning pulls harder than flying straight (the body's centripetal load)
    assert frame["tension_aircraft_end_N"][1] > frame["tension_aircraft_end_N"][0]
    # the breaking strength drawn on the tension figures (and on those only), refused if silly
    out = tmp_path / "out"
    assert cli.main(["plot", str(out), "--out", str(tmp_path / "plain")]) == 0
    argv = ["plot", str(out), "--out", str(tmp_path / "limit"), "--breaking-strength-N"]
    assert cli.main([*argv, "2000"]) == 0
    for name, differs in (("tension_aircraft_end_N", True), ("body_below_aircraft_m", False)):
        plain, limit = (
            (tmp_path / folder / f"sweep_{name}.png").read_bytes() for folder in ("plain", "limit")
        )
        assert (plain != limit) is differs, name
    assert not (tmp_path / "plain" / "sweep_dt_s.png").exists()  # solver inputs echoed: no figure
    assert cli.main([*argv, "-5"]) == 2
