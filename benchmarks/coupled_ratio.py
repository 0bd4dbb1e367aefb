"""The coupled run against the prescribed run of the same scenario, and where the difference goes.

    python benchmarks/coupled_ratio.py              # 30 s, median of 3
    python benchmarks/coupled_ratio.py --duration 150 --repeats 5
    python benchmarks/coupled_ratio.py --run-positions   # each fdm.run() of a cable step
    python benchmarks/coupled_ratio.py --startup    # the child's start-up: fork against spawn
    python benchmarks/coupled_ratio.py --no-parts --pipe-wake --pinned   # variants of the child

Scenario: ``benchmarks/run.py``'s straight-then-turn (the paper's cable, a drogue, 31 nodes,
20 s straight then a 0.0748 rad/s level turn entered over 2 s, dt = 0.1 s) in the standard
atmosphere at 3000 m, flown prescribed and by JSBSim's learjet35 (12 JSBSim steps of 1/120 s a
cable step). Each repeat runs, alternately:

- ``prescribed``: the schedules as the path (the CPU time of its ``start`` and ``advance``
  timed inside the run);
- ``separate``: JSBSim flies them in a process of its own (``towpoint/process.py``,
  ``[tow] jsbsim_process = "separate"``), flying each step ahead while the loop records the
  last; the parent's wall time waiting in ``advance`` is timed inside the run, and the
  child's CPU time (from /proc) is added to the parent's for the CPU of both processes;
- ``same``: JSBSim flies them in the simulation's process (``jsbsim_process = "same"``, the
  default); the CPU time spent in the tow point's ``start`` and ``advance`` (the trim, the
  flight, its state) is timed inside the run;
- ``replay``: the ``same`` run's cable again, its tow point the states that run recorded (the
  same objects: the cable sees the same boundary values bit for bit, so the solve takes the
  same iterations), with no flight (a dictionary look-up a step).
- ``python loop``: as ``same``, the autopilot's property traffic and JSBSim's steps by the
  Python loop through the bindings instead of ``towpoint/jsbsim_direct.py``'s compiled loop
  (the same flight bit for bit: what the compiled loop saves).

The ratio the issue asks for is a coupled run's wall time over ``prescribed``'s: ``same``
(the default) and ``separate`` are both printed, and for ``same`` and ``python loop`` also the
median of each repeat's own ratio (the machine's speed drifts between repeats under load). Inside the runs, the tow point's part is its timed ``start`` and
``advance``, the cable's part the rest: the replay's cable part minus the prescribed one is
what the coupled cable solve costs beyond the prescribed one (its iterations); the ``same``
run's cable part minus the replay's is what the flight costs the cable's code by sharing the
caches with JSBSim's.

Then the flight without a cable (the tow point advanced with zero force), a cable step's cost,
split into ``fdm.run()`` alone (12 a cable step), the tow point's state (``_state``, once a
cable step) and the rest: the autopilot with its property reads and writes, and the force.
Every figure in wall and CPU time (``time.process_time``: the machine is shared); figures are
medians over the repeats.

``--run-positions``: each of a cable step's 12 ``fdm.run()`` calls in thread CPU, by its
place in the step, inside the coupled run, alone, and alone with 8 MB of memory swept between
cable steps: the first JSBSim step after the cable's work finds its caches cold.

``--pipe-wake``, ``--pinned``: two more runs in each repeat: the child's readers woken by the
pipes' own wake-up instead of eventfds (``process.WAKE_BY_EVENTFD``), and the child pinned to
one core, the simulation to the other. ``--no-parts``: the runs only.

``--startup``: how long a child takes from its start to a built learjet35 tow point, forked
(what ``towpoint/process.py`` does) and spawned (a new interpreter that imports numpy, numba
and jsbsim again), median of the repeats.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from run import TURN, jsbsim_tow_point, straight_then_turn  # benchmarks/run.py, beside this file

from towflight.environment import Environment
from towflight.schedule import Schedule
from towflight.towpoint import jsbsim_direct, process
from towflight.towpoint.base import TowPointState
from towflight.towpoint.prescribed import PrescribedPath
from towflight.towpoint.process import Recipe, TowPointProcess

CABLE_DT_S = 0.1
JSBSIM_STEPS_PER_CABLE_STEP = 12


def child_cpu(pid: int) -> float:
    """The CPU time (user + system) a process has used, s (Linux: /proc/PID/stat)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class TimedTowPoint:
    """A tow point whose ``start`` and ``advance`` are timed (CPU and wall) and whose states
    are kept; anything else is the tow point's own (the prescribed path's schedules,
    ``state_at``; a process's ``prefetch``). For a tow point in its own process, the child's
    CPU time between ``start`` and ``close`` is ``child_cpu``."""

    def __init__(self, tow) -> None:
        self.tow = tow
        self.cpu = 0.0
        self.wall = 0.0
        self.child_cpu = 0.0
        self.states: dict[float, TowPointState] = {}

    def __getattr__(self, name: str):
        return getattr(self.tow, name)

    def initial_velocity(self) -> np.ndarray:
        return self.tow.initial_velocity()

    def _timed(self, call, *args) -> TowPointState:
        wall, cpu = time.perf_counter(), time.process_time()
        state = call(*args)
        self.cpu += time.process_time() - cpu
        self.wall += time.perf_counter() - wall
        return state

    def start(self, tow_force: np.ndarray) -> TowPointState:
        pid = getattr(self.tow, "pid", None)
        if pid is not None:
            self.child_cpu = -child_cpu(pid)
        state = self.states[0.0] = self._timed(self.tow.start, tow_force)
        return state

    def advance(self, t: float, tow_force: np.ndarray) -> TowPointState:
        state = self.states[t] = self._timed(self.tow.advance, t, tow_force)
        return state

    def close(self) -> None:
        pid = getattr(self.tow, "pid", None)
        if pid is not None:
            self.child_cpu += child_cpu(pid)
            self.tow.close()


class RecordedTowPoint:
    """The states a ``TimedTowPoint`` recorded, handed back at the same times (no flight)."""

    def __init__(self, recorded: TimedTowPoint) -> None:
        self.states = recorded.states
        self.velocity = recorded.tow.initial_velocity()

    def initial_velocity(self) -> np.ndarray:
        return self.velocity

    def start(self, tow_force: np.ndarray) -> TowPointState:
        return self.states[0.0]

    def advance(self, t: float, tow_force: np.ndarray) -> TowPointState:
        return self.states[t]


def prescribed_path() -> PrescribedPath:
    """The benchmark's prescribed straight-then-turn (``run.straight_then_turn``'s default)."""
    return PrescribedPath(Schedule.constant(150.0), TURN, Schedule.constant(0.0))


class TimedRuns:
    """Stands in for a flight's model (``Flight.fdm``, of which ``fly_to_step`` uses ``run``
    only): each ``run()``'s thread CPU, summed by its place within a cable step."""

    def __init__(self, fdm) -> None:
        self._run = fdm.run
        self.ns = np.zeros(JSBSIM_STEPS_PER_CABLE_STEP)
        self.calls = 0

    def run(self) -> bool:
        started = time.thread_time_ns()
        done = self._run()
        self.ns[self.calls % JSBSIM_STEPS_PER_CABLE_STEP] += time.thread_time_ns() - started
        self.calls += 1
        return done

    def us_a_call(self) -> str:
        cable_steps = max(self.calls // JSBSIM_STEPS_PER_CABLE_STEP, 1)
        return " ".join(f"{1e-3 * ns / cable_steps:.0f}" for ns in self.ns)


def timed_runs(flight) -> TimedRuns:
    """The flight's ``fdm.run()`` timed by its place in the step (``TimedRuns``), called by the
    flight's compiled loop (``jsbsim_direct.fly_steps``) or by its Python loop."""
    runs = TimedRuns(flight.fdm)
    flight.fdm = runs
    flight._run = runs.run
    if flight.direct_access is not None:
        flight.direct_access = jsbsim_direct.direct_access(flight.nodes, flight._run)
    return runs


def python_loop_tow_point():
    """``run.jsbsim_tow_point`` flying by the Python loop through the bindings
    (``Flight.fly_to_step`` without ``jsbsim_direct``): the same flight, bit for bit."""
    tow = jsbsim_tow_point()
    original_start = tow.start

    def start(tow_force: np.ndarray) -> TowPointState:
        state = original_start(tow_force)
        tow._flight.direct_access = None
        return state

    tow.start = start
    return tow


def run_positions(duration: float, env: Environment) -> None:
    """Each ``fdm.run()`` of a cable step in thread CPU (us), by its place in the step:
    inside the coupled run, alone (zero force), and alone with 8 MB swept between cable steps
    (what the cable's work between two cable steps does to JSBSim's caches)."""
    tow = jsbsim_tow_point()
    original_start = tow.start

    def start(tow_force: np.ndarray) -> TowPointState:
        nonlocal runs
        state = original_start(tow_force)
        runs = timed_runs(tow._flight)  # the flight's model, timed (the tow point keeps its own)
        return state

    runs = None
    tow.start = start
    straight_then_turn(31, duration, tow=tow, env=env)
    print(f"fdm.run() by place in the cable step, us: in the coupled run {runs.us_a_call()}")
    swept = np.ones(1_000_000)
    for label, sweep in (("alone", False), ("alone, 8 MB swept between cable steps", True)):
        tow = jsbsim_tow_point()
        tow.start(np.zeros(3))
        runs = timed_runs(tow._flight)
        for n in range(1, int(round(duration / CABLE_DT_S)) + 1):
            if sweep:
                swept.sum()
            tow.advance(n * CABLE_DT_S, np.zeros(3))
        print(f"    {label} {runs.us_a_call()}")


def machine_busy() -> tuple[float, float]:
    """(all processes' CPU time, this process's and its reaped children's), s: the machine's
    other load over an interval is the difference of two readings' differences."""
    with open("/proc/stat") as stat:
        fields = [int(v) for v in stat.readline().split()[1:]]
    idle = fields[3] + fields[4]
    times = os.times()
    ours = times.user + times.system + times.children_user + times.children_system
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK"), ours


def timed(function, *args, **kwargs) -> tuple[float, float, object]:
    """(wall, CPU) seconds of one call, and what it returned."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function(*args, **kwargs)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def flight_alone(duration: float, python: bool = False) -> tuple[float, float, int, int]:
    """Wall and CPU time of the JSBSim flight without a cable (zero force), its number of
    cable steps and of JSBSim steps (``python``: by the Python loop)."""
    tow = python_loop_tow_point() if python else jsbsim_tow_point()
    tow.start(np.zeros(3))
    steps = int(round(duration / CABLE_DT_S))
    zero = np.zeros(3)

    def fly() -> None:
        for n in range(1, steps + 1):
            tow.advance(n * CABLE_DT_S, zero)

    wall, cpu, _ = timed(fly)
    return wall, cpu, steps, tow._steps


def fdm_run_alone(steps: int) -> tuple[float, float]:
    """Wall and CPU time of ``steps`` bare ``fdm.run()`` calls from the trimmed start."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    run = tow.fdm.run

    def fly() -> None:
        for _ in range(steps):
            run()

    return timed(fly)[:2]


def state_alone(calls: int) -> tuple[float, float]:
    """Wall and CPU time of ``calls`` of the tow point's state (``_state``, once a cable step)."""
    tow = jsbsim_tow_point()
    tow.start(np.zeros(3))
    tow.advance(1.0, np.zeros(3))
    state = tow._state

    def read() -> None:
        for _ in range(calls):
            state(1.0)

    return timed(read)[:2]


def separate_tow_point(eventfd: bool = process.WAKE_BY_EVENTFD) -> TowPointProcess:
    """``run.jsbsim_tow_point`` in a process of its own, as a coupled scenario flies it
    (``eventfd``: its pipes' readers woken by an eventfd, ``process.WAKE_BY_EVENTFD``)."""
    default, process.WAKE_BY_EVENTFD = process.WAKE_BY_EVENTFD, eventfd
    try:
        return TowPointProcess(Recipe(jsbsim_tow_point, name="the JSBSim aircraft learjet35"))
    finally:
        process.WAKE_BY_EVENTFD = default


def _ready(connection) -> None:
    """A spawned child that builds the learjet35 tow point and says so."""
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # benchmarks/, for run.py
    from run import jsbsim_tow_point as build

    build()
    connection.send("ready")


#: a fresh interpreter with the simulation imported: its first learjet35 tow point (the
#: import of jsbsim and the flight's modules, the construction), in ms
IN_PROCESS = (
    "import time; from run import jsbsim_tow_point; t = time.perf_counter(); "
    "jsbsim_tow_point(); print(1e3 * (time.perf_counter() - t))"
)


def startup(repeats: int) -> None:
    """Until a learjet35 tow point is built and ready: forked by ``towpoint/process.py``
    (the child imports jsbsim, as a coupled run's parent has not), spawned by
    multiprocessing (a new interpreter importing numpy, numba and jsbsim), and in a fresh
    interpreter's own process that has imported the simulation (its import of jsbsim and the
    construction: what a coupled run pays in-process); alternated."""
    import multiprocessing
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    times: dict[str, list[float]] = {"fork": [], "spawn": [], "in-process": []}
    for _ in range(repeats):
        started = time.perf_counter()
        separate_tow_point().close()
        times["fork"].append(1e3 * (time.perf_counter() - started))
        context = multiprocessing.get_context("spawn")
        parent, child = context.Pipe()
        started = time.perf_counter()
        spawned = context.Process(target=_ready, args=(child,))
        spawned.start()
        parent.recv()
        times["spawn"].append(1e3 * (time.perf_counter() - started))
        spawned.join()
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([here, *sys.path])}
        done = subprocess.run(
            [sys.executable, "-c", IN_PROCESS], capture_output=True, text=True, env=env, check=True
        )
        times["in-process"].append(float(done.stdout.split()[-1]))
    print(
        f"start-up to a built learjet35 tow point, median of {repeats}, load "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}: "
        + ", ".join(f"{k} {statistics.median(v):.0f} ms" for k, v in times.items())
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s (default 30)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--run-positions",
        action="store_true",
        help="only: each fdm.run() of a cable step by its place in the step (thread CPU)",
    )
    parser.add_argument(
        "--startup", action="store_true", help="only: the child's start-up, fork and spawn"
    )
    parser.add_argument(
        "--pipe-wake",
        action="store_true",
        help="also the separate process with its readers woken by the pipes, not eventfds",
    )
    parser.add_argument(
        "--pinned",
        action="store_true",
        help="also the separate process pinned to one core, the simulation to the other",
    )
    parser.add_argument(
        "--no-parts",
        action="store_true",
        help="only the runs, not the flight alone and its parts (quicker)",
    )
    args = parser.parse_args()
    if args.startup:
        startup(args.repeats)
        return
    env = Environment.standard(3000.0)
    straight_then_turn(31, 2.0, env=env)  # warm-up: numba's cache, imports
    straight_then_turn(31, 2.0, tow=jsbsim_tow_point(), env=env)
    if args.run_positions:
        run_positions(args.duration, env)
        return
    variants = ("prescribed", "separate", "same", "replay", "python loop")
    if args.pipe_wake:
        variants = (*variants, "pipe wake")
    if args.pinned:
        variants = (*variants, "pinned")
    names = (*variants, "flight", "flight, Python loop", "fdm.run", "_state")
    runs: dict[str, list[tuple[float, float]]] = {k: [] for k in names}
    tow_cpu: dict[str, list[float]] = {k: [] for k in variants}
    tow_wall: dict[str, list[float]] = {k: [] for k in variants}
    child: dict[str, list[float]] = {"separate": [], "pipe wake": [], "pinned": []}
    cores = os.sched_getaffinity(0)
    solves: dict[str, dict] = {}
    cable_steps = int(round(args.duration / CABLE_DT_S))
    busy_before, wall_before = machine_busy(), time.perf_counter()
    for _ in range(args.repeats):
        for variant in variants:
            if variant == "prescribed":
                tow = TimedTowPoint(prescribed_path())
            elif variant == "separate":
                tow = TimedTowPoint(separate_tow_point())
            elif variant == "pipe wake":
                tow = TimedTowPoint(separate_tow_point(eventfd=False))
            elif variant == "pinned":
                tow = TimedTowPoint(separate_tow_point())
                first, second = sorted(cores)[:2]
                os.sched_setaffinity(tow.pid, {second})
                os.sched_setaffinity(0, {first})
            elif variant == "same":
                tow = same = TimedTowPoint(jsbsim_tow_point())
            elif variant == "python loop":
                tow = TimedTowPoint(python_loop_tow_point())
            else:
                tow = TimedTowPoint(RecordedTowPoint(same))
            wall, cpu, solves[variant] = timed(
                straight_then_turn, 31, args.duration, tow=tow, env=env
            )
            if variant in child:
                child[variant].append(tow.child_cpu)
            os.sched_setaffinity(0, cores)
            runs[variant].append((wall, cpu))
            tow_cpu[variant].append(tow.cpu)
            tow_wall[variant].append(tow.wall)
        if not args.no_parts:
            wall, cpu, cable_steps, jsbsim_steps = flight_alone(args.duration)
            runs["flight"].append((wall, cpu))
            runs["flight, Python loop"].append(flight_alone(args.duration, python=True)[:2])
            runs["fdm.run"].append(fdm_run_alone(jsbsim_steps))
            runs["_state"].append(state_alone(cable_steps))
    busy_after, wall = machine_busy(), time.perf_counter() - wall_before
    others = (busy_after[0] - busy_before[0]) - (busy_after[1] - busy_before[1])
    median = {
        k: tuple(statistics.median(x[i] for x in v) for i in (0, 1)) for k, v in runs.items() if v
    }
    print(
        f"{args.duration:g} s, median of {args.repeats} (alternated), load "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}; the other processes used "
        f"{others / wall:.2f} of the {os.cpu_count()} cores meanwhile"
    )
    print(
        "iterations a step (Jacobians): "
        + ", ".join(
            f"{k} {solves[k]['iterations']:.2f} ({solves[k]['jacobians']})" for k in variants
        )
    )
    p, s, c, r = (median[k][0] for k in variants[:4])
    print(
        f"wall: prescribed {p:.3f} s, separate {s:.3f} s, same {c:.3f} s, replay of the same "
        f"run's cable {r:.3f} s: coupled / prescribed {s / p:.2f} (separate), {c / p:.2f} (same)"
    )
    rounds = {
        k: statistics.median(x[0] / y[0] for x, y in zip(runs[k], runs["prescribed"], strict=True))
        for k in ("same", "python loop")
    }
    print(
        f"wall: same, the autopilot's loop in Python (no jsbsim_direct) "
        f"{median['python loop'][0]:.3f} s: coupled / prescribed "
        f"{median['python loop'][0] / p:.2f}; the median of each repeat's own ratio: same "
        f"{rounds['same']:.2f}, Python loop {rounds['python loop']:.2f}; CPU: Python loop "
        f"{median['python loop'][1]:.3f} s, coupled / prescribed "
        f"{median['python loop'][1] / median['prescribed'][1]:.2f}"
    )
    p, s, c, r = (median[k][1] for k in variants[:4])

    def both(variant: str) -> float:
        together = zip(runs[variant], child[variant], strict=True)
        return statistics.median(x[1] + y for x, y in together)

    print(
        f"CPU: prescribed {p:.3f} s, separate {s:.3f} s (parent) + "
        f"{statistics.median(child['separate']):.3f} s (child) = {both('separate'):.3f} s, same "
        f"{c:.3f} s, replay {r:.3f} s: coupled / prescribed {both('separate') / p:.2f} "
        "(separate, both processes), "
        f"{c / p:.2f} (same)"
    )
    ms = {k: 1e3 / cable_steps for k in variants}
    wait = {k: ms[k] * statistics.median(tow_wall[k]) for k in variants}
    part = {k: ms[k] * statistics.median(tow_cpu[k]) for k in variants}
    cable = {k: ms[k] * median[k][1] - part[k] for k in variants}
    print(
        f"     ms a step inside the runs: the tow point (start, advance; CPU) prescribed "
        f"{part['prescribed']:.3f}, same {part['same']:.3f}; separate: the parent's wait in "
        f"advance (wall) {wait['separate']:.3f}, its CPU there {part['separate']:.3f}, the "
        f"child's CPU {1e3 * statistics.median(child['separate']) / cable_steps:.3f}"
    )
    if args.pinned:
        print(
            f"separate, pinned: wall {median['pinned'][0]:.3f} s, coupled / "
            f"prescribed {median['pinned'][0] / median['prescribed'][0]:.2f}; CPU of both "
            f"{both('pinned'):.3f} s; the parent's wait in advance "
            f"{wait['pinned']:.3f} ms a step"
        )
    if args.pipe_wake:
        print(
            f"separate, woken by the pipes: wall {median['pipe wake'][0]:.3f} s, coupled / "
            f"prescribed {median['pipe wake'][0] / median['prescribed'][0]:.2f}; CPU of both "
            f"{both('pipe wake'):.3f} s; the parent's wait in advance "
            f"{wait['pipe wake']:.3f} ms a step"
        )
    print(
        f"     the rest, the cable's part (CPU): prescribed {cable['prescribed']:.3f}, separate "
        f"{cable['separate']:.3f}, same {cable['same']:.3f}, replay {cable['replay']:.3f}: the "
        f"coupled cable's own extra (replay - prescribed) "
        f"{cable['replay'] - cable['prescribed']:.3f}, what the flight costs the cable's code "
        f"in the same process (same - replay) {cable['same'] - cable['replay']:.3f}"
    )
    if args.no_parts:
        return
    for i, clock in enumerate(("wall", "CPU")):
        per_cable_step = {k: 1e3 * median[k][i] / cable_steps for k in median}
        rest = per_cable_step["flight"] - per_cable_step["fdm.run"] - per_cable_step["_state"]
        python_rest = (
            per_cable_step["flight, Python loop"]
            - per_cable_step["fdm.run"]
            - per_cable_step["_state"]
        )
        print(
            f"{clock}: flight without a cable {per_cable_step['flight']:.3f} ms a cable step "
            f"({JSBSIM_STEPS_PER_CABLE_STEP} JSBSim steps): fdm.run() "
            f"{per_cable_step['fdm.run']:.3f}, _state {per_cable_step['_state']:.3f}, the "
            f"autopilot with its property traffic and the force {rest:.3f} ms "
            f"({1e3 * rest / JSBSIM_STEPS_PER_CABLE_STEP:.1f} us a JSBSim step); by the "
            f"Python loop {per_cable_step['flight, Python loop']:.3f} ms, its autopilot part "
            f"{python_rest:.3f} ms ({1e3 * python_rest / JSBSIM_STEPS_PER_CABLE_STEP:.1f} us)"
        )


if __name__ == "__main__":
    main()
