"""The one look of towflight's static figures (matplotlib, Agg): rc settings, colours, canvas.

Both the run's figures (``viz/plots.py``, ``viz/series_figures.py``) and the comparison's
(``analysis/figures.py``) are drawn through ``new_figure`` and ``save``, so they share fonts,
grid, spines and colours. Only
matplotlib's object interface is used (``Figure`` with its own Agg canvas): no pyplot, no global
backend switch, safe in threads and headless.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from towflight.results import RunData

#: the tow point's (aircraft's) colour, the towed body's, and a third line's
AIRCRAFT_COLOR = "#1f5fbf"
BODY_COLOR = "#e0701a"
THIRD_COLOR = "#3a9a4a"

STYLE = {
    "font.size": 10.5,
    "axes.titlesize": 12.5,
    "axes.titleweight": "bold",
    "axes.labelsize": 10.5,
    "axes.grid": True,
    "grid.color": "#d9d9d9",
    "grid.linewidth": 0.7,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "figure.dpi": 100,
    "savefig.dpi": 150,
}


def new_figure(width: float, height: float, rows: int = 1, columns: int = 1, **subplots: Any):
    """(figure, axes) in the style: a figure of ``width`` x ``height`` inches with its own Agg
    canvas, and its ``rows`` x ``columns`` axes as a 2-D array (``subplots`` go to
    ``Figure.subplots``: sharex, width_ratios, ...)."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context(STYLE):
        figure = Figure(figsize=(width, height), layout="constrained")
        FigureCanvasAgg(figure)
        axes = figure.subplots(rows, columns, squeeze=False, **subplots)
    return figure, axes


def stacked_figure(width: float, height: float, rows: int = 1, sharex: bool = True):
    """A new figure in the style and its ``rows`` stacked axes (a list)."""
    figure, axes = new_figure(width, height, rows, 1, sharex=sharex)
    return figure, list(axes[:, 0])


def run_title(figure, title: str, data: RunData, note: str | None = None) -> None:
    """Bold title; a grey subtitle naming the run's scenario, with an optional note."""
    from matplotlib.transforms import ScaledTranslation

    figure.suptitle(f"{title}\n", fontsize=13, fontweight="bold")
    subtitle = data.scenario_name if note is None else f"{data.scenario_name}  ·  {note}"
    # Placed a fixed distance below the top edge (in inches), on the title's empty second line,
    # so it sits right whatever the figure's height.
    below_top = ScaledTranslation(0.0, -0.30, figure.dpi_scale_trans)
    figure.text(
        0.5,
        1.0,
        subtitle,
        ha="center",
        va="top",
        color="#555555",
        fontsize=9.5,
        transform=figure.transFigure + below_top,
    )


def save(figure, path: Path, dpi: float | None = None) -> Path:
    """Write ``figure`` to ``path`` (PNG) on white, at ``dpi`` (the style's 150 if None)."""
    import matplotlib

    with matplotlib.rc_context(STYLE):
        if dpi is None:
            figure.savefig(path, facecolor="white")
        else:
            figure.savefig(path, dpi=dpi, facecolor="white")
    return path


def lighter(color: str, amount: float = 0.45) -> str:
    """``color`` blended towards white by ``amount`` (0: unchanged, 1: white)."""
    from matplotlib.colors import to_hex, to_rgb

    rgb = np.array(to_rgb(color))
    return to_hex(rgb + (1.0 - rgb) * amount)
