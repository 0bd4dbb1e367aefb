"""The comparison's text: comparison.csv, comparison.md, untowed_flight.csv, staggering.csv.

Only formatting: every number comes computed in a ``ComparisonResult`` or
``StaggeringResult``; the definitions written into comparison.md are those of
``analysis/metrics/``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from towflight.analysis.metrics import AVERAGE_WIDTH_S, FAST_AVERAGE_WIDTH_S, RIPPLE_WINDOW_S
from towflight.analysis.runs import MODE_LABELS

if TYPE_CHECKING:
    from towflight.analysis.comparison import ComparisonResult, ComparisonRow
    from towflight.analysis.staggering import StaggeringResult

CSV_COLUMNS = (
    "scope",
    "change_time_s",
    "change",
    "mode",
    "status",
    "window_start_s",
    "window_end_s",
    "tension_ripple_rms_N",
    "tension_ripple_1s_rms_N",
    "peak_tension_aircraft_end_N",
    "peak_tension_body_end_N",
    "aircraft_distance_same_time_max_m",
    "body_distance_same_time_max_m",
    "aircraft_path_to_path_max_m",
    "body_path_to_path_max_m",
    "mean_throttle",
    "mean_throttle_untowed",
    "throttle_cost",
)


# ------------------------------------------------------------------ CSV
def csv_value(value: Any) -> str:
    """A CSV cell: strings as they are, numbers to 6 significant digits, NaN and None empty."""
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return f"{value:.6g}"


def comparison_csv_row(row: ComparisonRow) -> list[str]:
    """The cells of one row of comparison.csv, in ``CSV_COLUMNS``' order."""
    m = row.metrics
    numbers = [
        row.change_time,
        row.change,
        row.mode,
        row.status,
        m.start,
        m.end,
        m.ripple_rms,
        m.fast_ripple_rms,
        m.peak_aircraft_end,
        m.peak_body_end,
        row.aircraft_distance_same_time_max,
        row.body_distance_same_time_max,
        row.aircraft_path_to_path_max,
        row.body_path_to_path_max,
        row.mean_throttle,
        row.mean_throttle_untowed,
        row.throttle_cost,
    ]
    return [row.scope] + [csv_value(v) for v in numbers]


def write_comparison_csv(path: Path, rows: Sequence[ComparisonRow]) -> None:
    """comparison.csv: the header ``CSV_COLUMNS`` and one line per row."""
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        for row in rows:
            writer.writerow(comparison_csv_row(row))


def write_columns(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Columns of equal length as a CSV file with a header line (untowed_flight.csv; the
    replay mode reads it as it reads a timeseries.csv)."""
    names = list(columns)
    table = np.column_stack([columns[n] for n in names])
    np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


def staggering_rows(result: StaggeringResult) -> list[tuple[str, float, str]]:
    """(quantity, value, unit) for staggering.csv."""
    rows = [
        ("dt", result.dt, "s"),
        ("flown_path_change_dt_to_dt_2", result.path_change_half, "m"),
        ("flown_path_change_dt_2_to_dt_4", result.path_change_quarter, "m"),
        ("observed_order", result.observed_order, ""),
        ("flown_path_error_at_dt", result.path_error, "m"),
        ("tension_change_staggering_at_dt", result.tension_change, "N"),
        ("tension_error_staggering_at_dt", result.tension_error, "N"),
        ("tension_change_cable_dt_to_dt_2", result.cable_dt_change, "N"),
        ("tension_difference_prescribed_vs_coupled", result.mode_difference, "N"),
        ("mean_throttle_change_dt_to_dt_4", result.throttle_change, ""),
    ]
    rows += [
        (f"ripple_change_staggering_at_{t:g}_s", v, "N") for t, v in result.ripple_change.items()
    ]
    return rows


def write_staggering_csv(path: Path, result: StaggeringResult) -> None:
    """staggering.csv: quantity, value, unit."""
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(("quantity", "value", "unit"))
        for name, value, unit in staggering_rows(result):
            writer.writerow((name, csv_value(value), unit))


# ------------------------------------------------------------------ markdown
def _fmt(value: float, digits: int = 1) -> str:
    return "–" if not math.isfinite(value) else f"{value:,.{digits}f}"


def _table(columns: Sequence[tuple[str, str]], rows: Sequence[Sequence[str]]) -> list[str]:
    """A markdown table: ``columns`` as (title, "l" or "r" alignment), ``rows`` of cells."""
    lines = ["| " + " | ".join(title for title, _ in columns) + " |"]
    lines.append("|" + "|".join("---" if align == "l" else "---:" for _, align in columns) + "|")
    return lines + ["| " + " | ".join(cells) + " |" for cells in rows]


def comparison_markdown(result: ComparisonResult) -> str:
    """comparison.md: the runs, the per-change and whole-run tables, the definitions."""
    lines = [
        f"# {result.scenario_name}: prescribed, coupled and replayed tow point",
        "",
    ]
    runs = []
    for mode, run in result.runs.items():
        status = run.status if not run.message else f"{run.status}: {run.message}"
        runs.append(
            [MODE_LABELS[mode], status, str(run.steps), f"{run.wall_time:.2f}", f"`{mode}/`"]
        )
    lines += _table(
        [("mode", "l"), ("status", "l"), ("steps", "r"), ("wall time, s", "r"), ("results", "l")],
        runs,
    )
    lines += _changes_section(result) + _whole_run_section(result) + _throttle_section(result)
    figures = [p.name for p in result.files if p.suffix == ".png"]
    if figures:
        lines += ["", "## Figures", ""] + [f"![{n}]({n})" for n in figures]
    return "\n".join(lines) + "\n"


def _changes_section(result: ComparisonResult) -> list[str]:
    lines = [
        "",
        "## After each change of the commanded turn or climb rate",
        "",
        f"Ripple: RMS over t_c <= t < t_c + {RIPPLE_WINDOW_S:g} s of the aircraft-end tension "
        f"minus its centred {AVERAGE_WIDTH_S:g} s moving average (mean of the samples within "
        f"{AVERAGE_WIDTH_S / 2:g} s either side; only where that window lies inside the run). "
        f"Fast ripple: the same against a centred {FAST_AVERAGE_WIDTH_S:g} s average (it "
        "leaves out a smooth tension change of a few seconds, which the 5 s ripple counts). "
        "Peaks: the largest tension at each end in the same window.",
        "",
    ]
    columns = [("change at t, s", "r"), ("change", "l"), ("mode", "l"), ("ripple RMS, N", "r")]
    columns += [("fast ripple RMS, N", "r"), ("peak T aircraft end, N", "r")]
    columns += [("peak T body end, N", "r"), ("window, s", "l")]
    cells = [
        [
            f"{row.change_time:g}",
            row.change,
            MODE_LABELS[row.mode],
            _fmt(row.metrics.ripple_rms, 2),
            _fmt(row.metrics.fast_ripple_rms, 2),
            _fmt(row.metrics.peak_aircraft_end),
            _fmt(row.metrics.peak_body_end),
            f"{_fmt(row.metrics.start)}-{_fmt(row.metrics.end)}",
        ]
        for row in result.rows
        if row.scope == "change"
    ]
    lines += _table(columns, cells)
    ripple_ratios = []
    for change in result.changes:
        try:
            flown = result.row("jsbsim", change.time).metrics
            prescribed = result.row("prescribed", change.time).metrics
        except KeyError:
            continue
        if math.isfinite(flown.ripple_rms) and prescribed.ripple_rms > 0:
            ripple_ratios.append(
                f"t = {change.time:g} s: {flown.ripple_rms / prescribed.ripple_rms:.3f} "
                f"(fast: {flown.fast_ripple_rms / prescribed.fast_ripple_rms:.3f})"
            )
    if ripple_ratios:
        lines += ["", "Ripple ratio coupled / prescribed: " + "; ".join(ripple_ratios) + "."]
    return lines


def _whole_run_section(result: ComparisonResult) -> list[str]:
    lines = [
        "",
        "## Whole run",
        "",
        "Path differences from the prescribed run's tow point (aircraft) and body: the "
        "largest horizontal distance at the same time, and path to path (the largest distance "
        "from a point of the run's path to the nearest point of the prescribed path, which a "
        "path that is only late does not count).",
        "",
    ]
    columns = [("mode", "l"), ("ripple RMS, N", "r"), ("peak T aircraft end, N", "r")]
    columns += [("peak T body end, N", "r"), ("aircraft: same time, m", "r")]
    columns += [("aircraft: path to path, m", "r"), ("body: same time, m", "r")]
    columns += [("body: path to path, m", "r")]
    cells = [
        [
            MODE_LABELS[row.mode],
            _fmt(row.metrics.ripple_rms, 2),
            _fmt(row.metrics.peak_aircraft_end),
            _fmt(row.metrics.peak_body_end),
            _fmt(row.aircraft_distance_same_time_max),
            _fmt(row.aircraft_path_to_path_max),
            _fmt(row.body_distance_same_time_max),
            _fmt(row.body_path_to_path_max),
        ]
        for row in result.rows
        if row.scope == "run"
    ]
    lines += _table(columns, cells)
    lines += [
        "",
        "The replay feeds the cable the coupled run's recorded tow-point path: largest "
        "|T_replay - T_coupled| at the aircraft end "
        f"{result.replay_tension_difference_max:.2g} N (the cable sees the aircraft only "
        "through its path, so this is solver tolerance).",
    ]
    if math.isfinite(result.feedback_tension_difference_max):
        lines += [
            "",
            "The replay of the untowed flight (the same schedules and autopilot, no tow force) "
            "feeds the cable the path the aircraft would fly without the cable's pull: largest "
            "|T_replay-untowed - T_coupled| at the aircraft end "
            f"{_fmt(result.feedback_tension_difference_max, 2)} N, what the force feedback "
            "does to the tension.",
        ]
    return lines


def _throttle_section(result: ComparisonResult) -> list[str]:
    t = result.throttle
    if t is None:
        return []
    return [
        "",
        "## What the tow costs the aircraft",
        "",
        "Against the same schedules flown by the same autopilot with the tow force held at "
        "zero (`untowed_flight.csv`): the trim throttle is a straight-flight value, while "
        "the turn and climb raise the throttle whatever the tow.",
        "",
        "| | towed | untowed | towed - untowed |",
        "|---|---:|---:|---:|",
        f"| mean throttle | {t.mean_towed:.4f} | {t.mean_untowed:.4f} | {t.cost:+.4f} |",
        f"| trim throttle at t = 0 | {t.trim_towed:.4f} | {t.trim_untowed:.4f} | "
        f"{t.trim_towed - t.trim_untowed:+.4f} |",
        f"| mean airspeed, m/s | {t.mean_airspeed_towed:.2f} | {t.mean_airspeed_untowed:.2f} "
        f"| {t.mean_airspeed_towed - t.mean_airspeed_untowed:+.2f} |",
        f"| lowest airspeed, m/s | {t.min_airspeed_towed:.2f} | {t.min_airspeed_untowed:.2f} "
        f"| {t.min_airspeed_towed - t.min_airspeed_untowed:+.2f} |",
        "",
        "Largest horizontal distance between the towed and untowed tow-point paths: "
        f"{_fmt(t.aircraft_path_difference_max, 2)} m.",
    ]


def staggering_markdown(result: StaggeringResult) -> str:
    """The staggering study as a section of comparison.md."""
    ripple = "; ".join(f"t = {t:g} s: {v:.3f} N" for t, v in result.ripple_change.items())
    return "\n".join(
        [
            "## Staggering error of the co-simulation",
            "",
            "The tow point is advanced with the cable force of the previous step, held over "
            f"the step. Coupled runs at dt = {result.dt:g} s, dt/2 and dt/4:",
            "",
            "| quantity | value |",
            "|---|---:|",
            f"| flown path change, dt -> dt/2 | {result.path_change_half:.4g} m |",
            f"| flown path change, dt/2 -> dt/4 | {result.path_change_quarter:.4g} m |",
            f"| observed order | {result.observed_order:.2f} |",
            f"| flown path error at dt (extrapolated) | {result.path_error:.4g} m |",
            "| aircraft-end tension: coupled at dt against the dt/4 flight replayed at dt | "
            f"{result.tension_change:.4g} N |",
            f"| the same, extrapolated to an exact path | {result.tension_error:.4g} N |",
            "| cable's own dt error: prescribed at dt against dt/2 | "
            f"{result.cable_dt_change:.4g} N |",
            "| the compared effect: prescribed against coupled at dt | "
            f"{result.mode_difference:.4g} N |",
            f"| mean throttle, dt against dt/4 | {result.throttle_change:.2g} |",
            "",
            f"Ripple change from the staggering at dt: {ripple or 'no changes'}.",
            "",
        ]
    )
