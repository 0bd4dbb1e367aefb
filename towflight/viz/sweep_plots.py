"""Figures of a sweep folder (``towflight plot DIR`` on the output of ``towflight sweep``).

For each metric of the results table, one figure with a panel per parameter (the metric of
every completed case against that parameter, coloured by the other parameter when there are
two); with exactly two numeric parameters, also a map: the cases on the plane of the two
parameters, coloured by the metric (filled contours underneath when the cases span the plane).
Failed cases are left out and counted in the subtitle. With three or more parameters each
panel is coloured by the next parameter. Given a breaking strength (N), every tension metric's
figure draws it as a horizontal line, and its map as a contour where the cases cross it.
matplotlib's object interface only.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from towflight.analysis.sweep.table import FIXED_COLUMNS, PARQUET_NAME, read_table
from towflight.errors import TowflightError
from towflight.viz.style import STYLE

#: columns of the table that are bookkeeping, not metrics
NOT_METRICS = {"case", "index", *FIXED_COLUMNS, "tail_start_s", "simulated_time_s"}
#: steady.json's echo of what was solved (the parameters themselves, or constants)
STEADY_INPUT_ECHO = {"turn_rate_rad_s", "climb_rate_m_s", "speed_m_s", "dt_s", "nodes"}


#: the colour of the breaking-strength line (a limit, not a series)
LIMIT_COLOUR = "#c0392b"


def is_tension(metric: str) -> bool:
    """A metric in newtons of cable tension (the ones a breaking strength bounds)."""
    return metric.startswith("tension") and metric.endswith("_N")


def write_sweep_figures(
    sweep_dir: Path, out_dir: Path | None = None, breaking_strength_N: float | None = None
) -> list[Path]:
    """Write the sweep's figures (PNG) into ``out_dir`` (default sweep_dir/figures); with
    ``breaking_strength_N``, the cable's breaking strength on every tension figure."""
    if breaking_strength_N is not None and not (
        math.isfinite(breaking_strength_N) and breaking_strength_N > 0
    ):
        raise TowflightError(
            f"--breaking-strength-N {breaking_strength_N}: must be a positive number of newtons"
        )
    sweep_dir = Path(sweep_dir)
    if not (sweep_dir / PARQUET_NAME).is_file():
        raise TowflightError(
            f"{sweep_dir}: a sweep folder without its {PARQUET_NAME} yet (the table is written "
            "every few seconds while the sweep runs); finish it with `towflight sweep SWEEP.toml "
            f"--out {sweep_dir} --resume`"
        )
    out_dir = Path(out_dir) if out_dir is not None else sweep_dir / "figures"
    out_dir.mkdir(parents=True, exist_ok=True)
    columns = read_table(sweep_dir)
    names = list(columns)
    # the parameters are the table's columns between "index" and "status" (table.py)
    swept = names[names.index("index") + 1 : names.index("status")]
    completed = np.array([s == "completed" for s in columns["status"]], dtype=bool)
    failed = int(np.count_nonzero(~completed))
    numeric = {name: _numeric(columns[name]) for name in columns}
    parameters = [p for p in swept if numeric.get(p) is not None]
    metrics = [
        name
        for name in columns
        if name not in NOT_METRICS | STEADY_INPUT_ECHO
        and name not in swept
        and numeric[name] is not None
        and np.isfinite(numeric[name][completed]).any()
    ]
    note = f"{int(np.count_nonzero(completed))} completed cases" + (
        f", {failed} failed (not drawn)" if failed else ""
    )
    cases = _Cases(parameters, numeric, completed, note, out_dir)
    paths = []
    for metric in metrics:
        limit = breaking_strength_N if is_tension(metric) else None
        paths.append(_against_parameters(cases, metric, limit))
        if len(parameters) == 2:
            paths.append(_map(cases, metric, limit))
    return paths


@dataclass(frozen=True)
class _Cases:
    """The sweep's cases as every figure draws them: the numeric parameters, every numeric
    column by name, which cases completed, the subtitle and the folder the PNGs go to."""

    parameters: list[str]
    numeric: dict[str, np.ndarray | None]
    completed: np.ndarray
    note: str
    out_dir: Path


def _numeric(values: list[Any]) -> np.ndarray | None:
    """A float array of the column, or None when it holds text."""
    if any(isinstance(v, str) for v in values):
        return None
    return np.array([math.nan if v is None else float(v) for v in values], dtype=float)


def _new_figure(width: float, height: float, columns: int) -> tuple[Figure, list[Any]]:
    import matplotlib

    with matplotlib.rc_context(STYLE):
        figure = Figure(figsize=(width, height), layout="constrained")
        FigureCanvasAgg(figure)
        axes = [figure.add_subplot(1, columns, k + 1) for k in range(columns)]
    return figure, axes


def _save(figure: Figure, path: Path) -> Path:
    import matplotlib

    with matplotlib.rc_context(STYLE):
        figure.savefig(path)
    return path


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", name)


def _against_parameters(cases: _Cases, metric: str, limit: float | None = None) -> Path:
    """The metric against each parameter, a panel each, with the breaking strength if given."""
    parameters, numeric, completed = cases.parameters, cases.numeric, cases.completed
    values = numeric[metric]
    figure, axes = _new_figure(4.2 * max(len(parameters), 1) + 0.6, 3.8, max(len(parameters), 1))
    for k, (axis, parameter) in enumerate(zip(axes, parameters, strict=False)):
        x = numeric[parameter]
        other = parameters[(k + 1) % len(parameters)] if len(parameters) >= 2 else None
        colour = numeric[other][completed] if other else None
        style = {"c": colour, "cmap": "viridis"} if other else {"color": "#1f5fbf"}
        points = axis.scatter(x[completed], values[completed], s=28, zorder=3, **style)
        if other is not None:
            figure.colorbar(points, ax=axis, label=other)
        if limit is not None:
            axis.axhline(limit, color=LIMIT_COLOUR, linestyle="--", linewidth=1.4, zorder=2)
            axis.annotate(
                f"breaking strength {limit:g} N",
                (0.02, limit),
                xycoords=("axes fraction", "data"),
                xytext=(0, 3),
                textcoords="offset points",
                color=LIMIT_COLOUR,
                fontsize=8,
            )
            low, high = axis.get_ylim()
            axis.set_ylim(min(low, limit), max(high, 1.05 * limit))
        axis.set_xlabel(parameter)
        axis.set_ylabel(metric)
    figure.suptitle(f"{metric} against each parameter\n{cases.note}", fontsize=11)
    return _save(figure, cases.out_dir / f"sweep_{_slug(metric)}.png")


def _map(cases: _Cases, metric: str, limit: float | None = None) -> Path:
    """The metric on the plane of the two parameters, the breaking strength as a contour."""
    values = cases.numeric[metric]
    x, y = (cases.numeric[p] for p in cases.parameters)
    keep = cases.completed & np.isfinite(values)
    figure, (axis,) = _new_figure(6.0, 4.8, 1)
    levels = None
    if np.count_nonzero(keep) >= 4 and np.ptp(x[keep]) > 0 and np.ptp(y[keep]) > 0:
        try:
            levels = axis.tricontourf(x[keep], y[keep], values[keep], levels=12, cmap="viridis")
        except (ValueError, RuntimeError):  # collinear cases: no triangulation, points only
            levels = None
    points = axis.scatter(
        x[keep], y[keep], c=values[keep], cmap="viridis", s=40, edgecolors="white", zorder=3
    )
    figure.colorbar(levels if levels is not None else points, ax=axis, label=metric)
    if levels is not None and limit is not None and levels.levels[0] < limit < levels.levels[-1]:
        axis.tricontour(
            x[keep],
            y[keep],
            values[keep],
            levels=[limit],
            colors=LIMIT_COLOUR,
            linewidths=1.6,
            linestyles="--",
        )
        axis.set_title(f"dashed red: breaking strength {limit:g} N", fontsize=9)
    axis.set_xlabel(cases.parameters[0])
    axis.set_ylabel(cases.parameters[1])
    figure.suptitle(f"{metric}\n{cases.note}", fontsize=11)
    return _save(figure, cases.out_dir / f"sweep_map_{_slug(metric)}.png")
