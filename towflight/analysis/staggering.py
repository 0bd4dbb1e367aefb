"""The staggering error of the co-simulation, measured by refining the time step.

``staggering_error(scenario, out_dir)`` runs the scenario coupled at dt, dt/2 and dt/4,
prescribed at dt and dt/2, and the dt/4 flight replayed at dt (see ``StaggeringResult`` for
what is measured); ``analysis/report.py`` writes it as staggering.csv and a markdown section.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from towflight.analysis.changes import command_changes
from towflight.analysis.metrics import max_abs_difference, tow_point_path_change, window_metrics
from towflight.analysis.runs import ModeRun, consistent_scenario, mode_scenario, run_mode
from towflight.errors import TowflightError


class StaggeringRunError(TowflightError):
    """A run of the staggering study (at dt, dt/2 or dt/4) did not complete."""


@dataclass
class StaggeringResult:
    """The co-simulation's staggering error, measured by refining the time step.

    The tow point is advanced over each cable step with the cable force of the previous
    step, held constant (staggered, zero-order hold). A prescribed path ignores the force, so
    its path has no such error; a flown path has one of order dt. It is measured from coupled
    runs at dt, dt/2 and dt/4:

    - the flown path itself: the largest distance between the tow points at dt and dt/2
      (``path_change_half``) and at dt/2 and dt/4 (``path_change_quarter``); their ratio gives
      the observed order, and the error of the dt path is extrapolated from it
      (``path_error``, Richardson);
    - the cable at the same dt: a replay at dt of the dt/4 flight against the coupled run at
      dt differs only in the path the cable is fed, so its tension difference
      (``tension_change``) is what the staggering does to the tension at dt (less the dt/4
      path's own, smaller, staggering: ``tension_error`` extrapolates with the observed order);
    - against the cable's own time-step error (``cable_dt_change``: prescribed runs at dt and
      dt/2) and the effect the comparison is about (``mode_difference``: the largest
      |T_prescribed - T_coupled| at the aircraft end).

    Attributes:
        dt: the scenario's time step, s.
        path_change_half, path_change_quarter: m (3-D distance, at the dt grid's times).
        observed_order: log2(path_change_half / path_change_quarter).
        path_error: extrapolated error of the dt flight's tow-point path, m.
        tension_change: largest |T_coupled(dt) - T_replay(dt; dt/4 flight)|, aircraft end, N.
        tension_error: ``tension_change`` extrapolated to an exact path, N.
        cable_dt_change: largest |T_prescribed(dt) - T_prescribed(dt/2)|, aircraft end, N.
        mode_difference: largest |T_prescribed(dt) - T_coupled(dt)|, aircraft end, N.
        ripple_change: per change time, |ripple(coupled, dt) - ripple(replay of dt/4, dt)|, N.
        throttle_change: |mean throttle at dt - at dt/4|.
        scenario_name: the scenario's name.
    """

    dt: float
    path_change_half: float
    path_change_quarter: float
    observed_order: float
    path_error: float
    tension_change: float
    tension_error: float
    cable_dt_change: float
    mode_difference: float
    ripple_change: dict[float, float]
    throttle_change: float
    scenario_name: str = ""


def staggering_error(
    scenario: dict[str, Any], out_dir: Path | str, quiet: bool = True
) -> StaggeringResult:
    """Measure the staggering error of the coupled run by halving dt (see StaggeringResult).

    Writes the runs as results folders under ``out_dir`` (``jsbsim-dt``, ``jsbsim-dt2``,
    ``jsbsim-dt4``, ``prescribed-dt``, ``prescribed-dt2``, ``replay-dt4-at-dt``). Raises
    ``StaggeringRunError`` if one of them does not complete.
    """
    scenario = consistent_scenario(scenario)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    dt = scenario["dt_s"]

    def run(mode: str, step: float, label: str, replay: Path | None = None) -> ModeRun:
        sc = mode_scenario(scenario, mode, replay)
        sc["dt_s"] = step
        result = run_mode(sc, label, out_dir, quiet)
        if result.status != "completed":
            raise StaggeringRunError(f"staggering study: the {label} run failed: {result.message}")
        return result

    coupled = {k: run("jsbsim", dt / k, f"jsbsim-dt{k if k > 1 else ''}") for k in (1, 2, 4)}
    prescribed = {
        k: run("prescribed", dt / k, f"prescribed-dt{k if k > 1 else ''}") for k in (1, 2)
    }
    replay = run("replay", dt, "replay-dt4-at-dt", coupled[4].out_dir / "timeseries.csv")

    half = tow_point_path_change(coupled[1].columns, coupled[2].columns)
    quarter = tow_point_path_change(coupled[2].columns, coupled[4].columns)
    order = math.log2(half / quarter) if half > 0 and quarter > 0 else math.nan
    # Richardson: e(dt) = d(dt, dt/2) 2^p / (2^p - 1); first order (p = 1) if p is unclear
    p = order if math.isfinite(order) and order > 0.25 else 1.0
    factor = 2.0**p / (2.0**p - 1.0)
    # the dt/4 path still carries (1/4)^p of the dt error: tension_change = (1 - 4^-p) e
    tension = "tension_aircraft_end_N"
    tension_change = max_abs_difference(coupled[1].columns, replay.columns, tension)
    ripple_change = {}
    for change in command_changes(scenario):
        if change.time >= scenario["duration_s"]:
            continue
        a = window_metrics(coupled[1].columns, change.time).ripple_rms
        b = window_metrics(replay.columns, change.time).ripple_rms
        ripple_change[change.time] = abs(a - b)
    return StaggeringResult(
        dt=dt,
        path_change_half=half,
        path_change_quarter=quarter,
        observed_order=order,
        path_error=half * factor,
        tension_change=tension_change,
        tension_error=tension_change / (1.0 - 4.0**-p),
        cable_dt_change=max_abs_difference(
            prescribed[1].columns, prescribed[2].columns, "tension_aircraft_end_N"
        ),
        mode_difference=max_abs_difference(
            prescribed[1].columns, coupled[1].columns, "tension_aircraft_end_N"
        ),
        ripple_change=ripple_change,
        throttle_change=abs(
            float(np.mean(coupled[1].columns["aircraft_throttle"]))
            - float(np.mean(coupled[4].columns["aircraft_throttle"]))
        ),
        scenario_name=scenario["name"],
    )
