"""The 3-D entities of a rerun recording, logged as columns, many time levels at a time.

The cable (one two-point strip per element, coloured by tension) and its nodes (coloured, with
their tension values), the body's and the aircraft's transforms, and the trails (one segment per
level, joined across calls). Entity names and static looks are rerun_entities.py's.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import rerun as rr

from towflight.results import RunData
from towflight.viz.frames import (
    aircraft_attitude,
    attitude_to_display_wxyz,
    tension_colors,
    to_display,
    wxyz_to_xyzw,
)
from towflight.viz.rerun_entities import (
    AIRCRAFT,
    BODY,
    CABLE,
    CABLE_NODES,
    TRAIL_AIRCRAFT,
    TRAIL_BODY,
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


def _send_cable(
    rec: rr.RecordingStream,
    data: RunData,
    times: list[rr.TimeColumn],
    tension_range: tuple[float, float],
) -> None:
    counts = data.node_count.astype(int)
    # Gather every level's valid nodes into flat arrays, partitioned by level.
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


def send_scene(
    rec: rr.RecordingStream,
    data: RunData,
    times: list[rr.TimeColumn],
    tension_range: tuple[float, float],
    previous: tuple[np.ndarray, np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Log the 3-D entities at the levels of ``data``; return the last aircraft and body
    display positions.

    ``previous`` is the (aircraft, body) display position at the level before ``data`` starts,
    so that trail segments join across calls; None at the start of a run.
    """
    _send_cable(rec, data, times, tension_range)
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
    return aircraft[-1], body[-1]
