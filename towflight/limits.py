"""Sizes a run can hold, checked before any computation (each refusal says the limit).

- the mesh: the elements grow by ``grading_ratio`` from the body end; beyond a ratio of
  ``MAX_ELEMENT_SPAN`` between the last and the first element the first element is lost in
  the rounding of the arc lengths (and r^(n-1) overflows a double long before 1e308);
- memory: the per-step solve holds the banded Jacobian, its LU and their work arrays, about
  ``BYTES_PER_NODE`` bytes per node; the run must fit in half the memory available now;
- steps: at most ``MAX_STEPS`` (an exact step count, and some days of computing);
- disk: the results (timeseries.csv rows and the per-node chunks) must fit in the free space
  of the results folder's file system.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import Any

from towflight.errors import ScenarioError

MAX_ELEMENT_SPAN = 1e10
MAX_STEPS = 10**9
#: measured order: unknowns 6 per node, band storage 2 kl + ku + 1 rows of ~20, Jacobian
#: and LU and a finite-difference copy, and the step's temporaries
BYTES_PER_NODE = 16_000
#: a timeseries.csv row of the widest run (JSBSim and module outputs), bytes
ROW_BYTES = 700
#: per-node float64 values a level writes to the chunks (results.records.VALUES_PER_NODE)
NODE_BYTES = 13 * 8


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable), or the physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 2**40


def step_count(sc: dict[str, Any]) -> int:
    ratio = sc["duration_s"] / sc["dt_s"]
    if not math.isfinite(ratio) or ratio > MAX_STEPS:
        raise ScenarioError(
            f"duration_s / dt_s = {ratio:.3g} steps: at most {MAX_STEPS:.0e} steps are allowed; "
            "a longer dt_s or a shorter duration_s"
        )
    return max(int(round(ratio)), 1)


def nodes_for_length(length: float, nodes: int, ratio: float, initial_length: float) -> int:
    """Nodes of the graded mesh (first element fixed by the initial mesh) at ``length``."""
    elements = nodes - 1
    if ratio == 1.0:
        first = initial_length / elements
        return int(math.ceil(length / first)) + 1
    first = initial_length * (ratio - 1.0) / (ratio**elements - 1.0)
    return int(math.ceil(math.log1p(length * (ratio - 1.0) / first) / math.log(ratio))) + 1


def longest_cable(sc: dict[str, Any]) -> float:
    """The longest unstretched length the winch schedule reaches (at its breakpoints and
    ends: an estimate for sizes, not the exact check of assemble.check_cable_length)."""
    from towflight.scenario import schedule

    payout = schedule(sc["tow"]["payout_speed_m_s"])
    duration = sc["duration_s"]
    times = [0.0, duration, *[t for t in payout.breakpoints if 0.0 < t < duration]]
    return sc["cable"]["length_m"] + max(payout.integral(0.0, t) for t in times)


def check_sizes(sc: dict[str, Any]) -> None:
    """Refuse a validated scenario the machine cannot hold (ScenarioError says the limit)."""
    c = sc["cable"]
    nodes, ratio = c["nodes"], c["grading_ratio"]
    if ratio > 1.0:
        max_nodes = int(math.log(MAX_ELEMENT_SPAN) / math.log(ratio)) + 1
        if nodes > max_nodes:
            raise ScenarioError(
                f"[cable] nodes = {nodes} with grading_ratio = {ratio}: the last element would be "
                f"{ratio:.3g}^{nodes - 1} times the first; at most {max_nodes} nodes at this "
                f"ratio (a span of {MAX_ELEMENT_SPAN:.0e}), or a ratio closer to 1"
            )
    step_count(sc)
    most = max(nodes, nodes_for_length(longest_cable(sc), nodes, ratio, c["length_m"]))
    budget = available_memory() // 2
    if most * BYTES_PER_NODE > budget:
        raise ScenarioError(
            f"[cable] nodes: the run reaches about {most} nodes, which needs about "
            f"{most * BYTES_PER_NODE / 1e9:.1f} GB; this machine can give it "
            f"{budget / 1e9:.1f} GB (at most about {budget // BYTES_PER_NODE} nodes)"
        )


def output_bytes(sc: dict[str, Any]) -> int:
    """About how many bytes the run's results take on disk."""
    c = sc["cable"]
    levels = step_count(sc) // max(int(round(sc["output_dt_s"] / sc["dt_s"])), 1) + 2
    most = max(
        c["nodes"],
        nodes_for_length(longest_cable(sc), c["nodes"], c["grading_ratio"], c["length_m"]),
    )
    return levels * (ROW_BYTES + most * NODE_BYTES)


def check_disk(sc: dict[str, Any], out: Path) -> None:
    """Refuse a run whose results would not fit on the results folder's file system."""
    probe = Path(out)
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    free = shutil.disk_usage(probe).free
    need = output_bytes(sc)
    if need > free:
        raise ScenarioError(
            f"--out {out}: the results would take about {need / 1e9:.1f} GB and the disk has "
            f"{free / 1e9:.1f} GB free; a longer output_dt_s, fewer nodes or a shorter run"
        )
