"""Cost of ``towflight steady`` (issue 14): the whole process and the solve alone.

    python benchmarks/steady_turn.py                  # level turn, 31 nodes, 5 repeats
    python benchmarks/steady_turn.py --repeats 9 --nodes 31 101

Whole process: ``towflight steady scenarios/level-turn.toml --turn-rate-rad-s 0.0748`` in a
fresh interpreter (imports, numba's cached kernels loaded, scenario, solve, files), wall
time, median of the repeats. Solve alone: ``turn_equilibrium`` in this process once the
kernels are loaded (median), and the first call (where numba sets up its typing context and loads the cached kernels). Also the import time
of the command's modules. The machine's load average is printed: under load all of these
grow several times.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "level-turn.toml"
W = 0.0748


def whole_process(nodes: int, out: Path) -> float:
    started = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "towflight.cli",
            "steady",
            str(SCENARIO),
            "--out",
            str(out),
            "--turn-rate-rad-s",
            str(W),
            "--set",
            f"cable.nodes={nodes}",
        ],
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - started


def imports() -> float:
    started = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", "import towflight.cli, towflight.analysis.steady_tow"], check=True
    )
    return time.perf_counter() - started


def solve_alone(nodes: int, repeats: int) -> tuple[float, float]:
    from towflight import scenario
    from towflight.analysis.steady_tow import steady

    sc = scenario.load(SCENARIO, [f"cable.nodes={nodes}"])
    first = steady(sc, W).summary["solve_time_s"]
    warm = [steady(sc, W).summary["solve_time_s"] for _ in range(repeats)]
    return first, statistics.median(warm)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--nodes", type=int, nargs="+", default=[31])
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as work:
        for nodes in args.nodes:
            walls, imps = [], []
            for _ in range(args.repeats):  # alternated
                walls.append(whole_process(nodes, Path(work) / "st"))
                imps.append(imports())
            first, warm = solve_alone(nodes, args.repeats)
            print(
                f"{nodes} nodes: whole process {statistics.median(walls):.3f} s "
                f"(min {min(walls):.3f}), imports alone {statistics.median(imps):.3f} s, "
                f"solve: first call {first:.3f} s (numba sets itself up at the first compiled call: ~3.3 s of 3.9 s in a cProfile), "
                f"then {warm * 1e3:.1f} ms (median of {args.repeats})"
            )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
