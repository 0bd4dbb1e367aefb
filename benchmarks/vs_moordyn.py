"""towflight against MoorDyn v2 (lumped mass, compiled C++) on the same manoeuvre.

    pip install -e '.[bench]'
    python benchmarks/vs_moordyn.py                 # 40/80/160 segments, 3 repeats each
    python benchmarks/vs_moordyn.py --repeats 5 --segments 40 80
    python benchmarks/vs_moordyn.py --draw-from a.json b.json --figure f.png  # saved rows

The case (benchmarks/vs_moordyn.toml): 500 m of the paper's cable, a 31 kg drogue with
C_D S = 0.05 m^2, 150 m/s, a right turn of 0.0748 rad/s entered with a 5 s half-cosine at
t = 10 s, 150 s in all. towflight runs it with N + 1 nodes (31 for the 40-segment row, the
paper's mesh) at dt = 0.1 s; MoorDyn with N equal segments, RK4 (MoorDyn's default RK2 has no
stability on the imaginary axis, and this cable has no internal damping, BA = 0: an undamped
hanging line grows without bound under RK2 at any dtM we tried), at dtM = 2.5 ms x 40 / N
(the same Courant number as the 40-segment setting).

MoorDyn starts from rest (its own static solve, the drogue hanging) and is brought to the tow
by a spin-up that is not timed with the loop: the tow point accelerates from 0 to 150 m/s
over 30 s (half-cosine) and flies straight for 40 s more. towflight starts at its discrete
equilibrium, which it computes (that cost is inside its loop figure). The tow point is given
to MoorDyn every 0.02 s (position and velocity of the analytic path).

Printed: per resolution, the median wall time of the time loop in this process (alternating
the two codes), the whole process (start, imports, set-up, run, writing the tensions), their
ratios, and the agreement of the aircraft-end tension over the manoeuvre.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CASE = HERE / "vs_moordyn.toml"
SPEED = 150.0
TURN_RATE = 0.0748
TURN_START, TURN_ENTRY = 10.0, 5.0
DURATION = 150.0
COUPLING_DT = 0.02
SPIN_UP_RAMP, SPIN_UP_HOLD = 30.0, 40.0
DEPTH = 5000.0  # MoorDyn's z is up from a water surface: fly 5 km "below" it

# the cable and drogue of the case (section 4 of the paper)
LENGTH, DIAMETER, MASS_PER_LENGTH, COMPLIANCE = 500.0, 0.002, 0.030, 1.516e-6
CD_NORMAL, CD_TANGENTIAL = 0.5, 0.01
DROGUE_MASS, DROGUE_DRAG_AREA = 31.0, 0.05
AIR_DENSITY, GRAVITY = 1.22, 9.81


# --- the tow point's path --------------------------------------------------------------------
def heading(t: np.ndarray) -> np.ndarray:
    """Heading (rad, to the right) of the half-cosine turn entry, then the steady turn."""
    tau = np.clip(t - TURN_START, 0.0, TURN_ENTRY)
    entry = 0.5 * TURN_RATE * (tau - TURN_ENTRY / math.pi * np.sin(math.pi * tau / TURN_ENTRY))
    return entry + TURN_RATE * np.maximum(t - TURN_START - TURN_ENTRY, 0.0)


def path(times: np.ndarray, fine: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (towflight's frame: x ahead, y right, z down) at ``times``."""
    from scipy.integrate import cumulative_simpson

    grid = np.arange(0.0, times[-1] + 2 * fine, fine)
    psi = heading(grid)
    x = cumulative_simpson(SPEED * np.cos(psi), x=grid, initial=0.0)
    y = cumulative_simpson(SPEED * np.sin(psi), x=grid, initial=0.0)
    position = np.column_stack([np.interp(times, grid, x), np.interp(times, grid, y), 0 * times])
    psi_t = heading(times)
    velocity = np.column_stack([SPEED * np.cos(psi_t), SPEED * np.sin(psi_t), 0 * times])
    return position, velocity


# --- MoorDyn -------------------------------------------------------------------------------
def moordyn_input(segments: int, dtm: float) -> str:
    """MoorDyn v2 input: the cable from the drogue (point 2, free) to the tow point (1)."""
    ea = 1.0 / COMPLIANCE
    return f"""--------------------- MoorDyn Input File ------------------------------------
towflight benchmark: a drogue towed on 500 m of the paper's cable, in air
---------------------- LINE TYPES ----------------------------------------------------------
TypeName   Diam    Mass/m     EA     BA/-zeta    EI    Cd     Ca     CdAx    CaAx
(name)     (m)     (kg/m)     (N)    (N-s/-)   (N-m^2) (-)    (-)    (-)     (-)
cable    {DIAMETER} {MASS_PER_LENGTH} {ea:.9g}  0.0   0.0  {CD_NORMAL}  0.0  {CD_TANGENTIAL}  0.0
---------------------- POINTS --------------------------------------------------------------
ID   Attachment  X       Y     Z      Mass   Volume  CdA    Ca
(#)   (word/ID)  (m)     (m)   (m)    (kg)   (m^3)   (m^2)  (-)
1     Coupled    0       0     {-DEPTH}   0    0     0      0
2     Free      -1       0     {-DEPTH - LENGTH}  {DROGUE_MASS}  0  {DROGUE_DRAG_AREA}  0
---------------------- LINES ---------------------------------------------------------------
ID   LineType   AttachA  AttachB  UnstrLen  NumSegs  LineOutputs
(#)   (name)     (ID)     (ID)      (m)       (-)      (-)
1     cable       2        1        {LENGTH}   {segments}   -
---------------------- OPTIONS -------------------------------------------------------------
0        writeLog
1        disableOutput
1        disableOutTime
{dtm}    dtM
RK4      tScheme
{GRAVITY}     g
{AIR_DENSITY}  rho
{4 * DEPTH}   WtrDpth
60.0     TmaxIC
---------------------- OUTPUTS -------------------------------------------------------------
FAIRTEN1
------------------------- END --------------------------------------------------------------
"""


def to_moordyn(vectors: np.ndarray) -> np.ndarray:
    """towflight's frame (z down, y right) to MoorDyn's (z up), below the 'surface'."""
    out = vectors * np.array([1.0, -1.0, -1.0])
    return out


def run_moordyn(segments: int, dtm: float, workdir: Path) -> dict:
    """Spin up, then fly the manoeuvre; returns times, aircraft-end tensions and timings."""
    import moordyn

    started = time.perf_counter()
    infile = workdir / f"tow-{segments}.txt"
    infile.write_text(moordyn_input(segments, dtm))
    system = moordyn.Create(str(infile))
    origin = np.array([0.0, 0.0, -DEPTH])
    moordyn.Init(system, list(origin), [0.0, 0.0, 0.0])
    line = moordyn.GetLine(system, 1)

    # spin-up (not part of the loop's figure): accelerate to the tow speed, fly straight
    spin_up = SPIN_UP_RAMP + SPIN_UP_HOLD
    n_spin = int(round(spin_up / COUPLING_DT))

    def spin_speed(t: float) -> float:
        return SPEED * 0.5 * (1.0 - math.cos(math.pi * min(t, SPIN_UP_RAMP) / SPIN_UP_RAMP))

    x_spin, t = 0.0, 0.0
    for _ in range(n_spin):
        v_new = spin_speed(t + COUPLING_DT)
        moordyn.Step(system, [x_spin, 0.0, -DEPTH], [spin_speed(t), 0.0, 0.0], t, COUPLING_DT)
        x_spin += 0.5 * (spin_speed(t) + v_new) * COUPLING_DT
        t += COUPLING_DT
    spin_up_time = time.perf_counter() - started

    # the manoeuvre: the analytic path, shifted to where the spin-up left the tow point
    steps = int(round(DURATION / COUPLING_DT))
    times = np.arange(steps + 1) * COUPLING_DT
    position, velocity = path(times)
    md_position = to_moordyn(position) + origin + np.array([x_spin, 0.0, 0.0])
    md_velocity = to_moordyn(velocity)
    every = int(round(0.1 / COUPLING_DT))
    tensions = [moordyn.GetLineFairTen(line)]
    loop_started = time.perf_counter()
    for k in range(steps):
        moordyn.Step(system, list(md_position[k]), list(md_velocity[k]), t, COUPLING_DT)
        t += COUPLING_DT
        if (k + 1) % every == 0:
            tensions.append(moordyn.GetLineFairTen(line))
    loop_time = time.perf_counter() - loop_started
    moordyn.Close(system)
    return {
        "time": times[::every],
        "tension": np.array(tensions),
        "loop": loop_time,
        "spin_up": spin_up_time,
    }


# --- towflight -----------------------------------------------------------------------------
def towflight_simulation(nodes: int):
    from towflight import assemble, scenario

    ratio = 1.15 ** (30.0 / (nodes - 1))  # the paper's mesh map at any node count
    sc = scenario.load(CASE, [f"cable.nodes={nodes}", f"cable.grading_ratio={ratio!r}"])
    return assemble.simulation(sc)


def run_towflight(nodes: int) -> dict:
    from towflight.simulation import simulate

    sim = towflight_simulation(nodes)
    started = time.perf_counter()
    outcome = simulate(sim)
    loop_time = time.perf_counter() - started
    times = np.array([r.time for r in outcome.records])
    tension = np.array([r.tension[-1] for r in outcome.records])
    return {
        "time": times,
        "tension": tension,
        "loop": loop_time,
        "status": outcome.status,
        "message": outcome.message,
    }


# --- whole processes -----------------------------------------------------------------------
def whole_towflight(nodes: int, out: Path) -> float:
    ratio = 1.15 ** (30.0 / (nodes - 1))
    command = [
        sys.executable, "-m", "towflight.cli", "run", str(CASE), "--out", str(out), "--quiet",
        "--set", f"cable.nodes={nodes}", "--set", f"cable.grading_ratio={ratio!r}",
    ]  # fmt: skip
    started = time.perf_counter()
    subprocess.run(command, check=False, capture_output=True)
    return time.perf_counter() - started


def whole_moordyn(segments: int, dtm: float, out: Path) -> float:
    command = [sys.executable, __file__, "--moordyn-process", str(segments), str(dtm), str(out)]
    started = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - started


def moordyn_process(segments: int, dtm: float, out: Path) -> None:
    """One MoorDyn run as a user's script would do it: set up, spin up, run, write CSV."""
    out.mkdir(parents=True, exist_ok=True)
    result = run_moordyn(segments, dtm, out)
    np.savetxt(
        out / "tension.csv",
        np.column_stack([result["time"], result["tension"]]),
        delimiter=",",
        header="time_s,tension_aircraft_end_N",
        comments="",
    )


# --- the table -----------------------------------------------------------------------------
def agreement(tf: dict, md: dict) -> float:
    """Largest |T_towflight - T_MoorDyn| over the run, relative to MoorDyn's mean tension."""
    n = min(len(tf["tension"]), len(md["tension"]))
    if n < 2:
        return float("nan")
    difference = np.abs(tf["tension"][:n] - md["tension"][:n])
    return float(np.max(difference) / np.mean(md["tension"][:n]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, nargs="+", default=[40, 80, 160])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--figure", type=Path, help="also draw the loop cost per simulated second (PNG)"
    )
    parser.add_argument("--json", type=Path, help="also write the rows as JSON")
    parser.add_argument(
        "--draw-from",
        type=Path,
        nargs="+",
        help="draw --figure from rows saved by --json (e.g. a 160-segment row run on its own)",
    )
    parser.add_argument("--moordyn-process", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.moordyn_process:
        segments, dtm, out = args.moordyn_process
        moordyn_process(int(segments), float(dtm), Path(out))
        return
    if args.draw_from:
        saved = [row for f in args.draw_from for row in json.loads(f.read_text())["rows"]]
        draw(sorted(saved, key=lambda row: row["segments"]), args.figure or Path("vs_moordyn.png"))
        return

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    load_start = os.getloadavg()[0]
    print(f"load average at start: {load_start:.2f}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for segments in args.segments:
            nodes = 31 if segments == 40 else segments + 1
            dtm = 0.0025 * 40 / segments
            tf_loops, md_loops, tf_whole, md_whole = [], [], [], []
            tf = md = None
            for r in range(args.repeats):
                # alternate the two codes so that a change in the machine's load hits both
                md = run_moordyn(segments, dtm, work)
                tf = run_towflight(nodes)
                md_loops.append(md["loop"])
                tf_loops.append(tf["loop"])
                md_whole.append(whole_moordyn(segments, dtm, work / f"md-{segments}-{r}"))
                tf_whole.append(whole_towflight(nodes, work / f"tf-{segments}-{r}"))
            row = {
                "segments": segments,
                "nodes": nodes,
                "dtm_ms": dtm * 1e3,
                "tf_loop": float(np.median(tf_loops)),
                "md_loop": float(np.median(md_loops)),
                "tf_whole": float(np.median(tf_whole)),
                "md_whole": float(np.median(md_whole)),
                "md_spin_up": md["spin_up"],
                "status": tf["status"],
                "message": tf["message"],
                "agreement": agreement(tf, md),
            }
            rows.append(row)
            print(
                f"  {segments} segments: towflight loop {row['tf_loop']:.3f} s "
                f"({tf['status']}), MoorDyn loop {row['md_loop']:.3f} s"
            )
    print()
    print(
        "| MoorDyn segments (dtM) | towflight nodes | time loop: towflight | MoorDyn | ratio |"
        " whole process: towflight | MoorDyn | ratio | max tension difference |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        print(
            f"| {row['segments']} ({row['dtm_ms']:.3g} ms) | {row['nodes']} | {row['tf_loop']:.3f} s | "
            f"{row['md_loop']:.3f} s | {row['tf_loop'] / row['md_loop']:.2f} | {row['tf_whole']:.3f} s | "
            f"{row['md_whole']:.3f} s | {row['tf_whole'] / row['md_whole']:.2f} | {100 * row['agreement']:.2f} % |"
        )
    for row in rows:
        if row["status"] != "completed":
            print(f"towflight at {row['nodes']} nodes: {row['status']}: {row['message']}")
    print(
        f"MoorDyn's spin-up (untimed in its loop figure): {rows[-1]['md_spin_up']:.2f} s at "
        f"{rows[-1]['segments']} segments"
    )
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps({"load_start": load_start, "rows": rows}, indent=1))
    if args.figure:
        draw(rows, args.figure)


def draw(rows: list[dict], path: Path) -> None:
    """Loop wall time per simulated second against the node count, both codes (log-log)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    ax.loglog(
        [r["nodes"] for r in rows], [r["tf_loop"] / DURATION for r in rows], "o-",
        label="towflight (implicit box scheme, dt = 0.1 s)",
    )  # fmt: skip
    ax.loglog(
        [r["segments"] + 1 for r in rows], [r["md_loop"] / DURATION for r in rows], "s--",
        label="MoorDyn v2 (lumped mass, RK4, dtM = 2.5 ms x 40/N)",
    )  # fmt: skip
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.text(rows[0]["nodes"], 1.1, "real time", color="0.4", fontsize=8)
    ax.set_xlabel("nodes")
    ax.set_ylabel("wall s per simulated s (time loop)")
    ax.set_title(f"{platform.machine()}, {os.cpu_count()} cores shared, 150 s drogue turn")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
