"""Where a step's solve goes at a large mesh: its parts timed one by one on a real step.

    python benchmarks/solve_parts.py                  # 1000 nodes
    python benchmarks/solve_parts.py --nodes 300 2000 --repeats 200

Runs benchmarks/scaling.py's case (the turn entered over 1 s-3 s) for 10 s, keeps the system
of the first Jacobian rebuild after 4 s (the residual function, the iterate, its residual
and the difference scales) and times, each as the median of ``--repeats`` calls (wall and
CPU, microseconds): the step's Jacobian (``banded_jacobian``: the cells' differences and the
boundary rows), its LU (``BandedLU``), one banded solve (on the narrowed factors and on the
whole band), one residual, the product-form inverse with two kept terms, and one Broyden
update; and two steps' whole solves, repeated from their start (the first after 4 s that
rebuilds the Jacobian, and the first that does not; the solver's state put back before each
repeat, off the clock), and a refresh as the solver makes it (the Jacobian and its LU in the
retiring factors' storage). Then the scaling case's
solve counts (iterations and Jacobians a step), the wall time of its steps after 4 s split
into the solve, the record and the rest (the step's Python, the tow point, the history), and
the floor of the scheme's step: one compiled residual and one banded solve in place, the
least an iteration costs, and a step's least (the residual of its guess and one iteration).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import scaling  # noqa: E402

from towflight.numerics import broyden, broyden_kernel  # noqa: E402
from towflight.numerics.banded import BandedLU  # noqa: E402
from towflight.numerics.banded_kernels import band_solve, band_solve_in_place  # noqa: E402
from towflight.simulation import drogue_step, loop  # noqa: E402


def capture(nodes: int) -> dict:
    """The system of the first Jacobian rebuild after 4 s of the scaling case."""
    kept: dict = {}
    counts = {"solves": 0, "iterations": 0, "jacobians": 0}
    clocks = {"step": 0.0, "solve": 0.0, "record": 0.0, "capture": 0.0, "steps": 0}
    original_refresh = broyden.QuasiNewtonSolver._refresh
    original_solve = broyden.QuasiNewtonSolver.solve
    original_step, original_record = loop.Run._step, loop.Run._record

    def step(self, n):  # noqa: ANN001, ANN202
        started, captured = time.perf_counter(), clocks["capture"]
        original_step(self, n)
        if counts["solves"] >= 40:  # after 4 s, as the parts below
            clocks["step"] += time.perf_counter() - started - (clocks["capture"] - captured)
            clocks["steps"] += 1

    def record(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        started = time.perf_counter()
        result = original_record(self, *args, **kwargs)
        if counts["solves"] >= 40:
            clocks["record"] += time.perf_counter() - started
        return result

    def refresh(self, fun, x, f):  # noqa: ANN001, ANN202
        if counts["solves"] >= 40 and "fun" not in kept:
            kept.update(fun=fun, x=x.copy(), f=f.copy(), scales=self.unknown_scales.copy())
            kept["row_scales"] = np.ascontiguousarray(self.row_scales, dtype=float)
            kept["pattern"] = self.pattern
            kept["refresh_after"] = self.options.refresh_after
        return original_refresh(self, fun, x, f)

    def solve(self, fun, x0, method=None):  # noqa: ANN001, ANN202
        kept_at = time.perf_counter()
        start = (self, fun, np.array(x0, dtype=float), method, self.save_state())
        started = time.perf_counter()
        clocks["capture"] += started - kept_at  # this benchmark's own, off the step's
        result = original_solve(self, fun, x0, method)
        if counts["solves"] >= 40:
            clocks["solve"] += time.perf_counter() - started
        # two steps' solves, to be repeated: one that rebuilds the Jacobian, one that does not
        key = "refreshing" if result[1].jacobians else "quasi-Newton"
        if counts["solves"] >= 40 and key not in kept:
            kept[key] = start
        counts["solves"] += 1
        counts["iterations"] += result[1].iterations
        counts["jacobians"] += result[1].jacobians
        return result

    broyden.QuasiNewtonSolver._refresh = refresh
    broyden.QuasiNewtonSolver.solve = solve
    loop.Run._step, loop.Run._record = step, record
    try:
        scaling.run(nodes, 10.0)
    finally:
        broyden.QuasiNewtonSolver._refresh = original_refresh
        broyden.QuasiNewtonSolver.solve = original_solve
        loop.Run._step, loop.Run._record = original_step, original_record
    kept["counts"] = counts
    kept["clocks"] = clocks
    if "fun" not in kept or "quasi-Newton" not in kept:
        raise SystemExit(f"{nodes} nodes: no Jacobian rebuild, or no step without one, after 4 s")
    return kept


def timed(call, repeats: int, setup=None) -> tuple[float, float]:  # noqa: ANN001
    """(median wall us, median CPU us) of ``call()``, ``setup()`` (if any) before each call
    and off the clocks."""
    walls, cpus = [], []
    for _ in range(repeats):
        if setup is not None:
            setup()
        w, c = time.perf_counter(), time.process_time()
        call()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - w)
    return 1e6 * float(np.median(walls)), 1e6 * float(np.median(cpus))


def parts(nodes: int, repeats: int) -> None:
    kept = capture(nodes)
    fun, x, f, scales = kept["fun"], kept["x"], kept["f"], kept["scales"]
    pattern = kept["pattern"]
    kl, ku = pattern.kl, pattern.ku
    ab = fun.banded_jacobian(x, f, scales)
    lu = BandedLU(ab, kl, ku)
    narrow = lu.narrow
    n = x.shape[0]
    rng = np.random.default_rng(0)
    capacity = kept["refresh_after"]
    terms = rng.standard_normal((2, capacity, n)) * 1e-3
    out = np.empty(n)
    z = f.copy()

    def evaluate() -> None:
        out[:] = fun(x)

    step_stats = {}

    def restore(key: str) -> None:
        solver, _, _, _, state = kept[key]
        solver.restore_state(state)  # off the clock: it copies and narrows the factors

    def whole_solve(key: str) -> None:
        solver, step_fun, x0, method, _ = kept[key]
        step_stats[key] = solver.solve(step_fun, x0, method)[1]

    # a refresh as the solver makes it: the Jacobian into the retiring factors' storage,
    # factored there, narrowed into the retiring narrowed storage (QuasiNewtonSolver._refresh)
    storage, narrowed = np.array(lu.lu, order="F"), np.array(narrow[0], order="F")

    def refresh() -> None:
        fun.banded_jacobian(x, f, scales, storage)
        BandedLU(storage, kl, ku, overwrite=True, narrow=narrowed)

    rows = [
        (
            "a step's solve, quasi-Newton",
            lambda: whole_solve("quasi-Newton"),
            lambda: restore("quasi-Newton"),
        ),
        (
            "a step's solve, with a Jacobian",
            lambda: whole_solve("refreshing"),
            lambda: restore("refreshing"),
        ),
        ("a refresh (Jacobian and LU in place)", refresh),
        ("Jacobian (cells + boundary)", lambda: fun.banded_jacobian(x, f, scales)),
        ("LU (BandedLU, copying)", lambda: BandedLU(ab, kl, ku)),
        ("banded solve (narrowed)", lambda: band_solve(*narrow, f)),
        ("banded solve (whole band)", lambda: band_solve(lu.lu, lu.piv, kl, ku, f)),
        ("H v, 2 kept terms", lambda: broyden_kernel.apply_inverse(*narrow, terms, 2, f)),
        (
            "Broyden update (2 terms)",
            lambda: broyden_kernel.broyden_update(*narrow, terms, 2, f * 1e-3, f, z, 1e-12, out),
        ),
        ("residual (Python wrapper)", evaluate),
    ]
    print(f"{nodes} nodes, {n} unknowns, kl = {kl}, ku = {ku}; load {os.getloadavg()[0]:.2f}")
    for name, call, *setup in rows:
        for prepare in setup:
            prepare()
        call()
        wall, cpu = timed(call, repeats, *setup)
        print(f"  {name:<32}{wall:>10.1f} us wall{cpu:>10.1f} us CPU")
    for key, stats in step_stats.items():
        print(f"  the {key} step: {stats.iterations} iterations, {stats.jacobians} Jacobians")
    c = kept["counts"]
    print(
        f"  solves {c['solves']}: {c['iterations'] / c['solves']:.2f} iterations, "
        f"{c['jacobians'] / c['solves']:.2f} Jacobians a step"
    )
    k = kept["clocks"]
    per_step = 1e3 / max(k["steps"], 1)
    print(
        f"  the steps after 4 s (wall, a step): {per_step * k['step']:.3f} ms, of which the "
        f"solve {per_step * k['solve']:.3f} ms, the record {per_step * k['record']:.3f} ms, "
        f"the rest {per_step * (k['step'] - k['solve'] - k['record']):.3f} ms"
    )
    # the floor as the compiled solve pays it: the residual in place (the drogue's step,
    # simulation/drogue_step.py) and a substitution in place
    (arrays,) = [
        c.cell_contents
        for c in fun.compiled_driver.__closure__
        if isinstance(c.cell_contents, tuple)
    ]
    b = np.empty(n)

    def residual_in_place() -> None:
        drogue_step.drogue_step_residual(x, *arrays, out)

    def iteration_floor() -> None:
        residual_in_place()
        b[:] = f
        band_solve_in_place(*narrow, b)

    floor, residual = timed(iteration_floor, repeats)[0], timed(residual_in_place, repeats)[0]
    print(
        f"  the floor: one compiled residual {residual:.1f} us, with one banded solve "
        f"{floor:.1f} us; a step's least (its guess's residual, one iteration) "
        f"{floor + residual:.1f} us"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--nodes", type=int, nargs="+", default=[1000])
    parser.add_argument("--repeats", type=int, default=100)
    args = parser.parse_args()
    scaling.run(31, 3.0)  # imports, compiled kernels' load (the Jacobian's with the turn)
    drogue_step  # noqa: B018 (imported for its compiled kernels' load)
    for nodes in args.nodes:
        parts(nodes, args.repeats)


if __name__ == "__main__":
    main()
