"""Figures of a sweep folder (``towflight plot DIR`` on the output of ``towflight sweep``).

For each metric of the results table, one figure with a panel per parameter (the metric of
every completed case against that parameter, coloured by the other parameter when there are
two); with exactly two numeric parameters, also a map: the cases on the plane of the two
parameters, coloured by the metric (filled contours underneath when the cases span the plane).
Failed cases are left out and counted in the subtitle. matplotlib's object interface only.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from towflight.analysis.sweep.table import FIXED_COLUMNS, PARQUET_NAME, read_table
from towflight.errors import TowflightError
from towflight.viz.style import STYLE

#: columns of the table that are bookkeeping, not metrics
NOT_METRICS = {"case", "index", *FIXED_COLUMNS, "final_window_s", "simulated_time_s"}


def write_sweep_figures(sweep_dir: Path, out_dir: Path | None = None) -> list[Path]:
    """Write the sweep's figures (PNG) into ``out_dir`` (default sweep_dir/figures)."""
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
        if name not in NOT_METRICS
        and name not in swept
        and numeric[name] is not None
        and np.isfinite(numeric[name][completed]).any()
    ]
    note = f"{int(np.count_nonzero(completed))} completed cases" + (
        f", {failed} failed (not drawn)" if failed else ""
    )
    paths = []
    for metric in metrics:
        values = numeric[metric]
        paths.append(
            _against_parameters(metric, values, parameters, numeric, completed, note, out_dir)
        )
        if len(parameters) == 2:
            paths.append(_map(metric, values, parameters, numeric, completed, note, out_dir))
    return paths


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


def _against_parameters(
    metric: str,
    values: np.ndarray,
    parameters: list[str],
    numeric: dict[str, np.ndarray | None],
    completed: np.ndarray,
    note: str,
    out_dir: Path,
) -> Path:
    figure, axes = _new_figure(4.2 * max(len(parameters), 1) + 0.6, 3.8, max(len(parameters), 1))
    for k, (axis, parameter) in enumerate(zip(axes, parameters, strict=False)):
        x = numeric[parameter]
        other = parameters[1 - k] if len(parameters) == 2 else None
        colour = numeric[other][completed] if other else None
        style = {"c": colour, "cmap": "viridis"} if other else {"color": "#1f5fbf"}
        points = axis.scatter(x[completed], values[completed], s=28, zorder=3, **style)
        if other is not None:
            figure.colorbar(points, ax=axis, label=other)
        axis.set_xlabel(parameter)
        axis.set_ylabel(metric)
    figure.suptitle(f"{metric} against each parameter\n{note}", fontsize=11)
    return _save(figure, out_dir / f"sweep_{_slug(metric)}.png")


def _map(
    metric: str,
    values: np.ndarray,
    parameters: list[str],
    numeric: dict[str, np.ndarray | None],
    completed: np.ndarray,
    note: str,
    out_dir: Path,
) -> Path:
    x, y = (numeric[p] for p in parameters)
    keep = completed & np.isfinite(values)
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
    axis.set_xlabel(parameters[0])
    axis.set_ylabel(parameters[1])
    figure.suptitle(f"{metric}\n{note}", fontsize=11)
    return _save(figure, out_dir / f"sweep_map_{_slug(metric)}.png")
