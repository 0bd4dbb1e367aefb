"""Rerun recordings (.rrd) of a run: in bulk from a results directory, or live from the loop.

Both paths log the same entities through the same column builder (``_send_steps``), so a live
recording and a bulk one of the same run hold the same data. Nothing here spawns or connects to
a viewer: recordings go to a file sink only (open them with ``rerun FILE.rrd``).

Entities (display frame: x forward, y left, z up; see frames.py), all on the ``sim_time``
timeline (a duration, seconds):

- ``world/cable``: the cable as one two-point strip per element, coloured by the element's mean
  tension; ``world/cable/nodes``: the nodes, coloured by their tension, carrying the tension
  values themselves (``tension_N``) for the selection panel;
- ``world/body`` (transform) with ``world/body/shape`` (a 2.8 m x 0.2 m cylinder for the module,
  oriented by its attitude; a sphere for a drogue);
- ``world/aircraft`` (transform, attitude recorded or from the velocity) with a box model;
- ``world/trails/aircraft``, ``world/trails/body``: one segment per step, drawn accumulated up to
  the time cursor by the blueprint's visible time range (linear in the run's length, unlike a
  whole polyline per step);
- ``plots/...``: the two end tensions, cable length, node count, and when present the body
  attitude and the aircraft's bank, airspeed and throttle;
- ``legend/tension_scale``: the colour scale, an image with labelled ticks.
"""

from __future__ import annotations

import time
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from towflight.results import RunData, StepRecord, iter_run
from towflight.viz.frames import (
    DROGUE_RADIUS_M,
    MODULE_DIAMETER_M,
    MODULE_LENGTH_M,
    aircraft_attitude,
    attitude_to_display_wxyz,
    tension_colors,
    tension_range_for,
    tension_range_from_first,
    to_display,
    wxyz_to_xyzw,
)

TIMELINE = "sim_time"
APPLICATION_ID = "towflight"

CABLE = "world/cable"
CABLE_NODES = "world/cable/nodes"
BODY = "world/body"
BODY_SHAPE = "world/body/shape"
AIRCRAFT = "world/aircraft"
AIRCRAFT_SHAPE = "world/aircraft/shape"
TRAIL_AIRCRAFT = "world/trails/aircraft"
TRAIL_BODY = "world/trails/body"
TENSION_AIRCRAFT = "plots/tension/aircraft_end"
TENSION_BODY = "plots/tension/body_end"
CABLE_LENGTH = "plots/cable/length"
NODE_COUNT = "plots/cable/node_count"
BODY_ROLL = "plots/body_attitude/roll"
BODY_PITCH = "plots/body_attitude/pitch"
BODY_YAW = "plots/body_attitude/yaw"
AIRCRAFT_BANK = "plots/aircraft/bank"
AIRCRAFT_AIRSPEED = "plots/aircraft/airspeed"
AIRCRAFT_THROTTLE = "plots/aircraft/throttle"
LEGEND = "legend/tension_scale"

AIRCRAFT_COLOR = (70, 160, 255)
BODY_COLOR = (255, 140, 40)
_TRAIL_AIRCRAFT_COLOR = (70, 160, 255, 200)
_TRAIL_BODY_COLOR = (255, 140, 40, 200)


def _aircraft_boxes() -> rr.Boxes3D:
    """A recognisable aircraft made of four boxes (fuselage, wing, tailplane, fin), ~15 m long.

    Centred near the tow point; body axes forward-left-up, so the fin points along +z.
    """
    centers = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.3), (-6.5, 0.0, 0.5), (-6.5, 0.0, 2.0)]
    half_sizes = [(7.5, 0.9, 0.9), (1.5, 9.0, 0.15), (0.8, 3.0, 0.1), (1.0, 0.1, 1.6)]
    return rr.Boxes3D(
        centers=centers,
        half_sizes=half_sizes,
        colors=[AIRCRAFT_COLOR] * 4,
        fill_mode=rr.components.FillMode.Solid,
    )


def _legend_image(tension_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The colour bar (16 x 256 RGB) and its tick positions (2-D, pixels) and labels."""
    low, high = tension_range
    values = np.linspace(low, high, 256)
    bar = np.repeat(tension_colors(values, tension_range)[np.newaxis], 16, axis=0)
    ticks = np.linspace(low, high, 5)
    positions = np.column_stack([np.linspace(0.0, 255.0, 5), np.full(5, 22.0)])
    labels = [f"{value:,.0f} N" for value in ticks]
    return bar, positions, labels


def _log_static(
    rec: rr.RecordingStream, module: bool, coupled: bool, tension_range: tuple[float, float]
) -> None:
    """What does not change in time: frame convention, shapes, styles, the colour scale.

    Series styles are logged only for the series the run has, so a drogue run or a prescribed
    path has no empty attitude or aircraft plots.
    """
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if module:
        # Cylinders3D is aligned with z; a quarter turn about y lays it along the body x axis.
        shape = rr.Cylinders3D(
            lengths=[MODULE_LENGTH_M],
            radii=[0.5 * MODULE_DIAMETER_M],
            rotation_axis_angles=[rr.RotationAxisAngle(axis=(0.0, 1.0, 0.0), degrees=90.0)],
            colors=[BODY_COLOR],
            fill_mode=rr.components.FillMode.Solid,
        )
    else:
        shape = rr.Ellipsoids3D(
            half_sizes=[(DROGUE_RADIUS_M,) * 3],
            colors=[BODY_COLOR],
            fill_mode=rr.components.FillMode.Solid,
        )
    rec.log(BODY_SHAPE, shape, static=True)
    rec.log(AIRCRAFT_SHAPE, _aircraft_boxes(), static=True)
    # Radii in UI points: the real cable (2 mm) would vanish at the kilometre scale of a view.
    rec.log(CABLE, rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(2.0)), static=True)
    rec.log(CABLE_NODES, rr.Points3D.from_fields(radii=rr.Radius.ui_points(3.0)), static=True)
    for entity, color in ((TRAIL_AIRCRAFT, _TRAIL_AIRCRAFT_COLOR), (TRAIL_BODY, _TRAIL_BODY_COLOR)):
        rec.log(
            entity,
            rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(1.5), colors=[color]),
            static=True,
        )
    series = [
        (TENSION_AIRCRAFT, "aircraft end", AIRCRAFT_COLOR),
        (TENSION_BODY, "body end", BODY_COLOR),
        (CABLE_LENGTH, "cable length (m)", (120, 200, 120)),
        (NODE_COUNT, "nodes", (200, 200, 120)),
    ]
    if module:
        series += [
            (BODY_ROLL, "body roll (deg)", (230, 90, 90)),
            (BODY_PITCH, "body pitch (deg)", (90, 200, 90)),
            (BODY_YAW, "body yaw (deg)", (90, 140, 230)),
        ]
    if coupled:
        series += [
            (AIRCRAFT_BANK, "bank (deg)", (230, 90, 90)),
            (AIRCRAFT_AIRSPEED, "airspeed (m/s)", (90, 200, 90)),
            (AIRCRAFT_THROTTLE, "throttle (%)", (200, 160, 60)),
        ]
    for entity, name, color in series:
        rec.log(entity, rr.SeriesLines(names=[name], colors=[color], widths=[2.0]), static=True)
    bar, tick_positions, labels = _legend_image(tension_range)
    rec.log(LEGEND, rr.Image(bar), static=True)
    rec.log(
        f"{LEGEND}/ticks",
        rr.Points2D(
            tick_positions,
            labels=labels,
            show_labels=True,
            radii=rr.Radius.ui_points(2.0),
            colors=[(70, 70, 70)],
        ),
        static=True,
    )


def build_blueprint(module: bool, coupled: bool) -> rrb.Blueprint:
    """The layout a recording opens on: the 3-D scene and colour scale beside the plots."""
    everything_so_far = rrb.VisibleTimeRanges(
        timeline=TIMELINE,
        start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0),
    )
    scene = rrb.Spatial3DView(
        name="Scene (x forward, z up)",
        origin="world",
        overrides={TRAIL_AIRCRAFT: everything_so_far, TRAIL_BODY: everything_so_far},
        # The camera follows the body: the scene spans kilometres, the body is 2.8 m long.
        eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, tracking_entity=BODY),
    )
    legend = rrb.Spatial2DView(
        name="Cable tension colour scale",
        origin=LEGEND,
        # Room for the tick labels under the 256 x 16 pixel bar.
        visual_bounds=rrb.VisualBounds2D(x_range=[-40.0, 296.0], y_range=[-6.0, 44.0]),
    )
    plots: list[rrb.View] = [
        rrb.TimeSeriesView(name="Tension at the ends (N)", origin="plots/tension"),
        rrb.TimeSeriesView(name="Cable length (m)", origin=CABLE_LENGTH),
        rrb.TimeSeriesView(name="Node count", origin=NODE_COUNT),
    ]
    if module:
        plots.append(rrb.TimeSeriesView(name="Body attitude (deg)", origin="plots/body_attitude"))
    if coupled:
        plots.append(rrb.TimeSeriesView(name="Aircraft", origin="plots/aircraft"))
    shares = [3.0, 1.0, 1.0] + [1.5] * (len(plots) - 3)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(scene, legend, row_shares=[8.0, 1.0]),
            rrb.Vertical(*plots, row_shares=shares),
            column_shares=[3.0, 2.0],
        ),
        collapse_panels=False,
    )


def _strips(segments: np.ndarray) -> pa.Array | np.ndarray:
    """Two-point strips (M, 2, 3) as rerun's arrow type, built with numpy offsets.

    Given a numpy array, rerun 0.41 computes the list offsets in a Python loop over the strips
    (~0.3 us each, 40 per cable level); building the arrow array directly avoids it. Falls back
    to numpy if rerun's (private) arrow type is not where 0.41 keeps it.
    """
    strip_type = getattr(rr.components.LineStrip3DBatch, "_ARROW_DATATYPE", None)
    if not isinstance(strip_type, pa.ListType):
        return segments
    flat = np.ascontiguousarray(segments, dtype=np.float32).reshape(-1)
    points = pa.FixedSizeListArray.from_arrays(pa.array(flat, type=pa.float32()), 3)
    offsets = pa.array(np.arange(0, 2 * len(segments) + 1, 2, dtype=np.int32))
    strips = pa.ListArray.from_arrays(offsets, points)
    try:
        return strips.cast(strip_type)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return segments


def _send_steps(
    rec: rr.RecordingStream,
    data: RunData,
    tension_range: tuple[float, float],
    previous: tuple[np.ndarray, np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Log the time levels of ``data`` as columns; return the last aircraft and body positions.

    ``previous`` is the (aircraft, body) display position at the level before ``data`` starts,
    so that trail segments join across flushes; None at the start of a run.
    """
    # whole nanoseconds, rounded: rerun truncates float seconds (4.1 s would land on
    # 4.099999999 s, not on the level the results files hold)
    nanoseconds = np.round(np.asarray(data.time, dtype=float) * 1e9).astype("timedelta64[ns]")
    times = [rr.TimeColumn(TIMELINE, duration=nanoseconds)]
    counts = data.node_count.astype(int)

    # Cable: gather every level's valid nodes into flat arrays, partitioned by level.
    width = data.cable_position.shape[1]
    valid = np.arange(width)[np.newaxis, :] < counts[:, np.newaxis]
    nodes = to_display(data.cable_position[valid])  # (sum n, 3)
    node_tension = data.cable_tension[valid]
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    # Element e of level k joins flat nodes i and i + 1 unless i is the last node of its level.
    last_of_level = np.zeros(nodes.shape[0], dtype=bool)
    last_of_level[starts + counts - 1] = True
    element = np.flatnonzero(~last_of_level)
    segments = np.stack([nodes[element], nodes[element + 1]], axis=1)  # (sum n-1, 2, 3)
    element_tension = 0.5 * (node_tension[element] + node_tension[element + 1])
    rec.send_columns(
        CABLE,
        indexes=times,
        columns=rr.LineStrips3D.columns(
            strips=_strips(segments), colors=tension_colors(element_tension, tension_range)
        ).partition(lengths=counts - 1),
    )
    rec.send_columns(
        CABLE_NODES,
        indexes=times,
        columns=[
            *rr.Points3D.columns(
                positions=nodes, colors=tension_colors(node_tension, tension_range)
            ).partition(lengths=counts),
            # An arrow array, not numpy: rerun wraps each element of a numpy array in its own
            # list first, which costs ~50 us per level.
            *rr.AnyValues.columns(tension_N=pa.array(node_tension, type=pa.float64())).partition(
                lengths=counts
            ),
        ],
    )

    body = to_display(data.body_position)
    aircraft = to_display(data.aircraft_position)
    if data.body_attitude is not None:
        body_quaternion = wxyz_to_xyzw(attitude_to_display_wxyz(*data.body_attitude.T))
        body_columns = rr.Transform3D.columns(translation=body, quaternion=body_quaternion)
    else:
        body_columns = rr.Transform3D.columns(translation=body)
    rec.send_columns(BODY, indexes=times, columns=body_columns)
    aircraft_quaternion = wxyz_to_xyzw(attitude_to_display_wxyz(*aircraft_attitude(data).T))
    rec.send_columns(
        AIRCRAFT,
        indexes=times,
        columns=rr.Transform3D.columns(translation=aircraft, quaternion=aircraft_quaternion),
    )

    # Trails: segment k runs from the previous level's position to this one's (the first level
    # of a run gets a zero-length segment so that every level is present).
    for entity, points, index in ((TRAIL_AIRCRAFT, aircraft, 0), (TRAIL_BODY, body, 1)):
        before = np.empty_like(points)
        before[1:] = points[:-1]
        before[0] = points[0] if previous is None else previous[index]
        rec.send_columns(
            entity,
            indexes=times,
            columns=rr.LineStrips3D.columns(strips=_strips(np.stack([before, points], axis=1))),
        )

    scalar_series = [
        (TENSION_AIRCRAFT, data.tension_aircraft_end),
        (TENSION_BODY, data.tension_body_end),
        (CABLE_LENGTH, data.cable_length),
        (NODE_COUNT, counts.astype(float)),
    ]
    if data.body_attitude is not None:
        degrees = np.degrees(data.body_attitude)
        scalar_series += [(BODY_ROLL, degrees[:, 0]), (BODY_PITCH, degrees[:, 1])]
        scalar_series += [(BODY_YAW, degrees[:, 2])]
    if data.is_coupled:
        scalar_series += [
            (AIRCRAFT_BANK, np.degrees(data.aircraft_attitude[:, 0])),
            (AIRCRAFT_AIRSPEED, data.aircraft_airspeed),
            (AIRCRAFT_THROTTLE, 100.0 * data.aircraft_throttle),
        ]
    for entity, values in scalar_series:
        rec.send_columns(
            entity,
            indexes=times,
            columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
        )
    return aircraft[-1], body[-1]


def _open(rrd_path: Path, module: bool, coupled: bool) -> rr.RecordingStream:
    """A recording stream writing to ``rrd_path`` only (never a viewer), with the blueprint."""
    rrd_path = Path(rrd_path)
    rrd_path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid4()))
    rec.save(rrd_path, default_blueprint=build_blueprint(module, coupled))
    return rec


def write_recording(
    results_dir: Path, rrd_path: Path, tension_range: tuple[float, float] | None = None
) -> None:
    """Log a finished run (a results directory) to ``rrd_path`` in bulk with ``send_columns``,
    one chunk of levels at a time (memory bounded by a chunk, whatever the run's length).

    ``tension_range`` fixes the cable colour scale (N); by default it spans the run's tensions.
    """
    results_dir = Path(results_dir)
    pieces = iter_run(results_dir)
    first = next(pieces, None)
    if first is None:
        raise ValueError(f"{results_dir}: no time level to record")
    if tension_range is None:
        low, high = np.inf, -np.inf
        for piece in iter_run(results_dir):  # a first pass, chunk by chunk
            finite = piece.cable_tension[np.isfinite(piece.cable_tension)]
            if finite.size:
                low, high = min(low, float(finite.min())), max(high, float(finite.max()))
        tension_range = tension_range_for(np.array([low, high]))
    rec = _open(rrd_path, first.has_body_attitude, first.is_coupled)
    rec.send_recording_name(first.scenario_name)
    _log_static(rec, first.has_body_attitude, first.is_coupled, tension_range)
    previous = _send_steps(rec, first, tension_range, None)
    for piece in pieces:
        previous = _send_steps(rec, piece, tension_range, previous)
    rec.flush()
    rec.disconnect()


def write_run_data(
    data: RunData, rrd_path: Path, tension_range: tuple[float, float] | None = None
) -> None:
    """Log a whole run already in memory to ``rrd_path`` (what ``write_recording`` does)."""
    scale = tension_range if tension_range is not None else tension_range_for(data.cable_tension)
    rec = _open(rrd_path, data.has_body_attitude, data.is_coupled)
    rec.send_recording_name(data.scenario_name)
    _log_static(rec, data.has_body_attitude, data.is_coupled, scale)
    _send_steps(rec, data, scale, None)
    rec.flush()
    rec.disconnect()


class LiveRecording:
    """Observer writing a recording while the simulation runs (``__call__`` once per level).

    Step records are kept and logged in columns every ``flush_every`` levels, every
    ``flush_seconds`` of wall time and at ``close()``: per step this costs a list append,
    plus a share of one flush (a few ms for hundreds of levels); a failed run, or a killed
    one, leaves the levels flushed so far in the file.

    The cable colour scale must be fixed before the first flush: pass ``tension_range`` (N), or
    it is taken from the first level (``tension_range_from_first``).
    """

    def __init__(
        self,
        rrd_path: Path,
        tension_range: tuple[float, float] | None = None,
        flush_every: int = 500,
        scenario_name: str = "towflight run",
        flush_seconds: float = 1.0,
    ) -> None:
        self.rrd_path = Path(rrd_path)
        self.tension_range = tension_range
        self.flush_every = max(1, int(flush_every))
        self.flush_seconds = float(flush_seconds)
        self._last_flush = time.perf_counter()
        self.scenario_name = scenario_name
        self._pending: list[StepRecord] = []
        self._rec: rr.RecordingStream | None = None
        self._previous: tuple[np.ndarray, np.ndarray] | None = None
        self._module = False
        self._coupled = False
        self.steps_logged = 0
        #: wall time spent inside __call__ and flushes, s (for the overhead report)
        self.time_spent_s = 0.0

    def __call__(self, record: StepRecord) -> None:
        """Keep one time level; log the kept ones when ``flush_every`` have gathered."""
        started = time.perf_counter()
        # Kept by reference: StepRecord is frozen and the loop builds fresh arrays for every
        # level (it keeps the records itself), so nothing here changes after the call.
        self._pending.append(record)
        if (
            len(self._pending) >= self.flush_every
            or started - self._last_flush >= self.flush_seconds
        ):
            self.flush()
        self.time_spent_s += time.perf_counter() - started

    def flush(self) -> None:
        """Log the kept time levels now."""
        if not self._pending:
            return
        data = RunData.from_records(self._pending, self.scenario_name)
        if self._rec is None:
            self._module = data.has_body_attitude
            self._coupled = data.is_coupled
            if self.tension_range is None:
                self.tension_range = tension_range_from_first(data.cable_tension[0])
            self._rec = _open(self.rrd_path, self._module, self._coupled)
            self._rec.send_recording_name(self.scenario_name)
            _log_static(self._rec, self._module, self._coupled, self.tension_range)
        assert self.tension_range is not None
        self._previous = _send_steps(self._rec, data, self.tension_range, self._previous)
        self.steps_logged += data.steps
        self._pending = []
        self._rec.flush()  # on disk now: a kill keeps the recording up to here
        self._last_flush = time.perf_counter()

    def close(self) -> None:
        """Log what is left and close the file."""
        started = time.perf_counter()
        self.flush()
        if self._rec is not None:
            self._rec.flush()
            self._rec.disconnect()
            self._rec = None
        self.time_spent_s += time.perf_counter() - started

    def __enter__(self) -> LiveRecording:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
