"""One manoeuvre with several winch models: ``towflight compare SCENARIO --winch a,b,...``.

As ``analysis/comparison.py`` compares tow-point drivers, this runs a validated scenario once
per winch model (``[winch] model``: schedule, motor, constant_tension), each in the
scenario's own tow-point mode, and writes each as a normal results folder ``out_dir/<label>``.
A model may carry its own winch keys, ``motor:max_jerk_m_s3=1`` (label
``motor-max_jerk_m_s3=1``), so that one model can be compared with itself under two settings.

It then writes into ``out_dir``:

- ``winch_comparison.csv``: one row per (change, model) and one per model for the whole run;
  the changes are the payout command's corners and the turn and climb changes
  (``changes.winch_changes``); the measures are ``metrics.window_metrics``' (tension ripple
  against the 5 s and 1 s centred means, peaks), the peak-to-peak of the 1 s ripple, and for
  the whole run the winch's own: paid-out length, u_c range, largest drum speed and motor
  torque, time slipping, at the torque limit and at the speed limit;
- ``winch_comparison.md``: the same as tables, with the definitions;
- figures (``analysis/winch_figures.py``): the aircraft-end tension of every model, a zoom on
  each change, and the winch's state (u_c, cable length, drum speed, motor torque).
"""

from __future__ import annotations

import copy
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from towflight import scenario as scenario_io
from towflight.analysis.changes import Change, winch_changes
from towflight.analysis.metrics import (
    FAST_AVERAGE_WIDTH_S,
    NO_WINDOW,
    RIPPLE_WINDOW_S,
    TIME_EPS,
    WindowMetrics,
    centred_moving_average,
)
from towflight.analysis.report import _fmt, _table, csv_value
from towflight.analysis.runs import ModeRun, run_mode
from towflight.analysis.study_rows import StudyResult, change_window, whole_run_window
from towflight.errors import ScenarioError

WINCH_MODELS = scenario_io.SECTIONS["winch"]["model"].choices


@dataclass(frozen=True)
class WinchVariant:
    """One model of the comparison: the [winch] model and the keys it sets for itself."""

    model: str
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """The results folder's name and the tables' name: ``motor-max_jerk_m_s3=1``."""
        return "-".join([self.model, *(f"{k}={v:g}" for k, v in self.settings.items())])


def parse_winch_models(text: str) -> list[WinchVariant]:
    """``schedule,motor,motor:max_jerk_m_s3=1`` -> the variants; ScenarioError naming what
    is wrong (an unknown model or key, a value that is not a number, a repeated label)."""
    variants: list[WinchVariant] = []
    keys = scenario_io.SECTIONS["winch"]
    for entry in [e.strip() for e in text.split(",") if e.strip()]:
        model, *pairs = entry.split(":")
        if model not in WINCH_MODELS:
            raise ScenarioError(
                f"--winch {entry!r}: unknown winch model {model!r}; allowed: "
                + ", ".join(WINCH_MODELS)
            )
        settings: dict[str, Any] = {}
        for pair in pairs:
            key, _, value = pair.partition("=")
            if key not in keys or key == "model" or keys[key].kind != "number":
                numeric = [k for k, f in keys.items() if f.kind == "number"]
                raise ScenarioError(
                    f"--winch {entry!r}: {key!r} is not a [winch] number key; allowed: "
                    + ", ".join(numeric)
                )
            try:
                settings[key] = float(value)
            except ValueError:
                raise ScenarioError(
                    f"--winch {entry!r}: {key} = {value!r} is not a number"
                ) from None
        variants.append(WinchVariant(model, settings))
    labels = [v.label for v in variants]
    if len(variants) < 2 or len(set(labels)) != len(labels):
        raise ScenarioError(
            f"--winch {text!r}: give two or more different winch models, e.g. schedule,motor"
        )
    return variants


def variant_scenario(scenario: dict[str, Any], variant: WinchVariant) -> dict[str, Any]:
    """A copy of ``scenario`` with the variant's winch (validated: its keys' ranges apply)."""
    sc = copy.deepcopy(scenario)
    sc["winch"] = {**sc["winch"], "model": variant.model, **variant.settings}
    return scenario_io.validate(sc)


@dataclass(frozen=True)
class WinchRow:
    """One row of winch_comparison.csv (NaN where a measure does not apply)."""

    scope: str  # "change" or "run"
    change_time: float
    change: str
    winch: str
    status: str
    metrics: WindowMetrics
    fast_ripple_peak_to_peak: float = math.nan
    final_length: float = math.nan
    payout_speed_min: float = math.nan
    payout_speed_max: float = math.nan
    drum_speed_max: float = math.nan
    motor_torque_max: float = math.nan
    slipping_time: float = math.nan
    torque_limited_time: float = math.nan
    speed_limited_time: float = math.nan
    first_speed_limited: float = math.nan


@dataclass
class WinchComparisonResult(StudyResult):
    """What ``compare_winches`` computed and wrote (runs by label, changes, rows, files;
    ``row(label, change_time)`` finds a row)."""

    scenario_name: str
    out_dir: Path
    runs: dict[str, ModeRun]
    changes: list[Change]
    rows: list[WinchRow]
    files: list[Path]
    variants: list[WinchVariant] = field(default_factory=list)
    #: the tension each constant-tension model holds, N, by label
    setpoints: dict[str, float] = field(default_factory=dict)

    LABEL: ClassVar[str] = "winch"


def fast_ripple_peak_to_peak(
    columns: dict[str, np.ndarray], start: float, length: float = RIPPLE_WINDOW_S
) -> float:
    """Peak to peak of the aircraft-end tension minus its centred 1 s mean over the window, N."""
    time = columns["time_s"]
    tension = columns["tension_aircraft_end_N"]
    residual = tension - centred_moving_average(time, tension, FAST_AVERAGE_WIDTH_S)
    used = (time >= start - TIME_EPS) & (time < start + length - TIME_EPS) & np.isfinite(residual)
    return float(np.ptp(residual[used])) if np.any(used) else math.nan


def _time_where(columns: dict[str, np.ndarray], name: str) -> tuple[float, float]:
    """(time the flag column was set, s; first time it was set, s) or NaNs without it."""
    if name not in columns:
        return math.nan, math.nan
    time, flag = columns["time_s"], columns[name] > 0.5
    dt = float(np.median(np.diff(time))) if time.size > 1 else 0.0
    first = float(time[flag][0]) if np.any(flag) else math.nan
    return float(np.count_nonzero(flag)) * dt, first


def _run_row(label: str, run: ModeRun) -> WinchRow:
    c = run.columns
    time = c["time_s"]
    u = c["payout_speed_m_s"]
    drum = c.get("winch_drum_speed_rad_s")
    torque = c.get("winch_motor_torque_N_m")
    slip, _ = _time_where(c, "winch_slipping")
    limited, _ = _time_where(c, "winch_torque_limited")
    speed_limited, first = _time_where(c, "winch_speed_limited")
    return WinchRow(
        "run",
        math.nan,
        "whole run",
        label,
        run.status,
        whole_run_window(run),
        fast_ripple_peak_to_peak=fast_ripple_peak_to_peak(c, float(time[0]), float(time[-1]) + 1),
        final_length=float(c["cable_length_m"][-1]),
        payout_speed_min=float(np.min(u)),
        payout_speed_max=float(np.max(u)),
        drum_speed_max=float(np.max(np.abs(drum))) if drum is not None else math.nan,
        motor_torque_max=float(np.max(np.abs(torque))) if torque is not None else math.nan,
        slipping_time=slip,
        torque_limited_time=limited,
        speed_limited_time=speed_limited,
        first_speed_limited=first,
    )


def _rows(runs: dict[str, ModeRun], changes: list[Change]) -> list[WinchRow]:
    rows: list[WinchRow] = []
    for change in changes:
        for label, run in runs.items():
            ptp = fast_ripple_peak_to_peak(run.columns, change.time) if run.columns else math.nan
            rows.append(
                WinchRow(
                    "change",
                    change.time,
                    change.description,
                    label,
                    run.status,
                    change_window(run, change),
                    fast_ripple_peak_to_peak=ptp,
                )
            )
    for label, run in runs.items():
        if run.columns:
            rows.append(_run_row(label, run))
        else:
            rows.append(WinchRow("run", math.nan, "whole run", label, run.status, NO_WINDOW))
    return rows


def compare_winches(
    scenario: dict[str, Any],
    out_dir: Path | str,
    variants: list[WinchVariant],
    quiet: bool = True,
) -> WinchComparisonResult:
    """Run a validated scenario once per winch variant into ``out_dir/<label>`` and write
    winch_comparison.csv, winch_comparison.md and the figures. A run that fails part-way is
    compared over what it computed (its status and message are in the tables)."""
    from towflight.analysis import winch_figures  # matplotlib only when figures are drawn

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scenarios = {v.label: variant_scenario(scenario, v) for v in variants}  # all checked first
    runs = {label: run_mode(sc, label, out_dir, quiet) for label, sc in scenarios.items()}
    changes = [c for c in winch_changes(scenario) if c.time < scenario["duration_s"]]
    rows = _rows(runs, changes)
    files = [out_dir / "winch_comparison.csv", out_dir / "winch_comparison.md"]
    write_csv(files[0], rows)
    setpoints = {
        label: sc["winch"]["tension_setpoint_N"]
        for label, sc in scenarios.items()
        if sc["winch"]["model"] == "constant_tension"
    }
    result = WinchComparisonResult(
        scenario["name"], out_dir, runs, changes, rows, files, list(variants), setpoints
    )
    files.extend(winch_figures.write_figures(result))
    files[1].write_text(markdown(result), encoding="utf-8")
    return result


CSV_COLUMNS = (
    ("scope", lambda r: r.scope),
    ("change_time_s", lambda r: r.change_time),
    ("change", lambda r: r.change),
    ("winch", lambda r: r.winch),
    ("status", lambda r: r.status),
    ("window_start_s", lambda r: r.metrics.start),
    ("window_end_s", lambda r: r.metrics.end),
    ("tension_ripple_rms_N", lambda r: r.metrics.ripple_rms),
    ("fast_tension_ripple_rms_N", lambda r: r.metrics.fast_ripple_rms),
    ("fast_tension_ripple_peak_to_peak_N", lambda r: r.fast_ripple_peak_to_peak),
    ("peak_tension_aircraft_end_N", lambda r: r.metrics.peak_aircraft_end),
    ("peak_tension_body_end_N", lambda r: r.metrics.peak_body_end),
    ("final_cable_length_m", lambda r: r.final_length),
    ("payout_speed_min_m_s", lambda r: r.payout_speed_min),
    ("payout_speed_max_m_s", lambda r: r.payout_speed_max),
    ("drum_speed_max_rad_s", lambda r: r.drum_speed_max),
    ("motor_torque_max_N_m", lambda r: r.motor_torque_max),
    ("slipping_time_s", lambda r: r.slipping_time),
    ("torque_limited_time_s", lambda r: r.torque_limited_time),
    ("speed_limited_time_s", lambda r: r.speed_limited_time),
    ("first_speed_limited_s", lambda r: r.first_speed_limited),
)


def write_csv(path: Path, rows: list[WinchRow]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow([name for name, _ in CSV_COLUMNS])
        for row in rows:
            writer.writerow([csv_value(get(row)) for _, get in CSV_COLUMNS])


def markdown(result: WinchComparisonResult) -> str:
    """winch_comparison.md: the runs, the per-change and whole-run tables, the definitions."""
    lines = [f"# {result.scenario_name}: winch models compared", ""]
    runs = []
    for label, run in result.runs.items():
        status = run.status if not run.message else f"{run.status}: {run.message}"
        runs.append([label, status, str(run.steps), f"{run.wall_time:.2f}", f"`{label}/`"])
    lines += _table(
        [("winch", "l"), ("status", "l"), ("steps", "r"), ("wall time, s", "r"), ("results", "l")],
        runs,
    )
    if result.changes:
        lines += [
            "",
            "## After each change",
            "",
            f"Ripple: the aircraft-end tension minus its centred moving mean (5 s; fast: 1 s) "
            f"over {RIPPLE_WINDOW_S:g} s from the change, RMS and (fast) peak to peak.",
            "",
        ]
        cells = [
            [
                f"{r.change_time:g} s: {r.change}",
                r.winch,
                _fmt(r.metrics.ripple_rms),
                _fmt(r.metrics.fast_ripple_rms),
                _fmt(r.fast_ripple_peak_to_peak),
                _fmt(r.metrics.peak_aircraft_end, 0),
            ]
            for r in result.rows
            if r.scope == "change"
        ]
        lines += _table(
            [
                ("change", "l"),
                ("winch", "l"),
                ("ripple RMS, N", "r"),
                ("fast ripple RMS, N", "r"),
                ("fast ripple p-p, N", "r"),
                ("peak aircraft-end tension, N", "r"),
            ],
            cells,
        )
    lines += ["", "## Whole run", ""]
    cells = [
        [
            r.winch,
            r.status,
            _fmt(r.final_length, 2),
            f"{_fmt(r.payout_speed_min, 2)} to {_fmt(r.payout_speed_max, 2)}",
            _fmt(r.drum_speed_max, 1),
            _fmt(r.motor_torque_max, 0),
            _fmt(r.metrics.peak_aircraft_end, 0),
            f"{_fmt(r.slipping_time)} / {_fmt(r.torque_limited_time)} / "
            f"{_fmt(r.speed_limited_time)}",
            _fmt(r.first_speed_limited),
        ]
        for r in result.rows
        if r.scope == "run"
    ]
    lines += _table(
        [
            ("winch", "l"),
            ("status", "l"),
            ("final length, m", "r"),
            ("u_c range, m/s", "r"),
            ("largest drum speed, rad/s", "r"),
            ("largest motor torque, N m", "r"),
            ("peak aircraft-end tension, N", "r"),
            ("slipping / torque- / speed-limited, s", "r"),
            ("speed limit first reached, s", "r"),
        ],
        cells,
    )
    if any(r.model == "schedule" for r in result.variants):
        lines += [
            "",
            "The schedule model has no drum: its drum, torque and limit columns are empty (–).",
        ]
    figures = [p.name for p in result.files if p.suffix == ".png"]
    if figures:
        lines += ["", "## Figures", ""] + [f"![{n}]({n})" for n in figures]
    return "\n".join(lines) + "\n"
