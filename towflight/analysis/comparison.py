"""One scenario three ways: prescribed path, coupled (JSBSim) flight, and a replay of the flight.

``compare(scenario, out_dir)`` runs a validated scenario in the modes of ``analysis/runs.py``
(``prescribed``, ``jsbsim``, ``replay``) and writes each as a normal results folder
(``out_dir/prescribed``, ``out_dir/jsbsim``, ``out_dir/replay``). The replay feeds the cable
exactly the path the coupled run fed it, so it reproduces the coupled run to solver tolerance
(the cable sees the aircraft only through its path): the force feedback reaches the cable only
through the path it changes. What it does is measured against the same manoeuvre flown without
the tow force (the untowed flight): to the aircraft (speed, throttle, path; see
``metrics.ThrottleCost``) and, through the path it changes, to the cable: a fourth run,
``out_dir/replay-untowed``, replays the untowed flight, so

- prescribed vs replay-untowed: the effect of flying the path (roll-in, autopilot) alone;
- replay-untowed vs jsbsim: the effect of the force feedback.

It then writes into ``out_dir`` (``analysis/report.py``, ``analysis/figures.py``):

- ``comparison.csv``: one row per (change of the commanded turn or climb rate, mode) and one
  row per mode for the whole run: tension ripple, peak tensions at both ends, path differences,
  throttle;
- ``comparison.md``: the same as tables, with the definitions;
- ``untowed_flight.csv``: the flight without the tow force (time, position, velocity,
  airspeed, throttle);
- figures (PNG): aircraft-end tension of every run, a zoom on each change, the paths
  from above with their differences, the coupled flight's throttle and airspeed.

The measures (tension ripple after a change, peaks, path distances) are ``analysis/metrics/``';
with ``staggering`` the staggering study (``analysis/staggering.py``) runs too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from towflight.analysis import figures, report
from towflight.analysis.changes import Change, command_changes
from towflight.analysis.metrics import (
    ThrottleCost,
    WindowMetrics,
    horizontal_distance,
    max_abs_difference,
    max_or_nan,
    path_to_path_distance,
    throttle_cost,
)
from towflight.analysis.runs import (
    UNTOWED_REPLAY,
    ModeRun,
    consistent_scenario,
    fly_untowed,
    mode_scenario,
    run_mode,
)
from towflight.analysis.staggering import StaggeringResult, staggering_error
from towflight.analysis.study_rows import StudyResult, change_window, whole_run_window


@dataclass(frozen=True)
class ComparisonRow:
    """One row of comparison.csv (NaN where a measure does not apply)."""

    scope: str  # "change" or "run"
    change_time: float
    change: str
    mode: str
    status: str
    metrics: WindowMetrics
    aircraft_distance_same_time_max: float = math.nan
    body_distance_same_time_max: float = math.nan
    aircraft_path_to_path_max: float = math.nan
    body_path_to_path_max: float = math.nan
    mean_throttle: float = math.nan
    mean_throttle_untowed: float = math.nan
    throttle_cost: float = math.nan


@dataclass
class ComparisonResult(StudyResult):
    """What ``compare`` computed and wrote (``row(mode, change_time)`` finds a row).

    Attributes:
        scenario_name: the scenario's name.
        out_dir: the folder holding the three results folders and the comparison files.
        runs: the runs by mode ("prescribed", "jsbsim", "replay" and, when the coupled run
            flew, "replay-untowed").
        changes: the changes of the commanded turn and climb rates.
        rows: the rows of comparison.csv, in its order.
        throttle: the tow's throttle cost (None if the coupled run did not start).
        replay_tension_difference_max: largest |T_replay - T_jsbsim| at the aircraft end, N
            (the replay reproduces the coupled cable: this is solver tolerance).
        feedback_tension_difference_max: largest |T_replay-untowed - T_jsbsim| at the
            aircraft end, N: what the force feedback does to the tension.
        staggering: the staggering study, if it was asked for.
        files: the files written into ``out_dir``.
    """

    scenario_name: str
    out_dir: Path
    runs: dict[str, ModeRun]
    changes: list[Change]
    rows: list[ComparisonRow]
    throttle: ThrottleCost | None
    replay_tension_difference_max: float
    files: list[Path]
    feedback_tension_difference_max: float = math.nan
    staggering: StaggeringResult | None = None

    LABEL: ClassVar[str] = "mode"


def compare(
    scenario: dict[str, Any],
    out_dir: Path | str,
    quiet: bool = True,
    staggering: bool = False,
) -> ComparisonResult:
    """Run a validated scenario prescribed, coupled and replayed; write the comparison.

    ``out_dir`` receives the results folders ``prescribed``, ``jsbsim`` and ``replay`` and
    comparison.csv, comparison.md, untowed_flight.csv and the figures. A run that fails
    part-way is compared over what it computed (its status is in the tables); the replay
    covers what the coupled run recorded. With ``staggering``, ``staggering_error`` is run
    too (in ``out_dir/staggering``; about five times the cost) and reported in comparison.md
    and staggering.csv. Raises ``ScenarioError`` for a scenario the simulation cannot be
    built from.
    """
    scenario = consistent_scenario(scenario)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs: dict[str, ModeRun] = {}
    for mode in ("prescribed", "jsbsim"):
        runs[mode] = run_mode(mode_scenario(scenario, mode), mode, out_dir, quiet)
    flown = runs["jsbsim"].columns
    runs["replay"] = _replay_the_flight(scenario, runs["jsbsim"], out_dir, quiet)

    throttle: ThrottleCost | None = None
    untowed: dict[str, np.ndarray] = {}
    files = [out_dir / "comparison.csv", out_dir / "comparison.md"]
    if flown and "aircraft_throttle" in flown:
        untowed, trim_untowed = fly_untowed(scenario)
        files.append(out_dir / "untowed_flight.csv")
        report.write_columns(files[-1], untowed)
        runs[UNTOWED_REPLAY] = run_mode(
            mode_scenario(scenario, "replay", files[-1]), UNTOWED_REPLAY, out_dir, quiet
        )
        throttle = throttle_cost(flown, untowed, runs["jsbsim"].trim_throttle, trim_untowed)

    # a change at or after the run's end has no window to measure
    changes = [c for c in command_changes(scenario) if c.time < scenario["duration_s"]]
    rows = _rows(runs, changes, throttle)
    replay_difference = feedback_difference = math.nan
    if runs["replay"].columns and flown:
        replay_difference = max_abs_difference(
            runs["replay"].columns, flown, "tension_aircraft_end_N"
        )
    if UNTOWED_REPLAY in runs and runs[UNTOWED_REPLAY].columns and flown:
        feedback_difference = max_abs_difference(
            runs[UNTOWED_REPLAY].columns, flown, "tension_aircraft_end_N"
        )

    report.write_comparison_csv(files[0], rows)
    result = ComparisonResult(
        scenario["name"],
        out_dir,
        runs,
        changes,
        rows,
        throttle,
        replay_difference,
        files,
        feedback_tension_difference_max=feedback_difference,
    )
    files.extend(figures.write_figures(result, untowed))
    text = report.comparison_markdown(result)
    if staggering:
        result.staggering = staggering_error(scenario, out_dir / "staggering", quiet)
        files.append(out_dir / "staggering.csv")
        report.write_staggering_csv(files[-1], result.staggering)
        text += "\n" + report.staggering_markdown(result.staggering)
    files[1].write_text(text, encoding="utf-8")
    return result


def _replay_the_flight(
    scenario: dict[str, Any], coupled: ModeRun, out_dir: Path, quiet: bool
) -> ModeRun:
    """The replay of the coupled run's recorded path (as far as it got)."""
    flown = coupled.columns
    if not flown or flown["time_s"].size < 2:
        return ModeRun(
            "replay",
            out_dir / "replay",
            "skipped",
            "the coupled run recorded no flight to replay",
            0.0,
            0,
        )
    replay_sc = mode_scenario(scenario, "replay", coupled.out_dir / "timeseries.csv")
    # a coupled run that stopped early is replayed as far as it got
    dt = replay_sc["dt_s"]
    replay_sc["duration_s"] = min(
        replay_sc["duration_s"], round(float(flown["time_s"][-1]) / dt) * dt
    )
    return run_mode(replay_sc, "replay", out_dir, quiet)


def _rows(
    runs: dict[str, ModeRun], changes: Sequence[Change], throttle: ThrottleCost | None
) -> list[ComparisonRow]:
    """comparison.csv's rows: per change and mode, then per mode for the whole run."""
    rows = [
        ComparisonRow(
            "change", change.time, change.description, mode, run.status, change_window(run, change)
        )
        for change in changes
        for mode, run in runs.items()
    ]
    reference = runs["prescribed"].columns
    for mode, run in runs.items():
        same_time = {"aircraft": math.nan, "body": math.nan}
        as_paths = dict(same_time)
        if reference and run.columns:
            for point in same_time:
                distances = horizontal_distance(run.columns, reference, point)[1]
                same_time[point] = max_or_nan(distances)
                as_paths[point] = path_to_path_distance(run.columns, reference, point)
        towed = throttle if (mode == "jsbsim" and throttle is not None and run.columns) else None
        rows.append(
            ComparisonRow(
                "run",
                math.nan,
                "whole run",
                mode,
                run.status,
                whole_run_window(run),
                aircraft_distance_same_time_max=same_time["aircraft"],
                body_distance_same_time_max=same_time["body"],
                aircraft_path_to_path_max=as_paths["aircraft"],
                body_path_to_path_max=as_paths["body"],
                mean_throttle=towed.mean_towed if towed else math.nan,
                mean_throttle_untowed=towed.mean_untowed if towed else math.nan,
                throttle_cost=towed.cost if towed else math.nan,
            )
        )
    return rows
