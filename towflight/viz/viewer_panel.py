"""The viewer's side panel: playback and camera controls, readouts, the colour scale, plots.

The panel only builds the widgets and shows values; what the controls do is bound by the
viewer's app (viewer_app.py). Its folders: Playback (play/pause, speed, time slider, the time
readout), Camera (follow, view, marker size, reset), Cable tension (the colour scale and a plot
of the tension at both ends), for a flown aircraft Aircraft (bank, airspeed, throttle), and one
folder per optional group the run has (viz/series.py: Winch, Wind) with a plot per chart and
the group's on/off states at the cursor.
"""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot

from towflight.viz.frames import TENSION_COLORMAP
from towflight.viz.series import Chart, Group, Line
from towflight.viz.viewer_history import History, Level

SPEEDS = ("0.25", "0.5", "1", "2", "5", "10", "20", "50", "100")
UNTHROTTLED = "max"
MAX_PLOT_POINTS = 2000  # uPlot is fast, but keep messages small


def speed_label(speed: float | None) -> str:
    """The dropdown text of a speed-up ("max" for unthrottled)."""
    return UNTHROTTLED if speed is None else f"{speed:g}"


def colour_bar_html(low: float, high: float) -> str:
    """The tension colour scale as an HTML gradient with its end values."""
    from matplotlib import colormaps

    stops = ", ".join(
        "rgb({:.0f},{:.0f},{:.0f}) {:.0f}%".format(*(255 * np.array(c[:3])), 100 * f)
        for f, c in ((f, colormaps[TENSION_COLORMAP](f)) for f in np.linspace(0, 1, 9))
    )
    return (
        '<div style="padding:0 0.75em;font-size:0.8em">'
        f'<div style="height:12px;border-radius:3px;background:linear-gradient(90deg,{stops})">'
        '</div><div style="display:flex;justify-content:space-between">'
        f"<span>{low:,.0f} N</span><span>cable colour</span><span>{high:,.0f} N</span>"
        "</div></div>"
    )


def states_text(group: Group, values: dict[str, float]) -> str:
    """A group's on/off states at one level, e.g. "slip clutch slipping: **on**  \n..."."""
    return "  \n".join(
        f"{line.label}: {'**on**' if values[line.column] > 0.5 else 'off'}"
        for line in group.states
        if line.column in values
    )


class Panel:
    """The widgets of one viser server's panel over a (possibly growing) history."""

    def __init__(
        self,
        gui: viser.GuiApi,
        history: History,
        title: str,
        tension_range: tuple[float, float],
        live: bool,
        playing: bool,
        speed: float | None,
        cursor_time: float,
    ) -> None:
        self.history = history
        self.plot_length = 0  # levels in the plots as last sent
        gui.configure_theme(control_width="large", dark_mode=False)
        gui.add_markdown(f"### {title}")
        with gui.add_folder("Playback"):
            self.play = gui.add_button("Pause" if playing else "Play", icon=None)
            options = list(SPEEDS) + ([UNTHROTTLED] if live else [])
            initial = speed_label(speed)
            if initial not in options:
                options.append(initial)
            self.speed_choice = gui.add_dropdown(
                "Speed (x real time)", options, initial_value=initial
            )
            times = history.time
            end = max(times[-1], 1e-3) if len(history) else 1.0
            self.slider = gui.add_slider(
                "Time (s)",
                min=times[0] if len(history) else 0.0,
                max=end,
                step=float(times[1] - times[0]) if len(times) > 1 else 0.1,
                initial_value=cursor_time,
            )
            self.time_readout = gui.add_markdown("t = 0.0 s")
        with gui.add_folder("Camera"):
            self.follow = gui.add_dropdown("Follow", ("body", "aircraft"), initial_value="body")
            self.view = gui.add_dropdown(
                "View", ("close-up", "whole cable"), initial_value="close-up"
            )
            self.marker_scale = gui.add_slider(
                "Enlarge body, aircraft",
                min=1.0,
                max=50.0,
                step=1.0,
                initial_value=1.0,
                hint="1 = true size (the module is 2.8 m long, the cable 2 mm thick)",
            )
            self.reset = gui.add_button("Reset view")
        with gui.add_folder("Cable tension"):
            low, high = tension_range
            gui.add_html(colour_bar_html(low, high))
            self.plot = gui.add_uplot(
                data=self.plot_data(),
                series=(
                    viser.uplot.Series(label="t (s)"),
                    viser.uplot.Series(label="aircraft end (N)", stroke="#1f5fbf", width=2),
                    viser.uplot.Series(
                        label="body end (N)", stroke="#e0701a", width=2, dash=(6.0, 4.0)
                    ),
                ),
                title="Tension at the ends",
                scales={"x": viser.uplot.Scale(time=False)},
                aspect=1.6,
            )
        self.bank = self.airspeed = self.throttle = None  # type: ignore[assignment]
        if history.coupled:
            with gui.add_folder("Aircraft"):
                self.bank = gui.add_number("Bank (deg)", 0.0, disabled=True)
                self.airspeed = gui.add_number("Airspeed (m/s)", 0.0, disabled=True)
                self.throttle = gui.add_slider("Throttle (%)", 0.0, 100.0, 0.1, 0.0, disabled=True)
        #: per optional group (the winch, the wind): its charts' plots and its states' readout
        self.group_plots: dict[str, list[tuple[Chart, viser.GuiUplotHandle]]] = {}
        self.group_states: dict[str, viser.GuiMarkdownHandle] = {}
        for group in history.groups:
            with gui.add_folder(group.title):
                if group.states:
                    self.group_states[group.key] = gui.add_markdown("")
                self.group_plots[group.key] = [
                    (chart, self._add_chart(gui, chart)) for chart in self._charts(group)
                ]

    def _decimated(self, columns: list[list[float]]) -> tuple[int, tuple[np.ndarray, ...]]:
        """The level count, and time and ``columns`` of the history so far at every
        stride-th level (the plots')."""
        h = self.history
        with h.lock:
            n = len(h.time)
            stride = max(1, int(np.ceil(n / MAX_PLOT_POINTS)))
            return n, tuple(np.array(column[:n:stride]) for column in (h.time, *columns))

    def plot_data(self) -> tuple[np.ndarray, ...]:
        """The tension plot's columns (time, aircraft end, body end), decimated."""
        h = self.history
        self.plot_length, data = self._decimated([h.tension_aircraft_end, h.tension_body_end])
        return data

    def _charts(self, group: Group) -> list[Chart]:
        """The group's charts with at least one line in the history."""
        return [c for c in group.charts if any(x.column in self.history.series for x in c.lines)]

    def _chart_lines(self, chart: Chart) -> list[Line]:
        return [line for line in chart.lines if line.column in self.history.series]

    def _add_chart(self, gui: viser.GuiApi, chart: Chart) -> viser.GuiUplotHandle:
        series = [viser.uplot.Series(label="t (s)")] + [
            viser.uplot.Series(label=f"{line.label} ({chart.unit})", stroke=line.color, width=2)
            for line in self._chart_lines(chart)
        ]
        return gui.add_uplot(
            data=self.chart_data(chart),
            series=tuple(series),
            title=chart.heading,
            scales={"x": viser.uplot.Scale(time=False)},
            aspect=2.0,
        )

    def chart_data(self, chart: Chart) -> tuple[np.ndarray, ...]:
        """An optional chart's columns (time, then its lines), decimated."""
        series = self.history.series
        return self._decimated([series[line.column] for line in self._chart_lines(chart)])[1]

    def refresh_plots(self) -> None:
        """Send the plots the levels added since the last refresh."""
        self.plot.data = self.plot_data()
        for plots in self.group_plots.values():
            for chart, handle in plots:
                handle.data = self.chart_data(chart)

    def show(self, level: Level) -> None:
        """The readouts at ``level``."""
        aircraft_end, body_end = level.tension_ends
        self.time_readout.content = (
            f"**t = {level.time:.1f} s** of {level.end_time:.1f} s  \n"
            f"tension: aircraft end {aircraft_end:,.0f} N, body end {body_end:,.0f} N"
            f"  \ncable length {level.cable_length:,.1f} m, {len(level.nodes)} nodes"
        )
        if level.coupled is not None:
            self.bank.value = round(level.coupled[0], 2)
            self.airspeed.value = round(level.coupled[1], 2)
            self.throttle.value = float(np.clip(100.0 * level.coupled[2], 0.0, 100.0))
        for group in self.history.groups:
            if group.key in self.group_states:
                self.group_states[group.key].content = states_text(group, level.optional)
