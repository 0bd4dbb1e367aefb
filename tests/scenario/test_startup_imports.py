"""A prescribed `towflight run` loads only what it uses: not the flight model, the viewers,
the plotting, the sweep's cluster, pandas or scipy's integrators (each is imported where it
is needed, and costs the start of every run otherwise)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

#: imported only by the runs, commands or calls that use them
NOT_ON_THE_PRESCRIBED_PATH = (
    "jsbsim",  # tow.mode = "jsbsim"
    "rerun",  # --rrd
    "viser",  # --live, towflight view
    "matplotlib",  # towflight plot
    "scipy.integrate",  # the steady solutions' references and benchmarks
    "pandas",  # Results.timeseries
    "pyarrow",
    "dask",  # towflight sweep
    "distributed",
    "tqdm",  # the progress bar, not drawn with --quiet
)

PROGRAM = """
import json, sys
from towflight.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def test_a_prescribed_run_imports_none_of_the_optional_packages(tmp_path):
    scenario = REPO / "benchmarks" / "vs_moordyn.toml"
    command = [sys.executable, "-c", PROGRAM, "run", str(scenario), "--out", str(tmp_path),
               "--quiet", "--set", "duration_s=0.3"]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 0
    modules = set(report["modules"])
    assert "towflight.simulation.loop" in modules and "numba" in modules  # the run ran here
    assert (tmp_path / "timeseries.csv").read_text().count("\n") == 5  # header and 4 levels
    loaded = [name for name in NOT_ON_THE_PRESCRIBED_PATH if name in modules]
    assert not loaded, f"a prescribed run imported {loaded}"
