"""The comparison's figures (PNG), drawn in the run figures' one style (``viz/style.py``).

- tension_aircraft_end.png: the aircraft-end tension of every run, the changes marked;
- tension_changes.png: a zoom on each change with its ripple window and the centred mean;
- paths_xy.png: the paths from above, and their horizontal distance from the prescribed run;
- throttle_airspeed.png: the coupled flight's throttle and airspeed, towed and untowed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from towflight.analysis.changes import Change
from towflight.analysis.metrics import (
    AVERAGE_WIDTH_S,
    RIPPLE_WINDOW_S,
    centred_moving_average,
    horizontal_distance,
)
from towflight.analysis.runs import MODE_LABELS, UNTOWED_REPLAY, ModeRun
from towflight.viz.style import (
    AIRCRAFT_COLOR,
    BODY_COLOR,
    THIRD_COLOR,
    lighter,
    new_figure,
    save,
)

if TYPE_CHECKING:
    from towflight.analysis.comparison import ComparisonResult

MODE_STYLES = {
    "prescribed": {"color": "#222222", "linestyle": "-", "linewidth": 1.3},
    "jsbsim": {"color": AIRCRAFT_COLOR, "linestyle": "-", "linewidth": 1.6},
    "replay": {"color": BODY_COLOR, "linestyle": (0, (4, 3)), "linewidth": 1.4},
    UNTOWED_REPLAY: {"color": THIRD_COLOR, "linestyle": (0, (1, 1.5)), "linewidth": 1.4},
}

FIGURES = {
    "tension": "tension_aircraft_end.png",
    "changes": "tension_changes.png",
    "paths": "paths_xy.png",
    "throttle": "throttle_airspeed.png",
}


def write_figures(
    result: ComparisonResult, untowed: dict[str, np.ndarray] | None = None, dpi: int = 100
) -> list[Path]:
    """The comparison's PNG figures in ``result.out_dir``; returns their paths."""
    runs = {m: r for m, r in result.runs.items() if r.columns}
    if not runs:
        return []
    written = [
        _tension_figure(result, runs, dpi),
        _paths_figure(result, runs, dpi),
    ]
    if result.changes:
        written.insert(1, _changes_figure(result, runs, dpi))
    if untowed and "jsbsim" in runs and "aircraft_throttle" in runs["jsbsim"].columns:
        written.append(_throttle_figure(result, runs["jsbsim"].columns, untowed, dpi))
    return written


def _mark_changes(axis, changes: Sequence[Change], label: bool = True) -> None:
    for k, change in enumerate(changes):
        axis.axvline(change.time, color="#888888", linewidth=0.9, linestyle=":", zorder=0)
        if label:
            axis.annotate(
                f"change {k + 1}\nt = {change.time:g} s",
                (change.time, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -3),
                textcoords="offset points",
                va="top",
                fontsize=8,
                color="#555555",
            )


def _tension_figure(result: ComparisonResult, runs: dict[str, ModeRun], dpi: int) -> Path:
    figure, axes = new_figure(9.0, 4.2)
    axis = axes[0, 0]
    for mode, run in runs.items():
        c = run.columns
        axis.plot(
            c["time_s"], c["tension_aircraft_end_N"], label=MODE_LABELS[mode], **MODE_STYLES[mode]
        )
    _mark_changes(axis, result.changes)
    axis.set_xlabel("time t, s")
    axis.set_ylabel("tension at the aircraft end, N")
    axis.set_title(f"Aircraft-end tension, three tow-point drivers: {result.scenario_name}")
    axis.legend(loc="lower right")
    return save(figure, result.out_dir / FIGURES["tension"], dpi)


def _changes_figure(result: ComparisonResult, runs: dict[str, ModeRun], dpi: int) -> Path:
    count = len(result.changes)
    figure, axes = new_figure(min(4.6 * count, 14.0), 4.0, 1, count, sharey=False)
    for k, change in enumerate(result.changes):
        axis = axes[0, k]
        low, high = change.time - 3.0, change.time + RIPPLE_WINDOW_S + 2.0
        for mode, run in runs.items():
            c = run.columns
            window = (c["time_s"] >= low) & (c["time_s"] <= high)
            axis.plot(
                c["time_s"][window],
                c["tension_aircraft_end_N"][window],
                label=MODE_LABELS[mode],
                **MODE_STYLES[mode],
            )
        if "prescribed" in runs:
            c = runs["prescribed"].columns
            average = centred_moving_average(c["time_s"], c["tension_aircraft_end_N"])
            window = (c["time_s"] >= low) & (c["time_s"] <= high)
            axis.plot(
                c["time_s"][window],
                average[window],
                color="#999999",
                linewidth=1.0,
                linestyle="--",
                label=f"prescribed, {AVERAGE_WIDTH_S:g} s centred mean",
            )
        axis.axvspan(change.time, change.time + RIPPLE_WINDOW_S, color="#f2f2f2", zorder=0)
        axis.axvline(change.time, color="#888888", linewidth=0.9, linestyle=":")
        axis.set_xlim(low, high)
        axis.set_xlabel("time t, s")
        if k == 0:
            axis.set_ylabel("tension at the aircraft end, N")
        axis.set_title(f"change {k + 1} at t = {change.time:g} s", fontsize=10)
        axis.text(
            0.02,
            0.02,
            change.description,
            transform=axis.transAxes,
            fontsize=8,
            color="#555555",
        )
    axes[0, 0].legend(loc="upper left", fontsize=8)
    figure.suptitle(
        f"Tension after each change (shaded: the {RIPPLE_WINDOW_S:g} s ripple window): "
        f"{result.scenario_name}",
        fontsize=11,
        fontweight="bold",
    )
    return save(figure, result.out_dir / FIGURES["changes"], dpi)


def _paths_figure(result: ComparisonResult, runs: dict[str, ModeRun], dpi: int) -> Path:
    figure, axes = new_figure(12.0, 5.0, 1, 2, width_ratios=[1.25, 1.0])
    top, distance = axes[0, 0], axes[0, 1]
    for mode, run in runs.items():
        c = run.columns
        style = dict(MODE_STYLES[mode])
        top.plot(
            c["aircraft_x_m"], c["aircraft_y_m"], label=f"aircraft, {MODE_LABELS[mode]}", **style
        )
        style["linewidth"] = 1.0
        style["alpha"] = 0.7
        top.plot(
            c["body_x_m"],
            c["body_y_m"],
            label=f"body, {MODE_LABELS[mode]}",
            **{**style, "color": lighter(style["color"])},
        )
    top.set_aspect("equal", adjustable="datalim")
    top.invert_yaxis()  # a true top view: y (right of the initial heading) points down
    top.set_xlabel("x (initial heading), m")
    top.set_ylabel("y (to the right), m")
    top.set_title("Paths seen from above (right turn is clockwise)")
    top.legend(loc="best", fontsize=7.5)
    if "prescribed" in runs:
        reference = runs["prescribed"].columns
        for mode, run in runs.items():
            if mode == "prescribed":
                continue
            style = MODE_STYLES[mode]
            for point, width in (("aircraft", 1.6), ("body", 1.0)):
                t, d = horizontal_distance(run.columns, reference, point)
                distance.plot(
                    t,
                    d,
                    color=style["color"] if point == "aircraft" else lighter(style["color"]),
                    linestyle=style["linestyle"],
                    linewidth=width,
                    label=f"{point}, {MODE_LABELS[mode]}",
                )
        _mark_changes(distance, result.changes, label=False)
        distance.set_xlabel("time t, s")
        distance.set_ylabel("horizontal distance from the prescribed run, m")
        distance.set_title("Distance from the prescribed paths")
        distance.legend(loc="upper right", fontsize=7.5)
    figure.suptitle(
        f"Tow point and body paths: {result.scenario_name}", fontsize=12, fontweight="bold"
    )
    return save(figure, result.out_dir / FIGURES["paths"], dpi)


def _throttle_figure(
    result: ComparisonResult, towed: dict[str, np.ndarray], untowed: dict[str, np.ndarray], dpi: int
) -> Path:
    figure, axes = new_figure(9.0, 5.6, 2, 1, sharex=True)
    throttle, airspeed = axes[0, 0], axes[1, 0]
    for columns, label, style in (
        (towed, "coupled, towing", MODE_STYLES["jsbsim"]),
        (
            untowed,
            "same flight, no tow force",
            {"color": THIRD_COLOR, "linestyle": "--", "linewidth": 1.4},
        ),
    ):
        throttle.plot(columns["time_s"], columns["aircraft_throttle"], label=label, **style)
        airspeed.plot(columns["time_s"], columns["aircraft_airspeed_m_s"], label=label, **style)
    for axis in (throttle, airspeed):
        _mark_changes(axis, result.changes, label=axis is throttle)
    throttle.set_ylabel("throttle command (0-1)")
    airspeed.set_ylabel("true airspeed, m/s")
    airspeed.set_xlabel("time t, s")
    throttle.legend(loc="upper right")
    throttle.set_title("What the tow costs the aircraft")
    figure.suptitle(
        f"JSBSim aircraft, towing and untowed: {result.scenario_name}",
        fontsize=12,
        fontweight="bold",
    )
    return save(figure, result.out_dir / FIGURES["throttle"], dpi)
