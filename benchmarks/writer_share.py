"""What writing the results costs in a run into a results folder, as ``towflight run`` does it.

    python benchmarks/writer_share.py                       # 31 nodes, 3 repeats
    python benchmarks/writer_share.py --nodes 31 81 --repeats 5
    python benchmarks/writer_share.py --nodes 1000 --duration 10 --ratio-map
    python benchmarks/writer_share.py --profile             # cProfile of one run to a folder
    python benchmarks/writer_share.py --replay              # the writer alone, on real levels
    python benchmarks/writer_share.py --parts --nodes 31 81 # the writer's parts in the run

The case is benchmarks/vs_moordyn.toml (150 s, a turn entered over 5 s, dt = 0.1 s: 1501
output levels) at the given node count. Per node count and repeat, alternately:

- the **bare** run: ``Run(...).run()`` with no observer, no checkpoint and the loop's record of
  each output level (``Run._record``) not made: only what the run computes; and the same with
  its solves timed (``SolveClock``: ``StepLadder._ladder_step``);
- for the writer inline and on its thread (``run_scenario(background=...)``): the **folder**
  run, ``runner.run_scenario`` into a fresh folder, what ``towflight run --quiet`` does after
  assembling (a record every level, the results writer, its flushes once a wall-clock second
  and at every full chunk, the checkpoints), and a **timed** folder run.

Printed, medians over the repeats, per writer: wall and CPU (``time.process_time``, all
threads) of the bare and the folder run; **the difference**, each folder run against the bare
run of its repeat (paired), as a share of the folder run: the whole cost of writing as the
user sees it, but noisy (the machine's speed drifts between two runs of the same code by
10-30 % at a load of 2); **the timed share**, steadier: the CPU spent inside the record and the
writer's calls (``WriterClock``: ``Run._record``, the observer call, the flush-and-checkpoint
hook, the start and the finish; with the thread, the thread's own CPU, printed apart, added)
against that run's CPU, the clock's own cost taken out of both (what the clock counts of
itself from the timed CPU, its whole cost, "clock s", from the run's: ``overhead``); the
record's and the rest's cost a level, the flushes and the CPU of one (on the loop's thread);
and the solves' CPU in the timed bare and the timed folder runs, and their difference as a
share of the folder run: what writing costs the solves indirectly (the caches its work evicts,
the memory the kept levels hold), which the difference holds and the timed share does not.

``--profile``: one run to a folder under cProfile; the cumulative time of the writer's parts
against ``Run.run``'s. ``--replay``: the levels of one run recorded in memory, then fed to a
``ResultsWriter`` alone with a given number of flushes (CPU, median of the repeats; no
checkpoints): the writer's cost without the loop's noise, and from the flush counts a fit of
its cost a level and a flush. ``--parts``: runs to a folder with the flush's parts each timed
(``process_time`` around it, ~2.3 us counted a call: the parts run a few times a run, so it
does not matter; the per-level calls are not timed here), medians over the repeats.
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import os
import platform
import pstats
import statistics
import tempfile
import time
from pathlib import Path

from towflight import assemble, checkpoint, scenario
from towflight.results.writer import ResultsWriter, chunk_levels_for
from towflight.runner import run_scenario
from towflight.simulation import Run
from towflight.simulation.ladder import StepLadder

CASE = Path(__file__).resolve().parent / "vs_moordyn.toml"


def load(nodes: int, duration: float | None, ratio_map: bool = False) -> dict:
    overrides = [f"cable.nodes={nodes}"]
    if ratio_map:  # the paper's mesh map at any node count (benchmarks/vs_moordyn.py's)
        overrides.append(f"cable.grading_ratio={1.15 ** (30.0 / (nodes - 1))!r}")
    if duration is not None:
        overrides.append(f"duration_s={duration!r}")
    return scenario.load(CASE, overrides)


def bare(sc: dict, solve: SolveClock | None = None) -> tuple[float, float]:
    """(wall, CPU) s of the run computing only: no observer, no checkpoint, no record made
    (the equilibrium start included); ``solve``: its solves timed."""
    sim = assemble.simulation(sc)
    original = Run._record
    Run._record = lambda *_args: None  # type: ignore[method-assign]
    try:
        with solve or contextlib.nullcontext():
            wall, cpu = time.perf_counter(), time.process_time()
            outcome = Run(sim, keep_records=False).run()
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        Run._record = original  # type: ignore[method-assign]
    assert outcome.status == "completed", outcome.message
    return wall, cpu


class SolveClock:
    """CPU time of the steps' solves (``StepLadder._ladder_step``: the tow point, the winch
    and the record are outside it): the same work in a bare run and a run to a folder, so
    the difference is what the writing costs the solves indirectly (the caches it evicts)."""

    def __init__(self) -> None:
        self.cpu = 0.0

    def __enter__(self) -> SolveClock:
        clock, original = self, StepLadder._ladder_step
        self.original = original

        def step(*args, **kwargs):
            started = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                clock.cpu += time.process_time() - started

        StepLadder._ladder_step = step  # type: ignore[method-assign]
        return self

    def __exit__(self, *_exc) -> None:
        StepLadder._ladder_step = self.original  # type: ignore[method-assign]


class WriterClock:
    """CPU time spent making the records and in the writer's code during a run to a folder:
    ``Run._record`` (the record of each output level, which the observers receive), the
    writer's observer call, the flush-and-checkpoint hook, the start and the finish. Two
    ``process_time`` calls per timed call, about 1.5 us (counted in). ``record`` is the
    records' part, ``flushes`` the writer's flushes."""

    def __init__(self) -> None:
        self.cpu = 0.0
        self.record = 0.0
        self.flushes = 0
        self.flush_cpu = 0.0  # in the flushes and their checkpoints
        self.calls = 0  # timed calls (each costs ``overhead()`` of CPU itself)
        self.record_calls = 0
        self.inside = False
        self.saved: list[tuple[type, str, object]] = []

    def timed(self, function, part: str = "cpu"):
        clock = self

        def wrapper(*args, **kwargs):
            if clock.inside:
                return function(*args, **kwargs)
            clock.inside = True
            clock.calls += 1
            clock.record_calls += part == "record"
            started = time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                spent = time.process_time() - started
                clock.cpu += spent
                if part == "record":
                    clock.record += spent
                clock.inside = False

        return wrapper

    @staticmethod
    def overhead(calls: int = 20000) -> tuple[float, float]:
        """CPU s a timed call costs by itself, measured hot on an empty function: (inside,
        full). ``inside``: what the clock counts of it (the end of the first
        ``process_time``, the wrapper's lines between, the start of the second: ~2.3 us
        here), subtracted from the timed figures; ``full``: what the run pays for it (both
        calls whole, the wrapper: ~5 us), subtracted from the run's CPU. Until round 7 the
        full cost was taken from both, which took ~2.8 us a call too much from the timed
        figures (~1.5 points of the share at 4500 calls). A cold call in the run costs
        more, so the share printed stays on the high side."""
        clock = WriterClock()
        timed = clock.timed(lambda: None)
        started = time.process_time()
        for _ in range(calls):
            timed()
        return clock.cpu / calls, (time.process_time() - started) / calls

    def __enter__(self) -> WriterClock:
        clock = self
        for owner, name in (
            (ResultsWriter, "finish"),
            (ResultsWriter, "start_fresh"),
            (Run, "loop_state"),
        ):
            original = getattr(owner, name)
            self.saved.append((owner, name, original))
            setattr(owner, name, self.timed(original))
        # the record's own time apart from the observers it calls (the writer's included)
        original_record = Run._record

        def record(run, *args):
            observers, run.observers = run.observers, []
            try:
                made = clock.timed(original_record, "record")(run, *args)
            finally:
                run.observers = observers
            for observer in observers:
                observer(made)
            return made

        original_call = ResultsWriter.__call__
        original_flush = ResultsWriter.flush

        def flush(writer):
            clock.flushes += 1
            started = time.process_time()
            try:
                return original_flush(writer)
            finally:
                clock.flush_cpu += time.process_time() - started

        original_save = checkpoint.Checkpointer.save

        def save(checkpointer, *args):
            started = time.process_time()
            try:
                return original_save(checkpointer, *args)
            finally:
                clock.flush_cpu += time.process_time() - started

        self.saved.append((checkpoint.Checkpointer, "save", original_save))
        checkpoint.Checkpointer.save = save

        self.saved += [
            (Run, "_record", original_record),
            (ResultsWriter, "__call__", original_call),
            (ResultsWriter, "flush", original_flush),
        ]
        Run._record = record
        ResultsWriter.__call__ = self.timed(original_call)
        ResultsWriter.flush = flush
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


def to_folder(sc: dict, folder: Path, background: bool) -> tuple[float, float]:
    """(wall, CPU) s of the same run streamed into ``folder`` (records, writer, flushes,
    checkpoints), as ``towflight run`` does it; ``background``: the writer's thread."""
    sim = assemble.simulation(sc)
    wall, cpu = time.perf_counter(), time.process_time()
    outcome = run_scenario(sim, sc, folder, quiet=True, background=background)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert outcome.status == "completed", outcome.message
    return wall, cpu


def to_folder_timed(sc: dict, folder: Path, background: bool) -> tuple[float, ...]:
    """(CPU, the timed CPU, of it the records', flushes, levels, the clock's own CPU, the CPU
    a flush with its checkpoint, the writer's thread's CPU, the solves' CPU) of the run to
    ``folder`` with the record's and the writer's calls timed, and the solves; the timed
    figures without the clock's own cost (``WriterClock.overhead``), which the run's CPU
    keeps. With ``background`` the timed CPU includes the writer's thread's."""
    sim = assemble.simulation(sc)
    inside, overhead = WriterClock.overhead()
    workers = []
    original_init = ResultsWriter.__init__

    def init(writer, *args, **kwargs):
        original_init(writer, *args, **kwargs)
        workers.append(writer._worker)

    ResultsWriter.__init__ = init  # type: ignore[method-assign]
    try:
        with WriterClock() as clock, SolveClock() as solve:
            cpu = time.process_time()
            outcome = run_scenario(sim, sc, folder, quiet=True, background=background)
            cpu = time.process_time() - cpu
    finally:
        ResultsWriter.__init__ = original_init  # type: ignore[method-assign]
    assert outcome.status == "completed", outcome.message
    levels = outcome.steps // max(int(sim.output_every), 1) + 1
    own = clock.calls * overhead
    thread = sum(w.cpu for w in workers if w is not None)
    timed = clock.cpu - clock.calls * inside + thread
    record = clock.record - clock.record_calls * inside
    per_flush = clock.flush_cpu / max(clock.flushes, 1)
    return cpu - own, timed, record, clock.flushes, levels, own, per_flush, thread, solve.cpu


HEADER = (
    " nodes | writer | bare wall  CPU s | folder wall  CPU s | difference: wall %, CPU %"
    " (paired, of the folder run) | timed CPU %, of it the thread's | record, rest us/level"
    " | flushes, ms a flush | solves' CPU: bare, folder s, difference % | clock s"
)


def share(sc: dict, repeats: int) -> None:
    """Alternately, per repeat: a bare run, a bare run with its solves timed, then for the
    writer inline and on its thread a run to a folder and one timed; medians printed."""
    rows: dict[str, list[tuple[float, ...]]] = {"inline": [], "thread": []}
    bare_solve = []
    with tempfile.TemporaryDirectory(prefix="writer-share-") as tmp:
        bare(sc)  # warm: numba's caches loaded, the first call's costs paid
        to_folder(sc, Path(tmp) / "warm", True)  # the record's and the writer's too
        for k in range(repeats):
            bw, bc = bare(sc)
            solve = SolveClock()
            bare(sc, solve)
            bare_solve.append(solve.cpu)
            for mode in rows:
                fw, fc = to_folder(sc, Path(tmp) / f"{mode}{k}", mode == "thread")
                timed = to_folder_timed(sc, Path(tmp) / f"timed-{mode}{k}", mode == "thread")
                rows[mode].append((bw, bc, fw, fc, (fw - bw) / fw, (fc - bc) / fc, *timed))
    nodes = sc["cable"]["nodes"]
    solve_bare = statistics.median(bare_solve)
    for mode, runs in rows.items():
        (bw, bc, fw, fc, dw, dc, tc, timed, record, flushes, levels, own, per_flush, thread,
         solve_folder) = (statistics.median(v) for v in zip(*runs, strict=True))  # fmt: skip
        shares = [r[7] / r[6] for r in runs]
        rest = timed - record
        print(
            f"{nodes:>6} | {mode:<6} | {bw:7.3f} {bc:7.3f} | {fw:7.3f} {fc:7.3f} | "
            f"{100 * dw:6.1f} {100 * dc:6.1f} | "
            f"{100 * statistics.median(shares):6.2f} {100 * thread / tc:6.2f} | "
            f"{1e6 * record / levels:6.1f} {1e6 * rest / levels:6.1f} | "
            f"{flushes:3.0f} {1e3 * per_flush:6.2f} | "
            f"{solve_bare:6.3f} {solve_folder:6.3f} {100 * (solve_folder - solve_bare) / tc:5.1f} | "
            f"{own:6.3f}",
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
    ("simulation/loop.py", "_record"),
)


def profile(sc: dict) -> None:
    with tempfile.TemporaryDirectory(prefix="writer-share-") as tmp:
        bare(sc)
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
    # _record's cumulative time holds the observer calls (the writer's __call__): its own
    # part is _record minus __call__
    writer -= find("results/writer.py", "__call__")[1]
    for fragment, name in (
        ("simulation/loop.py", "_record"),
        ("results/writer.py", "__call__"),
        ("results/writer.py", "finish"),
        ("results/writer.py", "start_fresh"),
        ("towflight/runner.py", "on_output"),
    ):
        writer += find(fragment, name)[1]
    print(f"writing (_record + __call__ + on_output + finish + start_fresh): {writer:.3f} s = "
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
    made, costs = [], []
    with tempfile.TemporaryDirectory(prefix="writer-replay-") as tmp:
        for flushes in flush_counts:
            every = max(len(records) // max(flushes, 1), 1)
            cpus = []
            for k in range(repeats):
                folder = Path(tmp) / f"f{flushes}-{k}"
                writer = ResultsWriter(folder, chunk, flush_seconds=1e9)
                writer.start_fresh(sc, {"status": "running"})
                done = 0
                cpu = time.process_time()
                for n, record in enumerate(records):
                    writer(record)
                    if writer.due() or (n + 1) % every == 0:
                        writer.flush()
                        done += 1
                writer.finish({"status": "completed"})
                cpus.append(time.process_time() - cpu)
            cpu = statistics.median(cpus)
            made.append(done + 1)  # finish flushes once more
            costs.append(cpu)
            print(f"{done + 1:>8} | {cpu:14.4f} | {1e6 * cpu / len(records):11.1f}", flush=True)
    if len(made) > 1:  # cost = levels * a + flushes * b, least squares over the flush counts
        slope = statistics.linear_regression(made, costs)
        per_level = slope.intercept / len(records)
        print(f"fit: {1e6 * per_level:.1f} us a level, {1e3 * slope.slope:.2f} ms a flush")


#: the parts of a flush timed by ``--parts`` (owner, attribute, label)
PARTS = (
    ("towflight.results.deferred", "Levels.__init__", "the records' pass (Levels)"),
    ("towflight.cable.node_tables", "CableTables.join", "the states joined"),
    ("towflight.cable.node_tables", "CableTables.ends", "the body end's values (kernel)"),
    ("towflight.results.deferred", "Levels.row_values", "the rows' other values"),
    ("towflight.results.writer", "format_rows", "the rows' text (format_rows)"),
    ("towflight.results.writer", "write_states", "the chunk files and parts"),
    ("towflight.results.writer", "ResultsWriter._append_rows", "timeseries.csv's append"),
    ("towflight.checkpoint", "Checkpointer.save", "the checkpoints"),
    ("towflight.results.writer", "ResultsWriter.start_fresh", "the start (scenario.toml)"),
    ("towflight.results.writer", "ResultsWriter._write_levels", "all of the levels' writing"),
)


def parts(sc: dict, repeats: int) -> None:
    """The CPU of each part of the writer's flushes in runs to a folder, medians."""
    import importlib

    saved, spent = [], {}
    for module, attribute, label in PARTS:
        owner = importlib.import_module(module)
        *path, name = attribute.split(".")
        for step in path:
            owner = getattr(owner, step)
        original = getattr(owner, name)

        def timed(*args, _original=original, _label=label, **kwargs):
            started = time.process_time()
            try:
                return _original(*args, **kwargs)
            finally:
                spent[_label] = spent.get(_label, 0.0) + time.process_time() - started

        saved.append((owner, name, original))
        setattr(owner, name, timed)
    runs = []
    try:
        with tempfile.TemporaryDirectory(prefix="writer-parts-") as tmp:
            bare(sc)
            for k in range(repeats + 1):  # the first warms the caches
                spent.clear()
                sim = assemble.simulation(sc)
                cpu = time.process_time()
                outcome = run_scenario(sim, sc, Path(tmp) / f"run{k}", quiet=True)
                cpu = time.process_time() - cpu
                assert outcome.status == "completed", outcome.message
                if k:
                    runs.append((cpu, dict(spent)))
    finally:
        for owner, name, original in reversed(saved):
            setattr(owner, name, original)
    levels = outcome.steps // max(int(sim.output_every), 1) + 1
    cpu = statistics.median(r[0] for r in runs)
    nodes = sc["cable"]["nodes"]
    print(
        f"{nodes} nodes: run to a folder {cpu:.3f} s of CPU (median of {repeats}), {levels} levels"
    )
    for _module, _attribute, label in PARTS:
        value = statistics.median(r[1].get(label, 0.0) for r in runs)
        print(f"  {label:<32} {1e3 * value:7.2f} ms {1e6 * value / levels:6.2f} us/level "
              f"{100 * value / cpu:5.2f} %")  # fmt: skip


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
    parser.add_argument("--parts", action="store_true")
    parser.add_argument("--flushes", type=int, nargs="+", default=[3, 10, 44])
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, load {os.getloadavg()[0]:.1f}")
    for nodes in args.nodes:
        sc = load(nodes, args.duration, args.ratio_map)
        if args.profile:
            profile(sc)
        elif args.replay:
            replay(sc, args.repeats, args.flushes)
        elif args.parts:
            parts(sc, args.repeats)
        else:
            if nodes == args.nodes[0]:
                print(HEADER)
            share(sc, args.repeats)
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
