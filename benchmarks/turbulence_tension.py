"""Tension in continuous turbulence: the design-load statistics of issue 15.

    python benchmarks/turbulence_tension.py                       # the note's table
    python benchmarks/turbulence_tension.py --short               # CI: 10 s, one case
    python benchmarks/turbulence_tension.py --modes jsbsim --seeds 1 2 3

A straight and level tow at 3000 m in the standard atmosphere: 500 m of the paper's cable,
the 31 kg point drogue, 150 m/s, through von Karman turbulence of the MIL-HDBK-1797 levels
(light, moderate, severe: sigma 1.84, 2.88, 7.05 m/s at 3000 m, L = 762 m), frozen in the
air. The tow point is prescribed (it flies its path whatever the air does) or flown by
JSBSim in the same field (``tow.mode = "jsbsim"``). For each case: the aircraft-end tension's
mean, standard deviation, peak and the fraction of time above 1.2 and 1.5 times the mean,
over the run after ``--settle`` seconds (the start is the calm-air equilibrium), and the wall
time per step. Then the cost of one evaluation of the field at the 31 nodes and the body.
Each finished case is also appended as a JSON line to ``--log`` (default: none).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from towflight import assemble
from towflight import scenario as scenario_io
from towflight.simulation import Run

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "straight-tow.toml"


def overrides(mode: str, intensity: str, seed: int, duration: float, model: str) -> list[str]:
    return [
        f"duration_s={duration}",
        "output_dt_s=0.1",
        "tow.altitude_m=3000.0",
        f"tow.mode={mode}",
        "environment.atmosphere=isa",
        f"environment.turbulence.model={model}",
        f"environment.turbulence.intensity={intensity}",
        f"environment.turbulence.seed={seed}",
    ]


def statistics(time_s: np.ndarray, tension: np.ndarray, settle: float) -> dict[str, float]:
    kept = tension[time_s >= settle]
    mean = float(np.mean(kept))
    return {
        "mean_N": mean,
        "std_N": float(np.std(kept)),
        "peak_N": float(np.max(kept)),
        "above_1.2": float(np.mean(kept > 1.2 * mean)),
        "above_1.5": float(np.mean(kept > 1.5 * mean)),
    }


def run_case(mode: str, intensity: str, seed: int, args: argparse.Namespace) -> dict:
    sc = scenario_io.load(
        SCENARIO, overrides(mode, intensity, seed, args.duration, args.model) + args.set
    )
    sim = assemble.simulation(sc)
    started = time.perf_counter()
    outcome = Run(sim).run()
    wall = time.perf_counter() - started
    records = outcome.records or []
    time_s = np.array([r.time for r in records])
    tension = np.array([r.tension[-1] for r in records])
    result = {
        "mode": mode,
        "intensity": intensity,
        "overrides": args.set,
        "seed": seed,
        "status": outcome.status,
        "message": outcome.message,
        "simulated_s": outcome.simulated_time,
        "wall_per_step_ms": 1e3 * wall / max(outcome.steps, 1),
        **statistics(time_s, tension, args.settle),
    }
    if args.log:
        with open(args.log, "a", encoding="utf-8") as log:
            log.write(json.dumps(result) + "\n")
    return result


def field_cost(model: str, repeats: int = 200) -> tuple[float, float]:
    """Median wall time of one evaluation of the moderate field at 32 points (31 nodes and
    the body) and at one point (the aircraft), s."""
    sc = scenario_io.load(SCENARIO, overrides("prescribed", "moderate", 1, 1.0, model))
    field = assemble.wind_field(sc)
    assert field is not None
    rng = np.random.default_rng(0)
    many = rng.uniform(-300.0, 300.0, (32, 3))
    one = many[:1]
    times: dict[int, list[float]] = {32: [], 1: []}
    for k in range(repeats):  # interleaved, so that the machine's load hits both alike
        for points in (many, one):
            started = time.perf_counter()
            field.velocity(points, 0.1 * k)
            times[points.shape[0]].append(time.perf_counter() - started)
    return float(np.median(times[32])), float(np.median(times[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=620.0, help="simulated s")
    parser.add_argument("--settle", type=float, default=20.0, help="s left out at the start")
    parser.add_argument("--modes", nargs="+", default=["prescribed", "jsbsim"])
    parser.add_argument("--intensities", nargs="+", default=["light", "moderate", "severe"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1])
    parser.add_argument("--model", default="von_karman", choices=("dryden", "von_karman"))
    parser.add_argument("--log", default="")
    parser.add_argument(
        "--set", action="append", default=[], help="a further scenario override, e.g. dt_s=0.05"
    )
    parser.add_argument("--short", action="store_true", help="10 s, moderate, prescribed")
    args = parser.parse_args()
    if args.short:
        args.duration, args.settle = 10.0, 2.0
        args.modes, args.intensities, args.seeds = ["prescribed"], ["moderate"], [1]
    print(
        f"{args.model} turbulence, 500 m drogue tow at 150 m/s, 3000 m, "
        f"{args.duration - args.settle:g} s after {args.settle:g} s {' '.join(args.set)}"
    )
    print(
        "| tow point | intensity | seed | mean T, N | std, N | peak, N | peak / mean "
        "| > 1.2 mean | > 1.5 mean | ms / step |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for mode in args.modes:
        for intensity in args.intensities:
            for seed in args.seeds:
                r = run_case(mode, intensity, seed, args)
                note = (
                    ""
                    if r["status"] == "completed"
                    else f" ({r['status']} at {r['simulated_s']:g} s: {r['message']})"
                )
                print(
                    f"| {mode} | {intensity} | {seed} | {r['mean_N']:.0f} | {r['std_N']:.0f} "
                    f"| {r['peak_N']:.0f} | {r['peak_N'] / r['mean_N']:.2f} "
                    f"| {100 * r['above_1.2']:.2f} % | {100 * r['above_1.5']:.3f} % "
                    f"| {r['wall_per_step_ms']:.0f} |{note}",
                    flush=True,
                )
    many, one = field_cost(args.model)
    print(
        f"field (profile-free, {args.model}, moderate, 510 modes): {1e6 * many:.0f} us at the 31 "
        f"nodes and the body, {1e6 * one:.0f} us at the aircraft (medians of 200 interleaved "
        "calls); a cable step evaluates it once at 32 points, a JSBSim cable step also "
        "once per JSBSim step at 1 point (12 per 0.1 s)"
    )


if __name__ == "__main__":
    main()
