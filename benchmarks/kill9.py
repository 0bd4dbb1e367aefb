"""What a ``kill -9`` at a random moment leaves: 20 runs killed, rows kept against rows computed.

One command: ``python benchmarks/kill9.py [--repeats 20]``. Each child runs the level-turn
scenario (150 s) with one extra observer that counts the levels computed in a memory-mapped
file (it survives the kill); once the child has computed its first level, the parent kills it
with SIGKILL at a random moment within the next 80 % of the uninterrupted run's time loop (a
run that completes before the kill is reported and not counted), then reads the folder back.
Printed per kill: levels computed, rows kept, whether the kept timeseries.csv is a
byte prefix of an uninterrupted run's (no torn or wrong row), and whether ``--resume`` then
ends with the uninterrupted run's files; then the mean and smallest fraction kept and the
levels lost. With a flush every second, the rows lost are at most about a second of
computing.
"""

from __future__ import annotations

import argparse
import json
import mmap
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "level-turn.toml"

CHILD = """
import mmap, sys
from towflight import assemble, scenario
from towflight.runner import run_scenario
counter = open(sys.argv[2], "r+b")
shared = mmap.mmap(counter.fileno(), 8)
def count(record, n=[0]):
    n[0] += 1
    shared[:8] = n[0].to_bytes(8, "little")
sc = scenario.load(sys.argv[1])
run_scenario(assemble.simulation(sc), sc, sys.argv[3], [count])
"""


def folder_bytes(out: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name != "summary.json"
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--seed", type=int, default=11)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from towflight.results import load_timeseries

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    rng = random.Random(args.seed)
    fractions, resumed_same = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        reference = Path(tmp) / "reference"
        subprocess.run(
            [
                sys.executable,
                "-m",
                "towflight.cli",
                "run",
                str(SCENARIO),
                "--out",
                str(reference),
                "--quiet",
            ],
            env=env,
            check=True,
        )
        # the time loop's wall time (the kill's clock starts at the child's first level)
        window = 0.8 * json.loads((reference / "summary.json").read_text())["wall_time_s"]
        reference_csv = (reference / "timeseries.csv").read_bytes()
        lost = []
        for k in range(args.repeats):
            out = Path(tmp) / f"killed{k}"
            counter = Path(tmp) / f"counter{k}"
            counter.write_bytes(bytes(8))
            child = subprocess.Popen(
                [sys.executable, "-c", CHILD, str(SCENARIO), str(counter), str(out)],
                env=env,
                cwd=tmp,
            )
            deadline = time.monotonic() + 120.0
            while counter.read_bytes() == bytes(8) and time.monotonic() < deadline:
                time.sleep(0.01)  # the run has started: its first level is computed
            time.sleep(rng.uniform(0.0, window))
            child.send_signal(signal.SIGKILL)
            child.wait()
            with open(counter, "rb") as handle:
                computed = int.from_bytes(
                    mmap.mmap(handle.fileno(), 8, access=mmap.ACCESS_READ)[:8], "little"
                )
            summary = out / "summary.json"
            if summary.exists() and json.loads(summary.read_text())["status"] == "completed":
                print(f"kill {k + 1:2d}: the run completed before the kill (not counted)")
                continue
            csv = out / "timeseries.csv"
            kept = load_timeseries(out)["time_s"].size if csv.exists() else 0
            prefix = (not csv.exists()) or reference_csv.startswith(csv.read_bytes())
            resume = subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "towflight.cli",
                    "run",
                    str(SCENARIO),
                    "--out",
                    str(out),
                    "--quiet",
                    "--resume",
                ],
                env=env,
                capture_output=True,
                text=True,
                check=False,
            )
            same = resume.returncode == 0 and folder_bytes(out) == folder_bytes(reference)
            resumed_same += same
            fraction = kept / computed if computed else 1.0
            fractions.append(fraction)
            lost.append(computed - kept)
            print(
                f"kill {k + 1:2d}: {computed:5d} levels computed, {kept:5d} rows kept "
                f"({100 * fraction:5.1f} %), prefix of the uninterrupted csv: {prefix}, "
                f"resume identical: {same}"
                + ("" if resume.returncode == 0 else f" ({resume.stderr.strip()})")
            )
    print(
        f"rows kept after kill -9: mean {100 * sum(fractions) / len(fractions):.1f} %, "
        f"smallest {100 * min(fractions):.1f} % over {len(fractions)} kills; "
        f"resumed identically: {resumed_same} of {len(fractions)}; levels lost: median "
        f"{sorted(lost)[len(lost) // 2]}, largest {max(lost)}"
    )


if __name__ == "__main__":
    main()
