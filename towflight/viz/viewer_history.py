"""The viewer's run so far: growing arrays in display coordinates, filled in bulk or live.

A replay fills the history once from a ``RunData`` (``extend``); a live run appends one
``StepRecord`` per level (``append_record``, the fast path the loop waits for). The playback
thread reads it under the lock, one level at a time (``level``), as a ``Level`` snapshot.
Besides the contract's series it keeps the columns of the run's optional groups (viz/series.py:
the winch, the wind) for the panel's plots.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np

from towflight.results import RunData, StepRecord
from towflight.viz.frames import (
    aircraft_attitude,
    attitude_from_velocity,
    attitude_to_display_wxyz,
    to_display,
)
from towflight.viz.series import Group, group_columns, groups_in


@dataclass(frozen=True)
class Level:
    """One time level as the scene and the panel draw it (copies, safe outside the lock)."""

    index: int
    time: float
    end_time: float  # the last level's time (the history may still grow)
    nodes: np.ndarray  # (n, 3) display coordinates
    tension: np.ndarray  # (n,)
    aircraft: np.ndarray  # (3,)
    body: np.ndarray  # (3,)
    aircraft_wxyz: np.ndarray  # (4,)
    body_wxyz: np.ndarray | None
    aircraft_trail: np.ndarray  # (k + 1, 3)
    body_trail: np.ndarray  # (k + 1, 3)
    tension_ends: tuple[float, float]  # aircraft end, body end
    cable_length: float
    coupled: tuple[float, float, float] | None  # bank (deg), airspeed, throttle (0..1)
    optional: dict[str, float]  # the optional columns (History.series) at this level


class History:
    """The run so far, as growing arrays (thread-safe appends; readers take the lock)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.time: list[float] = []
        self.cable: list[np.ndarray] = []  # display coordinates, (n, 3) per level
        self.tension: list[np.ndarray] = []
        self._capacity = 0
        self.aircraft = np.empty((0, 3))  # display coordinates
        self.body = np.empty((0, 3))
        self.aircraft_wxyz = np.empty((0, 4))
        self.body_wxyz: np.ndarray | None = None
        self.tension_aircraft_end: list[float] = []
        self.tension_body_end: list[float] = []
        self.cable_length: list[float] = []
        self.bank_deg: list[float] = []
        self.airspeed: list[float] = []
        self.throttle: list[float] = []
        self.coupled = False
        self.module = False
        #: the optional groups of the run (viz/series.py), set by its first level
        self.groups: list[Group] = []
        #: their columns, by timeseries.csv name
        self.series: dict[str, list[float]] = {}

    def __len__(self) -> int:
        return len(self.time)

    def _grow(self, needed: int) -> None:
        """Make room for ``needed`` levels in the position arrays (capacity doubles)."""
        if needed <= self._capacity:
            return
        capacity = max(needed, 2 * self._capacity, 256)
        count = len(self.time)
        for name in ("aircraft", "body", "aircraft_wxyz", "body_wxyz"):
            old = getattr(self, name)
            if old is None:
                continue
            new = np.empty((capacity, old.shape[1]))
            new[:count] = old[:count]
            setattr(self, name, new)
        self._capacity = capacity

    def extend(self, data: RunData) -> None:
        """Append the levels of ``data`` (already in arrays)."""
        display_cable = to_display(data.cable_position)
        aircraft_wxyz = attitude_to_display_wxyz(*aircraft_attitude(data).T)
        body_wxyz = (
            attitude_to_display_wxyz(*data.body_attitude.T)
            if data.body_attitude is not None
            else None
        )
        with self.lock:
            start = len(self.time)
            if start == 0:
                self.module = body_wxyz is not None
                self.coupled = data.is_coupled
                if self.module:
                    self.body_wxyz = np.empty((0, 4))
                self.groups = groups_in(data)
                self.series = {name: [] for name in group_columns(self.groups, data)}
            self._grow(start + data.steps)
            stop = start + data.steps
            self.aircraft[start:stop] = to_display(data.aircraft_position)
            self.body[start:stop] = to_display(data.body_position)
            self.aircraft_wxyz[start:stop] = aircraft_wxyz
            if self.body_wxyz is not None and body_wxyz is not None:
                self.body_wxyz[start:stop] = body_wxyz
            for k in range(data.steps):
                n = int(data.node_count[k])
                self.cable.append(display_cable[k, :n])
                self.tension.append(data.cable_tension[k, :n])
            self.tension_aircraft_end.extend(data.tension_aircraft_end.tolist())
            self.tension_body_end.extend(data.tension_body_end.tolist())
            self.cable_length.extend(data.cable_length.tolist())
            if self.coupled:
                self.bank_deg.extend(np.degrees(data.aircraft_attitude[:, 0]).tolist())
                self.airspeed.extend(data.aircraft_airspeed.tolist())
                self.throttle.extend(data.aircraft_throttle.tolist())
            for name, values in self.series.items():
                values.extend(np.asarray(data.extra[name], dtype=float).tolist())
            # Times last: a reader that sees the new length finds everything else in place.
            self.time.extend(data.time.tolist())

    def append_record(self, record: StepRecord) -> None:
        """Append one live time level.

        A per-record fast path (the loop waits for it): a handful of small array operations,
        no intermediate RunData (``extend(RunData.from_records([record]))`` costs about 20
        times as much: 1.7 ms against 74 us a level, measured on the 31-node level turn). The
        record's outputs are read as ``RunData.from_records`` reads them
        (``StepRecord.output``, ``StepRecord.attitude``).
        """
        if not self.time:
            self.extend(RunData.from_records([record]))  # the first level sets the layout
            return
        body_angles = record.attitude("body")
        aircraft_angles = record.attitude("aircraft")
        if aircraft_angles is None:
            aircraft_angles = attitude_from_velocity(record.aircraft_velocity)
        aircraft_wxyz = attitude_to_display_wxyz(*aircraft_angles)
        body_wxyz = None if body_angles is None else attitude_to_display_wxyz(*body_angles)
        cable = to_display(record.position)
        with self.lock:
            k = len(self.time)
            self._grow(k + 1)
            self.aircraft[k] = to_display(record.aircraft_position)
            self.body[k] = to_display(record.body_position)
            self.aircraft_wxyz[k] = aircraft_wxyz
            if self.body_wxyz is not None and body_wxyz is not None:
                self.body_wxyz[k] = body_wxyz
            self.cable.append(cable)
            # a copy: the record's tension is a view of its whole node table
            self.tension.append(np.array(record.tension, dtype=float))
            self.tension_aircraft_end.append(float(record.tension[-1]))
            self.tension_body_end.append(float(record.tension[0]))
            self.cable_length.append(float(record.cable_length))
            if self.coupled:
                self.bank_deg.append(math.degrees(aircraft_angles[0]))
                self.airspeed.append(record.output("aircraft", "airspeed_m_s"))
                self.throttle.append(record.output("aircraft", "throttle"))
            for name, values in self.series.items():
                values.append(record.column(name))
            self.time.append(float(record.time))

    def level(self, k: int) -> Level:
        """Level ``k`` as copies taken under the lock."""
        with self.lock:
            return Level(
                index=k,
                time=self.time[k],
                end_time=self.time[-1],
                nodes=self.cable[k],
                tension=self.tension[k],
                aircraft=self.aircraft[k].copy(),
                body=self.body[k].copy(),
                aircraft_wxyz=self.aircraft_wxyz[k].copy(),
                body_wxyz=None if self.body_wxyz is None else self.body_wxyz[k].copy(),
                aircraft_trail=self.aircraft[: k + 1].copy(),
                body_trail=self.body[: k + 1].copy(),
                tension_ends=(self.tension_aircraft_end[k], self.tension_body_end[k]),
                cable_length=self.cable_length[k],
                coupled=(
                    (self.bank_deg[k], self.airspeed[k], self.throttle[k]) if self.coupled else None
                ),
                optional={name: values[k] for name, values in self.series.items()},
            )
