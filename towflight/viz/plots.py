"""Static figures of a run (PNG, matplotlib Agg), after the paper's figures 2 to 8.

The paths are drawn as seen from above: x (along the initial heading) to the right of the page
and y (to the right of the initial heading) pointing DOWN the page, so that the picture is a
true top view (a right turn is clockwise, as a pilot would see it on a map). The paper does not
say which way its y axis points; the figures say so in their subtitle.

The style (fonts, grid, colours) is viz/style.py's, shared with the comparison's figures; only
matplotlib's object interface is used (no pyplot), safe in threads and headless.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.ticker import FuncFormatter, MaxNLocator

from towflight.results import RunData, load_run
from towflight.viz.frames import aircraft_attitude
from towflight.viz.series_figures import write_group_figures
from towflight.viz.style import (
    AIRCRAFT_COLOR,
    BODY_COLOR,
    THIRD_COLOR,
    run_title,
    save,
    stacked_figure,
)

#: File names of the figures, in the order they are written (optional ones only when present).
PATH_FIGURE = "path_xy.png"
TENSION_FIGURE = "tension.png"
DETAIL_FIGURE = "path_detail.png"
CABLE_FIGURE = "cable_length.png"
ALTITUDE_FIGURE = "altitude.png"
ATTITUDE_FIGURE = "body_attitude.png"
AIRCRAFT_FIGURE = "aircraft_state.png"

_THOUSANDS = FuncFormatter(lambda value, _pos: f"{value:,.0f}")


def _time_marks(duration: float) -> float:
    """A round interval (s) giving about six marks along the run."""
    raw = max(duration / 6.0, 1e-9)
    exponent = 10.0 ** math.floor(math.log10(raw))
    for mantissa in (1.0, 2.0, 5.0, 10.0):
        if mantissa * exponent >= raw:
            return mantissa * exponent
    return 10.0 * exponent


def _mark_times(axis, data: RunData, x: np.ndarray, y: np.ndarray, color: str) -> None:
    """Dots and labels 't = ... s' along a path at round times."""
    step = _time_marks(float(data.time[-1] - data.time[0]))
    marks = np.arange(math.ceil(data.time[0] / step) * step, data.time[-1] + 1e-9, step)
    for mark in marks[1:]:
        k = int(np.argmin(np.abs(data.time - mark)))
        axis.plot(x[k], y[k], "o", color=color, markersize=3.5, zorder=4)
        axis.annotate(
            f"{mark:g} s",
            (x[k], y[k]),
            textcoords="offset points",
            xytext=(5, 4),
            fontsize=8,
            color=color,
        )


def _path_figure(data: RunData, path: Path) -> Path:
    figure, (axis,) = stacked_figure(8.0, 7.0)
    ax, ay = data.aircraft_position[:, 0], data.aircraft_position[:, 1]
    bx, by = data.body_position[:, 0], data.body_position[:, 1]
    axis.plot(ax, ay, "-", color=AIRCRAFT_COLOR, lw=2.0, label="aircraft (tow point)")
    axis.plot(bx, by, ":", color=BODY_COLOR, lw=2.2, label="towed body")
    axis.plot(ax[0], ay[0], "o", color=AIRCRAFT_COLOR, ms=7, label="start (t = 0)")
    axis.plot(bx[0], by[0], "o", color=BODY_COLOR, ms=7)
    axis.plot(ax[-1], ay[-1], "s", color=AIRCRAFT_COLOR, ms=7, label="end")
    axis.plot(bx[-1], by[-1], "s", color=BODY_COLOR, ms=7)
    _mark_times(axis, data, ax, ay, AIRCRAFT_COLOR)
    axis.set_aspect("equal", adjustable="datalim")
    axis.invert_yaxis()  # y (to the right of the heading) down the page: a view from above
    axis.set_xlabel("x, along the initial heading (m)")
    axis.set_ylabel("y, to the right of the initial heading (m)  ↓")
    axis.xaxis.set_major_formatter(_THOUSANDS)
    axis.yaxis.set_major_formatter(_THOUSANDS)
    axis.legend(loc="best")
    run_title(figure, "Aircraft and body paths", data, "seen from above, y pointing down the page")
    return save(figure, path)


def _tension_figure(data: RunData, path: Path) -> Path:
    figure, (axis,) = stacked_figure(9.0, 4.8)
    axis.plot(data.time, data.tension_aircraft_end, "-", color=AIRCRAFT_COLOR, lw=1.8)
    axis.plot(data.time, data.tension_body_end, ":", color=BODY_COLOR, lw=2.2)
    axis.lines[0].set_label("at the aircraft end (s = L)")
    axis.lines[1].set_label("at the body end (s = 0)")
    axis.set_xlabel("time (s)")
    axis.set_ylabel("cable tension (N)")
    axis.yaxis.set_major_formatter(_THOUSANDS)
    axis.set_xlim(data.time[0], data.time[-1])
    axis.legend(loc="best")
    run_title(figure, "Tension at both ends of the cable", data)
    return save(figure, path)


def cross_track_offset(data: RunData, window: slice) -> np.ndarray:
    """Signed horizontal distance (m) of the body from the aircraft's path, + to the right.

    For each body position in ``window`` the nearest point of the aircraft's path flown up to
    that moment (the body follows where the aircraft has been) is found on the polyline's
    segments, not only its vertices, so the offset is not polluted by the spacing of steps.
    """
    aircraft = data.aircraft_position[:, :2]
    offsets = []
    for k in range(data.steps)[window]:
        body = data.body_position[k, :2]
        start, end = aircraft[: k + 1][:-1], aircraft[: k + 1][1:]
        if len(start) == 0:
            offsets.append(float(np.linalg.norm(body - aircraft[0])))
            continue
        direction = end - start
        length2 = np.einsum("ij,ij->i", direction, direction)
        fraction = np.clip(
            np.einsum("ij,ij->i", body - start, direction) / np.maximum(length2, 1e-12), 0, 1
        )
        nearest = start + fraction[:, None] * direction
        distance = np.linalg.norm(body - nearest, axis=1)
        i = int(np.argmin(distance))
        offset = body - nearest[i]
        # z is down, so positive (dx * oy - dy * ox) means the body is to the right.
        side = np.sign(direction[i, 0] * offset[1] - direction[i, 1] * offset[0]) or 1.0
        offsets.append(float(side * distance[i]))
    return np.array(offsets)


def _detail_window(data: RunData) -> slice:
    """Where the paper's figure 8 looks: from just before the end of the last turn to the end.

    The last turn ends at the last level where the aircraft's heading still changes (more than
    0.1 deg/s); the window starts 5 s before it. Runs without a turn, or whose last turn ends
    early, show their last 40 %. At least ten levels are shown.
    """
    attitude = aircraft_attitude(data)
    heading = np.unwrap(attitude[:, 2])
    rate = np.abs(np.gradient(heading, data.time)) if data.steps > 1 else np.zeros(1)
    turning = np.flatnonzero(rate > np.radians(0.1))
    start = int(0.6 * data.steps)
    if turning.size and turning[-1] < data.steps - 10:
        end_of_turn = data.time[turning[-1]]
        start = int(np.searchsorted(data.time, end_of_turn - 5.0))
    start = min(start, max(data.steps - 10, 0))
    return slice(start, data.steps)


def _grouped_formatter(values: np.ndarray) -> FuncFormatter:
    """Thousands separators, with as many decimals as the span of the values needs."""
    finite = values[np.isfinite(values)]
    span = float(finite.max() - finite.min()) if finite.size else 1.0
    decimals = 0 if span >= 50 else 1 if span >= 5 else 2 if span >= 0.5 else 3
    return FuncFormatter(lambda value, _pos: f"{value:,.{decimals}f}")


def _detail_figure(data: RunData, path: Path) -> Path:
    window = _detail_window(data)
    figure, (top, bottom) = stacked_figure(9.0, 8.0, rows=2, sharex=False)
    ax, ay = data.aircraft_position[window, 0], data.aircraft_position[window, 1]
    bx, by = data.body_position[window, 0], data.body_position[window, 1]
    top.plot(ax, ay, "-", color=AIRCRAFT_COLOR, lw=2.0, label="aircraft")
    top.plot(bx, by, ":", color=BODY_COLOR, lw=2.4, label="towed body")
    top.invert_yaxis()
    top.set_xlabel("x (m)")
    top.set_ylabel("y, right (m)  ↓")
    top.xaxis.set_major_formatter(_grouped_formatter(np.concatenate([ax, bx])))
    top.yaxis.set_major_formatter(_grouped_formatter(np.concatenate([ay, by])))
    top.set_title(
        f"Path from t = {data.time[window][0]:.0f} s to {data.time[-1]:.0f} s "
        "(axes not to the same scale, to show the swing)",
        fontsize=10.5,
        fontweight="normal",
    )
    top.legend(loc="best")
    offset = cross_track_offset(data, window)
    bottom.axhline(0.0, color=AIRCRAFT_COLOR, lw=1.6, label="aircraft's path")
    bottom.plot(data.time[window], offset, ":", color=BODY_COLOR, lw=2.4, label="towed body")
    bottom.fill_between(data.time[window], 0.0, offset, color=BODY_COLOR, alpha=0.12, lw=0)
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("body offset from the aircraft's path (m)\n← left   |   right →")
    bottom.set_xlim(data.time[window][0], data.time[-1])
    bottom.legend(loc="best")
    run_title(figure, "The body swinging about the aircraft's path (end of the run)", data)
    return save(figure, path)


def _cable_figure(data: RunData, path: Path) -> Path:
    figure, (top, bottom) = stacked_figure(9.0, 5.6, rows=2)
    top.plot(data.time, data.cable_length, "-", color=THIRD_COLOR, lw=2.0)
    top.set_ylabel("unstretched length L (m)")
    top.yaxis.set_major_formatter(_THOUSANDS)
    bottom.step(data.time, data.node_count, where="post", color="#6a4c9c", lw=1.8)
    bottom.set_ylabel("nodes")
    bottom.yaxis.set_major_locator(MaxNLocator(integer=True))
    bottom.set_xlabel("time (s)")
    bottom.set_xlim(data.time[0], data.time[-1])
    run_title(figure, "Cable length and node count", data)
    return save(figure, path)


def _altitude_figure(data: RunData, path: Path) -> Path:
    figure, (axis,) = stacked_figure(9.0, 4.6)
    axis.plot(data.time, -data.aircraft_position[:, 2], "-", color=AIRCRAFT_COLOR, lw=2.0)
    axis.plot(data.time, -data.body_position[:, 2], ":", color=BODY_COLOR, lw=2.4)
    axis.lines[0].set_label("aircraft")
    axis.lines[1].set_label("towed body")
    axis.set_xlabel("time (s)")
    axis.set_ylabel("height above the start (m), -z")
    axis.set_xlim(data.time[0], data.time[-1])
    axis.legend(loc="best")
    run_title(figure, "Height of the aircraft and the body", data)
    return save(figure, path)


def _angle_panels(
    data: RunData, path: Path, title: str, panels: list[tuple[str, np.ndarray, str]]
) -> Path:
    figure, axes = stacked_figure(9.0, 2.2 * len(panels) + 1.0, rows=len(panels))
    for axis, (label, values, color) in zip(axes, panels, strict=True):
        axis.plot(data.time, values, "-", color=color, lw=1.8)
        axis.set_ylabel(label)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(data.time[0], data.time[-1])
    run_title(figure, title, data)
    return save(figure, path)


def write_figures(results_dir: Path, out_dir: Path | None = None) -> list[Path]:
    """Write the run's figures as PNG files; return their paths.

    ``out_dir`` defaults to ``results_dir / "figures"``. Always written: path_xy.png,
    tension.png, path_detail.png, cable_length.png, altitude.png; when the run has them,
    body_attitude.png (6-DOF module), aircraft_state.png (coupled aircraft), winch.png (a winch
    model) and wind.png (a wind field) (series_figures.py).
    """
    results_dir = Path(results_dir)
    data = load_run(results_dir)
    return write_figures_for(data, results_dir / "figures" if out_dir is None else Path(out_dir))


def write_figures_for(data: RunData, out_dir: Path) -> list[Path]:
    """``write_figures`` for a run already in memory."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [
        _path_figure(data, out_dir / PATH_FIGURE),
        _tension_figure(data, out_dir / TENSION_FIGURE),
        _detail_figure(data, out_dir / DETAIL_FIGURE),
        _cable_figure(data, out_dir / CABLE_FIGURE),
        _altitude_figure(data, out_dir / ALTITUDE_FIGURE),
    ]
    if data.body_attitude is not None:
        degrees = np.degrees(data.body_attitude)
        written.append(
            _angle_panels(
                data,
                out_dir / ATTITUDE_FIGURE,
                "Attitude of the towed body",
                [
                    ("roll (deg)", degrees[:, 0], "#c0392b"),
                    ("pitch (deg)", degrees[:, 1], "#27ae60"),
                    ("yaw (deg)", np.degrees(np.unwrap(data.body_attitude[:, 2])), "#2e6fb7"),
                ],
            )
        )
    if data.is_coupled:
        written.append(
            _angle_panels(
                data,
                out_dir / AIRCRAFT_FIGURE,
                "The flown aircraft: bank, airspeed and throttle",
                [
                    ("bank (deg)", np.degrees(data.aircraft_attitude[:, 0]), "#c0392b"),
                    ("airspeed (m/s)", data.aircraft_airspeed, "#27ae60"),
                    ("throttle (%)", 100.0 * data.aircraft_throttle, "#8e6c1f"),
                ],
            )
        )
    written += write_group_figures(data, out_dir)
    return written
