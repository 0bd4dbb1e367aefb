"""What a run produces: one ``StepRecord`` per output level, and ``RunData``, a run as arrays.

Observers (the results writer, rerun logging, the live viewer, progress) receive one
``StepRecord`` per output level from the simulation loop. ``RunData`` is the same levels
stacked into arrays, gathered from records (``RunData.from_records``) or read from a results
folder (``reader.load_run``): every viewer and plot reads a run through it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from towflight.results.layout import PAYOUT_SPEED

#: the attitude outputs of a body or an aircraft (``{prefix}_{name}`` in timeseries.csv)
ATTITUDE = ("roll_rad", "pitch_rad", "yaw_rad")


#: the columns of a level's node table (``StepRecord.nodes``, one row per node), by the
#: StepRecord property that views them: the order of cable/'s per-node arrays
#: (layout.CABLE_ARRAYS), 13 values a node
NODE_COLUMNS = {
    "arc_length": 0,
    "position": slice(1, 4),
    "tension": 4,
    "azimuth": 5,
    "depression": 6,
    "velocity_tnb": slice(7, 10),
    "velocity": slice(10, 13),
}
#: per-node float64 values of one level
VALUES_PER_NODE = 13


@dataclass
class StepRecord:
    """The whole system at one time level (fixed frame, SI units).

    Node 0 is the body end (s = 0), the last node the aircraft end (s = L). The per-node
    values are one (N, 13) array, ``nodes`` (columns ``NODE_COLUMNS``), which the properties
    ``arc_length``, ``position``, ``tension``, ``azimuth``, ``depression``, ``velocity_tnb``
    and ``velocity`` view: a level's per-node data is one array, gathered by the results
    writer with one copy. A record and its arrays are never changed once made (observers
    keep them by reference); ``from_arrays`` makes one from the seven arrays.

    The simulation loop's records are ``deferred.DeferredRecord``s: the same fields, derived
    from the level's state on first access (the results writer derives a whole flush's node
    tables in one call and never makes a record's own).
    """

    #: what derives the node table of a deferred record (none: ``nodes`` is given)
    tables: ClassVar[None] = None
    node_state: ClassVar[None] = None

    time: float
    nodes: np.ndarray  # (N, 13) the per-node values, columns NODE_COLUMNS
    cable_length: float  # unstretched length L, m
    body_position: np.ndarray  # (3,) centre of mass of the body, m
    aircraft_position: np.ndarray  # (3,) tow point, m
    aircraft_velocity: np.ndarray  # (3,) tow point velocity, m/s
    payout_speed: float  # u_c, m/s
    iterations: int  # nonlinear iterations of the step that produced this level
    body_outputs: dict[str, float] = field(default_factory=dict)
    aircraft_outputs: dict[str, float] = field(default_factory=dict)
    #: the wind at the aircraft and at the body (a wind field only; towflight/node_wind.py)
    air_outputs: dict[str, float] = field(default_factory=dict)

    @classmethod
    def from_arrays(
        cls,
        *,
        arc_length: np.ndarray,
        position: np.ndarray,
        tension: np.ndarray,
        azimuth: np.ndarray,
        depression: np.ndarray,
        velocity_tnb: np.ndarray,
        velocity: np.ndarray,
        **scalars: object,
    ) -> StepRecord:
        """A record from its seven per-node arrays (each copied into the node table) and the
        other fields by name."""
        nodes = np.empty((np.shape(arc_length)[0], VALUES_PER_NODE))
        for name, value in (
            ("arc_length", arc_length),
            ("position", position),
            ("tension", tension),
            ("azimuth", azimuth),
            ("depression", depression),
            ("velocity_tnb", velocity_tnb),
            ("velocity", velocity),
        ):
            nodes[:, NODE_COLUMNS[name]] = value
        return cls(nodes=nodes, **scalars)  # type: ignore[arg-type]

    @property
    def arc_length(self) -> np.ndarray:
        """(N,) unstretched s from the body end, m."""
        return self.nodes[:, 0]

    @property
    def position(self) -> np.ndarray:
        """(N, 3) node positions, m."""
        return self.nodes[:, 1:4]

    @property
    def tension(self) -> np.ndarray:
        """(N,) T, N."""
        return self.nodes[:, 4]

    @property
    def azimuth(self) -> np.ndarray:
        """(N,) theta, rad."""
        return self.nodes[:, 5]

    @property
    def depression(self) -> np.ndarray:
        """(N,) phi, rad."""
        return self.nodes[:, 6]

    @property
    def velocity_tnb(self) -> np.ndarray:
        """(N, 3) u_t, u_n, u_b, m/s."""
        return self.nodes[:, 7:10]

    @property
    def velocity(self) -> np.ndarray:
        """(N, 3) node velocity in the fixed frame, m/s."""
        return self.nodes[:, 10:13]

    @property
    def node_count(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def body_at_end(self) -> bool:
        """Is ``body_position`` the cable's end, ``position[0]`` (a point body, deferred)?"""
        return False

    def body_position_at(self, end_position: np.ndarray) -> np.ndarray:
        """The body's centre given the cable's end (this level's ``position[0]``, as the
        writer derives it)."""
        return self.body_position

    def output(self, prefix: str, name: str) -> float:
        """The body's (``prefix`` "body") or aircraft's ("aircraft") output ``name``, looked
        up by its timeseries.csv column (``{prefix}_{name}``) or by ``name``; NaN if absent."""
        outputs = self.body_outputs if prefix == "body" else self.aircraft_outputs
        return float(outputs.get(f"{prefix}_{name}", outputs.get(name, math.nan)))

    def column(self, name: str) -> float:
        """The value of the optional timeseries.csv column ``name`` (an output of the body or
        the tow point, e.g. a winch's, or the payout speed); NaN if absent."""
        if name == PAYOUT_SPEED:
            return float(self.payout_speed)
        value = self.body_outputs.get(name, self.aircraft_outputs.get(name, math.nan))
        return float(value)

    def attitude(self, prefix: str) -> tuple[float, float, float] | None:
        """Roll, pitch, yaw (rad) of the body or the aircraft; None when not recorded."""
        roll, pitch, yaw = (self.output(prefix, name) for name in ATTITUDE)
        return None if math.isnan(roll + pitch + yaw) else (roll, pitch, yaw)


class StepObserver(Protocol):
    """Anything that wants to see the run as it goes (called once per time level)."""

    def __call__(self, record: StepRecord) -> None: ...


@dataclass
class RunData:
    """One run as arrays, physics frame, SI units. S time levels, N the largest node count.

    Optional series are None when the run does not have them (e.g. no body attitude for a
    drogue, no aircraft attitude for a prescribed path).
    """

    time: np.ndarray  # (S,)
    node_count: np.ndarray  # (S,) int
    cable_position: np.ndarray  # (S, N, 3), NaN past each level's node count
    cable_tension: np.ndarray  # (S, N)
    tension_aircraft_end: np.ndarray  # (S,)
    tension_body_end: np.ndarray  # (S,)
    cable_length: np.ndarray  # (S,)
    aircraft_position: np.ndarray  # (S, 3)
    body_position: np.ndarray  # (S, 3)
    aircraft_velocity: np.ndarray | None = None  # (S, 3)
    body_attitude: np.ndarray | None = None  # (S, 3) roll, pitch, yaw, rad
    aircraft_attitude: np.ndarray | None = None  # (S, 3) roll, pitch, yaw, rad
    aircraft_airspeed: np.ndarray | None = None  # (S,) m/s
    aircraft_throttle: np.ndarray | None = None  # (S,) 0..1
    scenario_name: str = "towflight run"
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        """Number of time levels S."""
        return int(self.time.shape[0])

    @property
    def is_coupled(self) -> bool:
        """True for a run with a flown aircraft (bank, airspeed and throttle recorded)."""
        return (
            self.aircraft_attitude is not None
            and self.aircraft_airspeed is not None
            and self.aircraft_throttle is not None
        )

    @property
    def has_body_attitude(self) -> bool:
        """True when the body is the 6-DOF module (its attitude is recorded)."""
        return self.body_attitude is not None

    def slice(self, start: int, stop: int) -> RunData:
        """Time levels [start, stop) as a new RunData sharing nothing mutable with this one."""

        def cut(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else a[start:stop]

        return RunData(
            time=self.time[start:stop],
            node_count=self.node_count[start:stop],
            cable_position=self.cable_position[start:stop],
            cable_tension=self.cable_tension[start:stop],
            tension_aircraft_end=self.tension_aircraft_end[start:stop],
            tension_body_end=self.tension_body_end[start:stop],
            cable_length=self.cable_length[start:stop],
            aircraft_position=self.aircraft_position[start:stop],
            body_position=self.body_position[start:stop],
            aircraft_velocity=cut(self.aircraft_velocity),
            body_attitude=cut(self.body_attitude),
            aircraft_attitude=cut(self.aircraft_attitude),
            aircraft_airspeed=cut(self.aircraft_airspeed),
            aircraft_throttle=cut(self.aircraft_throttle),
            scenario_name=self.scenario_name,
            extra={k: v[start:stop] for k, v in self.extra.items()},
        )

    @classmethod
    def from_records(
        cls, records: Sequence[StepRecord], scenario_name: str = "towflight run"
    ) -> RunData:
        """Gather live step records into arrays (the same layout as a results directory)."""
        if not records:
            raise ValueError("no step records to gather")
        steps = len(records)
        width = max(r.node_count for r in records)
        cable_position = np.full((steps, width, 3), np.nan)
        cable_tension = np.full((steps, width), np.nan)
        for k, r in enumerate(records):
            cable_position[k, : r.node_count] = r.position
            cable_tension[k, : r.node_count] = r.tension

        def series(prefix: str, names: Sequence[str]) -> np.ndarray | None:
            values = np.array([[r.output(prefix, n) for n in names] for r in records])
            return None if np.isnan(values).any() else values

        # The optional columns, as the results writer lays them out: the first level's outputs
        # (NaN where a later level lacks one) and the payout speed.
        first = records[0]
        names = dict.fromkeys((PAYOUT_SPEED, *first.body_outputs, *first.aircraft_outputs))
        extra = {name: np.array([r.column(name) for r in records], dtype=float) for name in names}
        airspeed = series("aircraft", ("airspeed_m_s",))
        throttle = series("aircraft", ("throttle",))
        return cls(
            time=np.array([r.time for r in records], dtype=float),
            node_count=np.array([r.node_count for r in records], dtype=int),
            cable_position=cable_position,
            cable_tension=cable_tension,
            tension_aircraft_end=np.array([r.tension[-1] for r in records], dtype=float),
            tension_body_end=np.array([r.tension[0] for r in records], dtype=float),
            cable_length=np.array([r.cable_length for r in records], dtype=float),
            aircraft_position=np.array([r.aircraft_position for r in records], dtype=float),
            body_position=np.array([r.body_position for r in records], dtype=float),
            aircraft_velocity=np.array([r.aircraft_velocity for r in records], dtype=float),
            body_attitude=series("body", ATTITUDE),
            aircraft_attitude=series("aircraft", ATTITUDE),
            aircraft_airspeed=None if airspeed is None else airspeed[:, 0],
            aircraft_throttle=None if throttle is None else throttle[:, 0],
            scenario_name=scenario_name,
            extra=extra,
        )
