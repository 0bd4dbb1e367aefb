"""What watching a run costs: live rerun logging and the live viser viewer against a bare run.

    python benchmarks/viz_overhead.py

Case: the paper's manoeuvre 3 (module, retrieval, 1200 steps). Each configuration runs three
times; the fastest wall time counts (the machine's other load only ever adds time).
"""

from __future__ import annotations

import socket
import tempfile
import time
from pathlib import Path

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.simulation import simulate
from towflight.viz.rerun_log import LiveRecording
from towflight.viz.viewer import LiveViewer

SCENARIO = (
    Path(__file__).resolve().parents[1] / "scenarios" / "paper-3-climbing-semicircle-retrieval.toml"
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def timed(make_observers) -> tuple[float, int]:
    best, steps = float("inf"), 0
    for _ in range(3):
        sc = scenario_io.load(SCENARIO)
        observers = make_observers()
        started = time.perf_counter()
        outcome = simulate(assemble.simulation(sc), observers)
        for observer in observers:
            observer.close()
        best = min(best, time.perf_counter() - started)
        steps = outcome.steps
    return best, steps


def main() -> None:
    folder = Path(tempfile.mkdtemp())
    # rerun's one-time start-up (about 0.4 s per process) is paid here, not in the timings
    warm = LiveRecording(folder / "warm.rrd")
    warm.close()
    bare, steps = timed(list)
    rerun, _ = timed(lambda: [LiveRecording(folder / "live.rrd")])
    viewer, _ = timed(lambda: [LiveViewer(port=free_port(), speedup=None)])
    print(f"manoeuvre 3, {steps} steps")
    print(f"  bare run                 {bare:.3f} s  ({1e3 * bare / steps:.3f} ms/step)")
    print(f"  + live rerun recording   {rerun:.3f} s  (+{100 * (rerun / bare - 1):.1f} %)")
    print(
        f"  + live viser viewer      {viewer:.3f} s  (+{100 * (viewer / bare - 1):.1f} %, no browser, unthrottled)"
    )


if __name__ == "__main__":
    main()
