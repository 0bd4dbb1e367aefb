"""Static figures of a run's optional series (viz/series.py): the winch and the wind.

One figure per group the run has, ``<group>.png`` (winch.png, wind.png): one panel per chart,
stacked on a shared time axis, with the group's on/off states (the winch's slip clutch and
limits) shaded wherever they are on. A run without the group's columns gets no figure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from towflight.results import RunData
from towflight.viz.series import Group, groups_in
from towflight.viz.style import run_title, save, stacked_figure

STATE_ALPHA = 0.2


def state_intervals(time: np.ndarray, on: np.ndarray) -> list[tuple[float, float]]:
    """The time intervals where ``on`` holds: each run of levels that are on, from half a step
    before its first level to half a step after its last (the run's ends at most), so that a
    single level shows."""
    time = np.asarray(time, dtype=float)
    on = np.asarray(on, dtype=bool)
    if not on.any():
        return []
    edges = np.diff(np.concatenate([[False], on, [False]]).astype(int))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    middle = 0.5 * (time[1:] + time[:-1])
    intervals = []
    for first, last in zip(starts, stops, strict=True):
        begin = time[0] if first == 0 else middle[first - 1]
        end = time[-1] if last == len(time) - 1 else middle[last]
        intervals.append((float(begin), float(end)))
    return intervals


def group_figure(data: RunData, group: Group, path: Path) -> Path:
    """Write the figure of one optional group the run has to ``path``."""
    return save(draw_group(data, group), path)


def draw_group(data: RunData, group: Group) -> Figure:
    """The figure of one optional group the run has (not saved)."""
    charts = group.charts_in(data)
    states = [(line, state_intervals(data.time, on)) for line, on in group.states_in(data)]
    figure, axes = stacked_figure(9.0, 1.9 * len(charts) + 1.4, rows=len(charts))
    for axis, (chart, lines) in zip(axes, charts, strict=True):
        for line, values in lines:
            axis.plot(data.time, values, "-", color=line.color, lw=1.8, label=line.label)
        for line, intervals in states:
            for begin, end in intervals:
                axis.axvspan(begin, end, color=line.color, alpha=STATE_ALPHA, lw=0, zorder=0)
        axis.set_ylabel(chart.label)
        if len(lines) > 1:
            axis.legend(loc="best")
    occurring = [line for line, intervals in states if intervals]
    if occurring:
        patches = [Patch(color=c.color, alpha=STATE_ALPHA, label=c.label) for c in occurring]
        axes[0].legend(handles=patches, loc="upper right", title="shaded", fontsize=8.5)
        note = "shaded: " + ", ".join(line.label for line in occurring)
    elif states:
        note = "no " + ", no ".join(line.label for line, _ in states)
    else:
        note = None
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(data.time[0], data.time[-1])
    run_title(figure, group.description, data, note)
    return figure


def write_group_figures(data: RunData, out_dir: Path) -> list[Path]:
    """The figures of the optional groups ``data`` has (none for a run without them)."""
    return [
        group_figure(data, group, Path(out_dir) / f"{group.key}.png") for group in groups_in(data)
    ]
