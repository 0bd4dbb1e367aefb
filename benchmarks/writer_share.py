"""What writing the results costs: a run into a results folder against the same run in memory.

    python benchmarks/writer_share.py                       # 31 nodes, 3 repeats
    python benchmarks/writer_share.py --nodes 31 81 --repeats 3
    python benchmarks/writer_share.py --nodes 1000 --duration 10
    python benchmarks/writer_share.py --profile             # cProfile of one run to a folder
    python benchmarks/writer_share.py --replay              # the writer alone, on real levels

The case is benchmarks/vs_moordyn.toml (150 s, a turn entered over 5 s, dt = 0.1 s: 1501
output levels) at the given node count. Per node count, alternately: ``Run(...).run()`` with no
observer and no records kept (what ``simulate()`` computes, a ``StepRecord`` made at every
level but nothing written) and ``runner.run_scenario`` into a fresh folder (the results
writer, its flushes once a wall-clock second and at every full chunk, and the checkpoints);
the median wall and CPU (``time.process_time``) of each over the repeats, their difference,
and the CPU time spent in the writer's code during the folder runs (timed around its calls:
``WriterClock``) against the run's CPU. Under load the differences of whole runs are noisy
(two 2.5 s runs differ by 0.1-0.3 s of CPU at load 4); the timed writer is the steadier
figure.

``--profile``: one run to a folder under cProfile; the cumulative time of the writer's parts
against ``Run.run``'s. ``--replay``: the levels of one run recorded in memory, then fed to a
``ResultsWriter`` alone with a given number of flushes (CPU, median of the repeats): the
writer's cost without the loop's noise.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import platform
import pstats
import statistics
import tempfile
import time
from pathlib import Path

from towflight import assemble, scenario
from towflight.results.writer import ResultsWriter, chunk_levels_for
from towflight.runner import run_scenario
from towflight.simulation import Run

CASE = Path(__file__).resolve().parent / "vs_moordyn.toml"


def load(nodes: int, duration: float | None, ratio_map: bool = False) -> dict:
    overrides = [f"cable.nodes={nodes}"]
    if ratio_map:  # the paper's mesh map at any node count (benchmarks/vs_moordyn.py's)
        overrides.append(f"cable.grading_ratio={1.15 ** (30.0 / (nodes - 1))!r}")
    if duration is not None:
        overrides.append(f"duration_s={duration!r}")
    return scenario.load(CASE, overrides)


def in_memory(sc: dict) -> tuple[float, float]:
    """(wall, CPU) s of the run with nothing written (the equilibrium start included)."""
    sim = assemble.simulation(sc)
    wall, cpu = time.perf_counter(), time.process_time()
    outcome = Run(sim, keep_records=False).run()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert outcome.status == "completed", outcome.message
    return wall, cpu


class WriterClock:
    """CPU time spent in the writer's code during a run to a folder: the observer call at
    every level, the flush-and-checkpoint hook, the start and the finish, and the loop's
    state when the loop copies it for the hook outside the hook (round 3's loop did, at
    every level). Two ``process_time`` calls per timed call: about 1 us a level."""

    def __init__(self) -> None:
        self.cpu = 0.0
        self.inside = False
        self.saved: list[tuple[type, str, object]] = []

    def timed(self, function):
        clock = self

        def wrapper(*args, **kwargs):
            if clock.inside:
                return function(*args, **kwargs)
            clock.inside = True
            started = time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                clock.cpu += time.process_time() - started
                clock.inside = False

        return wrapper

    def __enter__(self) -> WriterClock:
        clock = self
        for owner, name in (
            (ResultsWriter, "__call__"),
            (ResultsWriter, "finish"),
            (ResultsWriter, "start_fresh"),
            (Run, "loop_state"),
        ):
            original = getattr(owner, name)
            self.saved.append((owner, name, original))
            setattr(owner, name, self.timed(original))
        original_init = Run.__init__

        def init(run, *args, on_output=None, **kwargs):
            if on_output is not None:
                on_output = clock.timed(on_output)
            original_init(run, *args, on_output=on_output, **kwargs)

        self.saved.append((Run, "__init__", original_init))
        Run.__init__ = init
        return self

    def __exit__(self, *_exc) -> None:
        for owner, name, original in reversed(self.saved):
            setattr(owner, name, original)


def to_folder(sc: dict, folder: Path) -> tuple[float, float, float]:
    """(wall, CPU, the writer's CPU) s of the same run streamed into ``folder`` (writer,
    flushes, checkpoints)."""
    sim = assemble.simulation(sc)
    with WriterClock() as clock:
        wall, cpu = time.perf_counter(), time.process_time()
        outcome = run_scenario(sim, sc, folder, quiet=True)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert outcome.status == "completed", outcome.message
    return wall, cpu, clock.cpu


def share(sc: dict, repeats: int) -> None:
    memory, folder = [], []
    with tempfile.TemporaryDirectory(prefix="writer-share-") as tmp:
        in_memory(sc)  # warm: numba's caches loaded, the first call's costs paid
        for k in range(repeats):
            memory.append(in_memory(sc))
            folder.append(to_folder(sc, Path(tmp) / f"run{k}"))
    mw, mc = (statistics.median(v) for v in zip(*memory, strict=True))
    fw, fc, writer = (statistics.median(v) for v in zip(*folder, strict=True))
    nodes = sc["cable"]["nodes"]
    print(
        f"{nodes:>6} | {mw:8.3f} {mc:8.3f} | {fw:8.3f} {fc:8.3f} | "
        f"{fw - mw:7.3f} {fc - mc:7.3f} {100 * (fc - mc) / fc:6.1f} | "
        f"{writer:7.4f} {100 * writer / fc:6.2f} {100 * writer / mc:6.2f}",
        flush=True,
    )


#: the writer's parts, as cProfile names them (file fragment, function)
WRITER_PARTS = (
    ("results/writer.py", "__call__"),
    ("results/writer.py", "flush"),
    ("results/writer.py", "finish"),
    ("results/writer.py", "start_fresh"),
    ("towflight/checkpoint.py", "save"),
    ("towflight/runner.py", "on_output"),
    ("simulation/loop.py", "loop_state"),
)


def profile(sc: dict) -> None:
    with tempfile.TemporaryDirectory(prefix="writer-share-") as tmp:
        in_memory(sc)
        sim = assemble.simulation(sc)
        profiler = cProfile.Profile()
        profiler.enable()
        run_scenario(sim, sc, Path(tmp) / "run", quiet=True)
        profiler.disable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    total = {}
    for (file, _line, name), (_cc, calls, _tt, cumulative, _callers) in stats.items():
        key = (file, name)
        total[key] = total.get(key, (0, 0.0))
        total[key] = (total[key][0] + calls, total[key][1] + cumulative)

    def find(fragment: str, name: str) -> tuple[int, float]:
        hits = [v for (f, n), v in total.items() if n == name and f.endswith(fragment)]
        return (sum(h[0] for h in hits), sum(h[1] for h in hits)) if hits else (0, 0.0)

    _, run = find("simulation/loop.py", "run")
    print(f"Run.run {run:.3f} s (cProfile)")
    writer = 0.0
    for fragment, name in WRITER_PARTS:
        calls, cumulative = find(fragment, name)
        print(f"  {fragment}:{name:<12} {calls:>6} calls {cumulative:8.4f} s")
    # on_output holds the flush and the checkpoint; __call__ and finish the rest
    for fragment, name in (
        ("results/writer.py", "__call__"),
        ("results/writer.py", "finish"),
        ("results/writer.py", "start_fresh"),
        ("towflight/runner.py", "on_output"),
    ):
        writer += find(fragment, name)[1]
    print(f"writer (__call__ + on_output + finish + start_fresh): {writer:.3f} s = "
          f"{100 * writer / run:.1f} % of Run.run")  # fmt: skip
    pstats.Stats(profiler).sort_stats("cumulative").print_stats(r"results|checkpoint|runner", 25)


def replay(sc: dict, repeats: int, flush_counts: list[int]) -> None:
    sim = assemble.simulation(sc)
    outcome = Run(sim, keep_records=True).run()
    records = outcome.records
    assert records is not None
    chunk = chunk_levels_for(len(sim.arc_length))
    print(f"{len(records)} levels of {sim.arc_length.size} nodes, {chunk} levels per chunk")
    print(" flushes | CPU s (median) | per level us")
    with tempfile.TemporaryDirectory(prefix="writer-replay-") as tmp:
        for flushes in flush_counts:
            every = max(len(records) // max(flushes, 1), 1)
            cpus = []
            for k in range(repeats):
                folder = Path(tmp) / f"f{flushes}-{k}"
                writer = ResultsWriter(folder, chunk, flush_seconds=1e9)
                writer.start_fresh(sc, {"status": "running"})
                cpu = time.process_time()
                for n, record in enumerate(records):
                    writer(record)
                    if writer.due() or (n + 1) % every == 0:
                        writer.flush()
                writer.finish({"status": "completed"})
                cpus.append(time.process_time() - cpu)
            cpu = statistics.median(cpus)
            print(f"{flushes:>8} | {cpu:14.4f} | {1e6 * cpu / len(records):11.1f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--nodes", type=int, nargs="+", default=[31])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=None, help="s (default: the case's)")
    parser.add_argument(
        "--ratio-map",
        action="store_true",
        help="grading ratio 1.15^(30/(n-1)), the paper's mesh at any node count (needed past "
        "165 nodes); default: the case's 1.15",
    )
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--replay", action="store_true")
    parser.add_argument("--flushes", type=int, nargs="+", default=[3, 10, 44])
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, load {os.getloadavg()[0]:.1f}")
    for nodes in args.nodes:
        sc = load(nodes, args.duration, args.ratio_map)
        if args.profile:
            profile(sc)
        elif args.replay:
            replay(sc, args.repeats, args.flushes)
        else:
            if nodes == args.nodes[0]:
                print(" nodes | memory wall  CPU s | folder wall  CPU s |"
                      " difference wall CPU s, CPU % | writer CPU s, % of folder, % of memory")  # fmt: skip
            share(sc, args.repeats)
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
