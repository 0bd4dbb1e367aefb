"""The winch comparison's figures (PNG), in the run figures' one style (``viz/style.py``).

- winch_tension.png: the aircraft-end tension of every winch model, the changes and the
  constant-tension set-points marked;
- winch_tension_changes.png: a zoom on each change, the tension minus its centred 1 s mean
  (the fast ripple the table measures);
- winch_state.png: the winch's state over the run: u_c, the cable length, the drum speed and
  the motor's holding torque (the drum models only), and where it slipped or hit a limit.
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from towflight.analysis.metrics import (
    FAST_AVERAGE_WIDTH_S,
    RIPPLE_WINDOW_S,
    centred_moving_average,
)
from towflight.viz.style import AIRCRAFT_COLOR, BODY_COLOR, THIRD_COLOR, new_figure, save

if TYPE_CHECKING:
    from towflight.analysis.winch_comparison import WinchComparisonResult

COLORS = ("#222222", AIRCRAFT_COLOR, BODY_COLOR, THIRD_COLOR, "#8a3ab9", "#b93a3a", "#3ab9b0")
LINESTYLES = ("-", "-", (0, (4, 3)), (0, (1, 1.5)), "-.", (0, (6, 2, 1, 2)), "-")

FIGURES = {
    "tension": "winch_tension.png",
    "changes": "winch_tension_changes.png",
    "state": "winch_state.png",
}


def _styles(labels: list[str]) -> dict[str, dict]:
    return {
        label: {
            "color": COLORS[k % len(COLORS)],
            "linestyle": LINESTYLES[k % len(LINESTYLES)],
            "linewidth": 1.5 if k else 1.3,
        }
        for k, label in enumerate(labels)
    }


def write_figures(result: WinchComparisonResult, dpi: int = 100) -> list[Path]:
    """The winch comparison's PNG figures in ``result.out_dir``; returns their paths."""
    runs = {label: run for label, run in result.runs.items() if run.columns}
    if not runs:
        return []
    styles = _styles(list(result.runs))
    written = [_tension(result, runs, styles, dpi)]
    if result.changes:
        written.append(_changes(result, runs, styles, dpi))
    written.append(_state(result, runs, styles, dpi))
    return written


def _mark(axis, result: WinchComparisonResult) -> None:
    for change in result.changes:
        axis.axvline(change.time, color="#888888", linewidth=0.9, linestyle=":", zorder=0)


def _tension(result, runs, styles, dpi: int) -> Path:
    figure, axes = new_figure(9.0, 4.2)
    axis = axes[0, 0]
    for label, run in runs.items():
        c = run.columns
        end = "" if run.status == "completed" else f" ({run.status} at {c['time_s'][-1]:g} s)"
        axis.plot(c["time_s"], c["tension_aircraft_end_N"], label=label + end, **styles[label])
        if run.status != "completed":  # where it stopped
            color = styles[label]["color"]
            axis.plot(c["time_s"][-1], c["tension_aircraft_end_N"][-1], "X", color=color)
    for label, setpoint in result.setpoints.items():
        if label in runs:
            color = styles[label]["color"]
            axis.axhline(setpoint, color=color, linewidth=0.9, linestyle="--", zorder=0)
            axis.annotate(
                f"set-point {setpoint:g} N",
                (0.0, setpoint),
                xycoords=("axes fraction", "data"),
                xytext=(4, 3),
                textcoords="offset points",
                fontsize=8,
                color=color,
            )
    _mark(axis, result)
    axis.set_xlabel("time t, s")
    axis.set_ylabel("tension at the aircraft end, N")
    axis.set_title(f"Aircraft-end tension, winch models: {result.scenario_name}")
    axis.legend(loc="best")
    return save(figure, result.out_dir / FIGURES["tension"], dpi)


def _changes(result, runs, styles, dpi: int) -> Path:
    count = len(result.changes)
    rows, columns = (count + 2) // 3, min(count, 3)
    figure, axes = new_figure(4.2 * columns, 3.6 * rows, rows, columns)
    for k, change in enumerate(result.changes):
        axis = axes[k // 3, k % 3]
        for label, run in runs.items():
            c = run.columns
            t, tension = c["time_s"], c["tension_aircraft_end_N"]
            ripple = tension - centred_moving_average(t, tension, FAST_AVERAGE_WIDTH_S)
            window = (t >= change.time - 2.0) & (t <= change.time + RIPPLE_WINDOW_S)
            axis.plot(t[window], ripple[window], label=label, **styles[label])
        axis.axvline(change.time, color="#888888", linewidth=0.9, linestyle=":")
        title = textwrap.fill(f"t = {change.time:g} s: {change.description}", 48)
        axis.set_title(title, fontsize=8)
        axis.set_xlabel("time t, s")
        axis.set_ylabel(f"tension minus its {FAST_AVERAGE_WIDTH_S:g} s mean, N")
    for k in range(count, axes.size):
        axes[k // 3, k % 3].set_visible(False)
    axes[0, 0].legend(loc="best", fontsize=8)
    return save(figure, result.out_dir / FIGURES["changes"], dpi)


def _state(result, runs, styles, dpi: int) -> Path:
    figure, axes = new_figure(9.0, 8.4, 4, 1, sharex=True)
    panels = (
        ("payout_speed_m_s", "payout speed u_c, m/s"),
        ("cable_length_m", "cable length L, m"),
        ("winch_drum_speed_rad_s", "drum speed, rad/s"),
        ("winch_motor_torque_N_m", "motor holding torque, N m"),
    )
    for axis, (column, title) in zip(axes[:, 0], panels, strict=True):
        for label, run in runs.items():
            c = run.columns
            if column in c:
                axis.plot(c["time_s"], c[column], label=label, **styles[label])
        _mark(axis, result)
        axis.set_ylabel(title)
    # where a drum slipped or hit a limit: marks on the torque panel
    torque_axis = axes[3, 0]
    for label, run in runs.items():
        c = run.columns
        for flag, marker in (
            ("winch_slipping", "x"),
            ("winch_torque_limited", "^"),
            ("winch_speed_limited", "s"),
        ):
            if flag in c and np.any(c[flag] > 0.5):
                hit = c[flag] > 0.5
                torque_axis.plot(
                    c["time_s"][hit],
                    c["winch_motor_torque_N_m"][hit],
                    marker,
                    markersize=3,
                    color=styles[label]["color"],
                    label=f"{label}: {flag.removeprefix('winch_').replace('_', ' ')}",
                )
    axes[0, 0].legend(loc="best", fontsize=8)
    if torque_axis.get_legend_handles_labels()[0]:
        torque_axis.legend(loc="best", fontsize=7)
    axes[3, 0].set_xlabel("time t, s")
    axes[0, 0].set_title(f"The winch's state: {result.scenario_name}")
    return save(figure, result.out_dir / FIGURES["state"], dpi)
