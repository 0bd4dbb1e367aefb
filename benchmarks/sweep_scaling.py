"""What Dask buys a sweep: 27 runs of the level turn one after another, on the local cluster,
and on an existing cluster of two workers.

    python benchmarks/sweep_scaling.py [--duration 60] [--repeats 1] [--keep DIR]

The cases are sweeps/level-turn-grid.toml (cable length x turn rate x drag area, 3 x 3 x 3,
scenarios/level-turn.toml) shortened to ``--duration`` simulated seconds. Variants:

- sequential: the 27 cases one after another in this process, through the same function the
  workers call (execute.run_case: scenario.load, assemble, runner.run_scenario, metrics);
- local cluster: ``towflight sweep`` defaults (one single-threaded worker process per core);
- two workers: ``dask scheduler`` and two ``dask worker`` processes started here on
  127.0.0.1, the sweep given ``--scheduler`` (the path that goes past one machine).

The cluster variants include their start-up (workers importing towflight and loading the
numba cache), as a user sees it. The variants alternate over ``--repeats`` rounds and the
medians are printed; on a shared machine the figures move with the load (printed too).
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from towflight.analysis.sweep import execute  # noqa: E402
from towflight.analysis.sweep.spec import load_sweep  # noqa: E402

SWEEP = ROOT / "sweeps" / "level-turn-grid.toml"


def sweep_file(folder: Path, duration: float) -> Path:
    text = SWEEP.read_text(encoding="utf-8")
    text = text.replace('base = "../scenarios/', f'base = "{ROOT}/scenarios/')
    text = text.replace("duration_s = 60.0", f"duration_s = {duration!r}")
    path = folder / "sweep.toml"
    path.write_text(text, encoding="utf-8")
    return path


def sequential(spec, out: Path) -> float:
    started = time.perf_counter()
    out.mkdir(parents=True)
    for case in spec.cases:
        _function, *arguments = execute._task(spec, out, case)
        row = execute.run_case(*arguments)
        if row["status"] != "completed":
            print(f"  {row['case']}: {row['status']}: {row['message']}")
    return time.perf_counter() - started


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def on_cluster(spec, out: Path, workers: int | None = None, remote: bool = False) -> float:
    processes: list[subprocess.Popen] = []
    started = time.perf_counter()
    address = None
    try:
        if remote:
            port = free_port()
            address = f"tcp://127.0.0.1:{port}"
            env = {**os.environ, "PYTHONPATH": str(ROOT)}
            dask = [sys.executable, "-m", "dask"]
            quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
            processes.append(
                subprocess.Popen(
                    [
                        *dask,
                        "scheduler",
                        "--host",
                        "127.0.0.1",
                        "--port",
                        str(port),
                        "--no-dashboard",
                    ],
                    **quiet,
                )
            )
            for _ in range(2):
                processes.append(
                    subprocess.Popen(
                        [
                            *dask,
                            "worker",
                            address,
                            "--host",
                            "127.0.0.1",
                            "--nthreads",
                            "1",
                            "--no-dashboard",
                        ],
                        **quiet,
                    )
                )
            from distributed import Client

            with Client(address, timeout="60s") as client:
                client.wait_for_workers(2, timeout=120)
        outcome = execute.run_sweep(spec, out, scheduler=address, workers=workers, quiet=True)
        failed = [r for r in outcome.rows if r["status"] != "completed"]
        for row in failed:
            print(f"  {row['case']}: {row['status']}: {row['message']}")
        return time.perf_counter() - started
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in reversed(processes):
            process.wait(timeout=30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="simulated seconds per case")
    parser.add_argument("--repeats", type=int, default=1, help="alternating rounds (medians)")
    parser.add_argument("--keep", type=Path, help="keep the sweep folders here")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="sweep-scaling-")) if args.keep is None else args.keep
    work.mkdir(parents=True, exist_ok=True)
    spec = load_sweep(sweep_file(work, args.duration))
    cores = os.cpu_count() or 1
    variants = {
        "sequential (one process)": lambda out: sequential(spec, out),
        f"local cluster ({cores} workers)": lambda out: on_cluster(spec, out),
        "two workers (dask scheduler + 2 dask worker)": lambda out: on_cluster(
            spec, out, remote=True
        ),
    }
    times: dict[str, list[float]] = {name: [] for name in variants}
    loads = []
    for round_ in range(args.repeats):
        for k, (name, run) in enumerate(variants.items()):
            out = work / f"round{round_}-variant{k}"
            shutil.rmtree(out, ignore_errors=True)
            loads.append(os.getloadavg()[0])
            times[name].append(run(out))
            print(
                f"round {round_ + 1}: {name}: {times[name][-1]:.1f} s (load {loads[-1]:.1f})",
                flush=True,
            )
    print()
    print(
        f"{len(spec.cases)} cases of {args.duration:g} s simulated ({SWEEP.name}), {cores} cores, "
        f"load average {min(loads):.1f}-{max(loads):.1f} during the runs; median of {args.repeats}"
    )
    reference = statistics.median(times["sequential (one process)"])
    for name, values in times.items():
        median = statistics.median(values)
        print(f"  {name:<46} {median:7.1f} s   speed-up {reference / median:4.2f}x")
    if args.keep is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
