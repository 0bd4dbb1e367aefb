"""Where a whole `towflight run` process spends its time, start to end.

    python benchmarks/startup.py                  # benchmarks/vs_moordyn.toml, 31 nodes, 3 runs
    python benchmarks/startup.py --repeats 5 --set cable.nodes=81

Each repeat is a fresh process (``python benchmarks/startup.py --child``) that does what
``towflight run CASE --out DIR --quiet`` does, with clocks between the stages: the
interpreter's start (until the child's first line: its CPU time then, and the wall time since
the parent launched it), the imports (``towflight.cli`` and what its ``run`` imports), the
scenario read and the simulation assembled, the equilibrium at t = 0, the first step, the
other steps, the writer's share of the run (timed around its calls, as
benchmarks/writer_share.py does), and the exit. Then, in the same process, the equilibrium
and a first step again on a fresh simulation: what the first ones cost beyond that is numba's
first call of each compiled function (its cache loaded, the dispatchers typed). Printed: the
median of each stage over the repeats, wall and CPU.

The figures include compiling towflight's own sources when no .pyc can be written (the
sandbox sets PYTHONDONTWRITEBYTECODE=1; ``--bytecode`` runs the children with it unset).
"""

from __future__ import annotations

import time

STARTED_WALL, STARTED_CPU = time.time(), time.process_time()

import argparse  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent
CASE = HERE / "vs_moordyn.toml"
STAGES = (
    "interpreter",
    "imports",
    "set-up",
    "run",
    "  equilibrium",
    "  first step",
    "  other steps",
    "  rest of the run",
    "  writing (in the above)",
    "  numba first calls (est.)",
    "exit",
    "whole process",
)


def child(out: Path, overrides: list[str]) -> None:
    marks = {"interpreter": (STARTED_WALL, STARTED_CPU)}
    clock = (time.time, time.process_time)

    def mark(name: str) -> None:
        marks[name] = (clock[0](), clock[1]())

    import towflight.cli  # noqa: F401  (what `towflight run` imports before it parses)
    from towflight import api, assemble  # noqa: F401  (what cli's run imports)
    from towflight.runner import run_scenario
    from towflight.simulation import Run

    sys.path.insert(0, str(HERE))
    from writer_share import WriterClock

    mark("imports")
    sc = api.load_scenario(CASE, overrides)
    sim = assemble.simulation(sc)
    mark("set-up")
    stage_times: dict[str, list[float]] = {}
    original_start, original_step = Run._start, Run._step

    def timed(name, function):
        def wrapper(run, *args):
            wall, cpu = time.perf_counter(), time.process_time()
            try:
                return function(run, *args)
            finally:
                spent = (time.perf_counter() - wall, time.process_time() - cpu)
                stage_times.setdefault(name, []).append(spent)

        return wrapper

    Run._start = timed("equilibrium", original_start)
    Run._step = timed("step", original_step)
    with WriterClock() as writer:
        wall, cpu = time.time(), time.process_time()
        outcome = run_scenario(sim, sc, out, quiet=True)
        run_wall, run_cpu = time.time() - wall, time.process_time() - cpu
    assert outcome.status == "completed", outcome.message
    mark("run")
    # the same stages again, warm: numba's first calls are paid
    Run._start = timed("warm equilibrium", original_start)
    Run._step = timed("warm step", original_step)
    again = Run(assemble.simulation(sc), keep_records=False)
    again.x, again.tow = again._start()
    again.tension_scale, again.speed = 1.0, 1.0
    again._record(again.x, again.tow, again.winch, 0)
    again._new_solver()
    again._step(1)
    mark("warm")
    report = {
        "marks": marks,
        "run": (run_wall, run_cpu),
        "writer": writer.cpu,
        "stages": stage_times,
    }
    print(json.dumps(report))


def one(overrides: list[str], bytecode: bool) -> dict[str, tuple[float, float]]:
    env = dict(os.environ)
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    with tempfile.TemporaryDirectory(prefix="startup-") as tmp:
        command = [sys.executable, __file__, "--child", tmp, *[f"--set={o}" for o in overrides]]
        launched, before = time.time(), os.times()
        done = subprocess.run(command, capture_output=True, text=True, check=True, env=env)
        ended, after = time.time(), os.times()
    report = json.loads(done.stdout.strip().splitlines()[-1])
    child_cpu = (after.children_user + after.children_system) - (
        before.children_user + before.children_system
    )
    marks, stages = report["marks"], report["stages"]

    def between(first: str, second: str) -> tuple[float, float]:
        return (marks[second][0] - marks[first][0], marks[second][1] - marks[first][1])

    def total(entries: list[list[float]]) -> tuple[float, float]:
        return (sum(e[0] for e in entries), sum(e[1] for e in entries))

    equilibrium, first = stages["equilibrium"][0], stages["step"][0]
    other = total(stages["step"][1:])
    warm = between("run", "warm")  # the measurement's own extra: left out of the whole
    run = report["run"]
    in_stages = total([equilibrium, first, other])
    whole = (ended - launched - warm[0], child_cpu - warm[1])
    return {
        "interpreter": (marks["interpreter"][0] - launched, marks["interpreter"][1]),
        "imports": between("interpreter", "imports"),
        "set-up": between("imports", "set-up"),
        "run": tuple(run),
        "  equilibrium": tuple(equilibrium),
        "  first step": tuple(first),
        "  other steps": other,
        "  rest of the run": (run[0] - in_stages[0], run[1] - in_stages[1]),
        "  writing (in the above)": (float("nan"), report["writer"]),
        "  numba first calls (est.)": (
            equilibrium[0]
            + first[0]
            - total([stages["warm equilibrium"][0], stages["warm step"][0]])[0],
            equilibrium[1]
            + first[1]
            - total([stages["warm equilibrium"][0], stages["warm step"][0]])[1],
        ),
        "exit": (ended - marks["warm"][0], child_cpu - marks["warm"][1]),
        "whole process": whole,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--bytecode", action="store_true", help="let the children write .pyc")
    parser.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.overrides)
        return
    print(f"{CASE.name} {' '.join(args.overrides)}, load {os.getloadavg()[0]:.1f}")
    runs = [one(args.overrides, args.bytecode) for _ in range(args.repeats)]
    print(f"{'stage':<26}{'wall s':>9}{'CPU s':>9}")
    for stage in STAGES:
        wall = statistics.median(r[stage][0] for r in runs)
        cpu = statistics.median(r[stage][1] for r in runs)
        print(f"{stage:<26}{wall:>9.3f}{cpu:>9.3f}")
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
