"""The package installs anywhere: a wheel built from the repository, installed into a fresh
virtualenv, runs the paper scenario, a JSBSim run with learjet35 and ``towflight view`` from a
folder that is not the repository (CI's wheel check; issue 12).

The aircraft models and the scenarios ship inside the wheel as package data; nothing here can
reach the repository's ``aircraft/`` or ``scenarios/``: the commands run in an empty temporary
folder with the venv's own towflight (checked), without PYTHONPATH. The venv sees the system's
site-packages for the dependencies (numpy, jsbsim, viser, ...), so nothing is downloaded.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[2]
#: what a source copy leaves out: version control, builds and run outputs
NOT_SOURCE = shutil.ignore_patterns(
    ".git",
    "build",
    "dist",
    "*.egg-info",
    "__pycache__",
    ".pytest_cache",
    ".ruff_cache",
    "runs",
    "out",
)

pytestmark = pytest.mark.integration


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    return env


def _check(args: list[str], cwd: Path, timeout: float = 300.0) -> str:
    done = subprocess.run(
        args, cwd=cwd, env=_clean_env(), capture_output=True, text=True, timeout=timeout
    )
    assert done.returncode == 0, f"{args} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done.stdout + done.stderr


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(the venv's bin folder, an empty working folder) with towflight installed from a wheel."""
    root = tmp_path_factory.mktemp("wheel")
    # build from a clean copy: a stale build/ in the checkout would leak removed files into it
    source = root / "source"
    shutil.copytree(REPOSITORY, source, symlinks=True, ignore=NOT_SOURCE)
    dist = root / "dist"
    _check(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(dist),
            str(source),
        ],
        root,
    )
    (wheel,) = dist.glob("towflight-*.whl")
    venv = root / "venv"
    _check([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], root)
    bin_dir = venv / "bin"
    # --ignore-installed: the venv gets its own copy even where the system has one (editable)
    _check(
        [
            str(bin_dir / "python"),
            "-m",
            "pip",
            "install",
            "-q",
            "--no-deps",
            "--ignore-installed",
            str(wheel),
        ],
        root,
    )
    work = root / "elsewhere"
    work.mkdir()
    return bin_dir, work


def test_the_wheel_holds_the_aircraft_and_the_scenarios(installed) -> None:
    bin_dir, work = installed
    out = _check(
        [
            str(bin_dir / "python"),
            "-c",
            "import towflight, towflight.package_data as d; print(towflight.__file__); "
            "print(d.aircraft_dir() / 'learjet35' / 'learjet35.xml'); print(d.scenario_file())",
        ],
        work,
    )
    module, aircraft, scenario = (Path(line) for line in out.split())
    venv = bin_dir.parent
    for path in (module, aircraft, scenario):
        assert venv in path.parents, path  # the installed copy, not the repository's
        assert path.is_file() and not path.is_symlink()


def test_paper_scenario_runs_from_the_wheel(installed) -> None:
    bin_dir, work = installed
    # the default scenario is the paper's manoeuvre 1, read from the package
    _check(
        [str(bin_dir / "towflight"), "run", "--out", "paper", "--quiet", "--set", "duration_s=1"],
        work,
    )
    rows = (work / "paper" / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + 11  # header and t = 0, 0.1, ..., 1 s
    assert 'name = "paper-1-circle-payout"' in (work / "paper" / "scenario.toml").read_text()


def test_jsbsim_run_with_learjet35_from_the_wheel(installed) -> None:
    bin_dir, work = installed
    _check(
        [
            str(bin_dir / "towflight"),
            "run",
            "--out",
            "flown",
            "--quiet",
            "--set",
            "duration_s=0.5",
            "--set",
            "tow.mode=jsbsim",
            "--set",
            "tow.aircraft=learjet35",
            "--set",
            "body.model=drogue",
        ],
        work,
    )
    header, *rows = (work / "flown" / "timeseries.csv").read_text().splitlines()
    assert "aircraft_airspeed_m_s" in header.split(",") and len(rows) == 6


def test_view_starts_from_the_wheel(installed) -> None:
    bin_dir, work = installed
    if not (work / "paper").is_dir():
        _check(
            [
                str(bin_dir / "towflight"),
                "run",
                "--out",
                "paper",
                "--quiet",
                "--set",
                "duration_s=1",
            ],
            work,
        )
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    viewer = subprocess.Popen(
        [str(bin_dir / "towflight"), "view", "paper", "--port", str(port)],
        cwd=work,
        env=_clean_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60.0
        while True:
            assert viewer.poll() is None, f"towflight view exited: {viewer.stdout.read()}"
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2.0) as response:
                    assert response.status == 200 and "<html" in response.read().decode().lower()
                    break
            except OSError:
                assert time.monotonic() < deadline, "the viewer did not answer within 60 s"
                time.sleep(0.2)
    finally:
        viewer.terminate()
        viewer.wait(timeout=10)
