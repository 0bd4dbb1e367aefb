"""The loop's records: a level's state kept as the step left it, its values derived when read.

Everything a ``StepRecord`` holds follows from what the loop already has at an output level:
the unknowns x (the body's state, then the node states T, theta, phi, u_t, u_n, u_b node
after node), the mesh, the damped cable's strain, the tow point's and the winch's states and
the step's iteration count. A ``DeferredRecord`` keeps references to those (``LevelState``:
none of them is ever changed once the level is made) and derives each field on first access,
by the same arithmetic as an eager record's (the node table by ``NodeTables.table``, the
body's position by ``TowedBody.position``, the outputs by the models' ``outputs``), so an
observer reads the same values bit for bit. A run pays at a level for a few references; the
results writer derives the node tables of a whole flush in one compiled call
(``NodeTables.into``, from ``node_state``) and never makes a record's own table; a live viewer
that reads ``position`` pays for that level's table then.
"""

from __future__ import annotations

from collections.abc import Sequence
from operator import attrgetter, itemgetter
from typing import Any, Protocol

import numpy as np

from towflight.cable.node_tables import joined_floats
from towflight.results.records import StepRecord


class NodeState:
    """A level's cable, what its node table is derived from (references, never changed).

    arc_length: (N,) the mesh, s from the body end; states: (6 N,) the node unknowns
    node-major (T, theta, phi, u_t, u_n, u_b a node); strain: (N,) the damped cable's strain,
    or None for eT; aircraft_position: (3,) the tow point, where the positions start.
    """

    __slots__ = ("aircraft_position", "arc_length", "states", "strain")

    def __init__(
        self,
        arc_length: np.ndarray,
        states: np.ndarray,
        strain: np.ndarray | None,
        aircraft_position: np.ndarray,
    ) -> None:
        self.arc_length = arc_length
        self.states = states
        self.strain = strain
        self.aircraft_position = aircraft_position


class NodeTables(Protocol):
    """What derives node tables from ``NodeState``s (cable/node_tables.py's ``CableTables``):
    one level's, or many levels' at once, the same values bit for bit."""

    def table(self, state: NodeState) -> np.ndarray:
        """The level's (N, 13) node table (columns ``records.NODE_COLUMNS``)."""
        ...

    def into(  # noqa: PLR0913
        self,
        arc_lengths: Sequence[np.ndarray],
        unknowns: Sequence[np.ndarray],
        n_body: int,
        strains: Sequence[np.ndarray | None],
        aircraft_positions: Sequence[np.ndarray] | np.ndarray,
        columns: tuple[np.ndarray, ...],
        first: int,
    ) -> None:
        """Many levels' tables (level k: its mesh, its unknowns x, ``n_body`` of them the
        body's, its strain or None, its tow point) written into ``columns`` (cable/'s seven
        per-node arrays, in ``layout.CABLE_ARRAYS``'s order, (rows, width[, 3])) from row
        ``first`` on, NaN past each level's node count."""
        ...


class RunContext:
    """What every record of a run shares: the table maker, the body (its ``position`` and
    ``outputs``), the body's unknowns (the first ``n_body`` of x) and whether the body's
    centre is the cable's end (``centre_at_end``: a point body)."""

    __slots__ = ("body", "body_at_end", "n_body", "tables")

    def __init__(self, tables: NodeTables, body: Any, n_body: int) -> None:  # noqa: ANN401
        self.tables = tables
        self.body = body
        self.n_body = int(n_body)
        self.body_at_end = bool(getattr(body, "centre_at_end", False))


class DeferredRecord(StepRecord):
    """A ``StepRecord`` whose fields are derived from the level's state on first access.

    ``tow``: the tow point's state (time, position, velocity, outputs); ``winch``: the
    winch's (payout_speed, outputs()); ``x``: the unknowns; ``arc_length``: the mesh;
    ``strain``: the damped cable's strain or None; ``iterations``: the step's.
    """

    __slots__ = (
        "_air",
        "_aircraft_outputs",
        "_arc_length",
        "_body_outputs",
        "_body_position",
        "_iterations",
        "_nodes",
        "_strain",
        "_tow",
        "_winch",
        "_x",
        "context",
    )

    def __init__(  # noqa: PLR0913 - the level's state, by reference
        self,
        context: RunContext,
        tow: Any,  # noqa: ANN401
        winch: Any,  # noqa: ANN401
        x: np.ndarray,
        arc_length: np.ndarray,
        strain: np.ndarray | None,
        iterations: int,
    ) -> None:
        self.context = context
        self._tow, self._winch, self._x = tow, winch, x
        self._arc_length, self._strain, self._iterations = arc_length, strain, iterations
        self._nodes = self._body_position = None
        self._body_outputs = self._aircraft_outputs = None
        self._air: dict[str, float] = {}

    # the fields of StepRecord, derived as the loop derived them when it made them at once
    @property
    def time(self) -> float:  # type: ignore[override]
        return self._tow.time

    @property
    def iterations(self) -> int:  # type: ignore[override]
        return self._iterations

    @property
    def cable_length(self) -> float:  # type: ignore[override]
        return float(self._arc_length[-1])

    @property
    def aircraft_position(self) -> np.ndarray:  # type: ignore[override]
        return np.asarray(self._tow.position, float)

    @property
    def aircraft_velocity(self) -> np.ndarray:  # type: ignore[override]
        return np.asarray(self._tow.velocity, float)

    @property
    def payout_speed(self) -> float:  # type: ignore[override]
        return float(self._winch.payout_speed)

    @property
    def body_outputs(self) -> dict[str, float]:  # type: ignore[override]
        if self._body_outputs is None:
            body_state = self._x[: self.context.n_body]
            self._body_outputs = dict(self.context.body.outputs(body_state))
        return self._body_outputs

    @property
    def aircraft_outputs(self) -> dict[str, float]:  # type: ignore[override]
        if self._aircraft_outputs is None:
            self._aircraft_outputs = {**self._tow.outputs, **self._winch.outputs()}
        return self._aircraft_outputs

    @property
    def air_outputs(self) -> dict[str, float]:  # type: ignore[override]
        return self._air

    @air_outputs.setter
    def air_outputs(self, value: dict[str, float]) -> None:
        self._air = value

    @property
    def nodes(self) -> np.ndarray:  # type: ignore[override]
        if self._nodes is None:
            self._nodes = self.context.tables.table(self.node_state)
        return self._nodes

    @property
    def body_position(self) -> np.ndarray:  # type: ignore[override]
        if self._body_position is None:
            self._body_position = self.body_position_at(self.nodes[0, 1:4])
        return self._body_position

    # what the writer reads instead of the node table
    @property
    def tables(self) -> NodeTables:  # type: ignore[override]
        return self.context.tables

    @property
    def node_state(self) -> NodeState:  # type: ignore[override]
        return NodeState(
            self._arc_length,
            self._x[self.context.n_body :],
            self._strain,
            self._tow.position,
        )

    @property
    def node_count(self) -> int:
        return int(self._arc_length.shape[0])

    @property
    def body_at_end(self) -> bool:
        return self.context.body_at_end

    def body_position_at(self, end_position: np.ndarray) -> np.ndarray:
        """The body's centre given the cable's end; not kept (``end_position`` may be a
        view of the writer's arrays)."""
        if self._body_position is not None:
            return self._body_position
        body_state = self._x[: self.context.n_body]
        return np.asarray(self.context.body.position(body_state, end_position), float)

    def __repr__(self) -> str:
        return f"DeferredRecord(time={self.time!r}, {self.node_count} nodes)"


#: a deferred record's state, pulled out by one C-level call a record
_STATE = attrgetter("context", "_arc_length", "_x", "_strain", "_tow", "_winch", "_iterations")
#: a tow point state's values of a row, likewise
_TOW = attrgetter("time", "position", "velocity")
_PAYOUT = attrgetter("payout_speed")


class Levels:
    """The states of many deferred records of one run, pulled out in one pass (what the
    writer's flush reads instead of each record's fields; the same values). Every pass over
    the levels is a C-level one (``map`` of an ``attrgetter``, ``zip``, ``concatenate``): a
    Python expression a level costs ~0.1 us each."""

    def __init__(
        self,
        records: Sequence[DeferredRecord],
        pulled: tuple[Sequence[tuple], Sequence[tuple]] | None = None,
    ) -> None:
        """``pulled``: the records' ``pull``s, if taken already (as each record came: its
        objects still in the caches then), else taken now."""
        states, tow_values = pulled or (
            list(map(_STATE, records)),
            list(map(_TOW, map(attrgetter("_tow"), records))),
        )
        contexts, self.arc_lengths, self.unknowns, self.strains, tows, self.winches, its = zip(
            *states, strict=True
        )
        self.context: RunContext = contexts[0]
        if contexts.count(self.context) != len(contexts):
            raise TypeError("the levels of more than one run")
        self.tows = tows
        self.iterations = its
        self.counts = np.fromiter(map(len, self.arc_lengths), np.int64, len(states))
        self.times, positions, velocities = zip(*tow_values, strict=True)
        #: (levels, 3) the tow point's positions (where each table starts) and velocities
        self.aircraft_positions = _joined(positions)
        self.aircraft_velocities = _joined(velocities)

    @staticmethod
    def pull(record: StepRecord) -> tuple[tuple, tuple]:
        """What ``Levels`` reads of a deferred record (its state, its tow point's time,
        position and velocity): two C-level calls; AttributeError for another record."""
        state = _STATE(record)
        return state, _TOW(state[4])

    @classmethod
    def of(cls, records: Sequence[StepRecord]) -> Levels | None:
        """The records' states, or None unless all are deferred records of one run."""
        try:
            return cls(records)  # type: ignore[arg-type]
        except (AttributeError, TypeError):
            return None

    def tables_into(self, columns: tuple[np.ndarray, ...], first: int) -> None:
        """Their node tables into ``columns`` from row ``first`` on (``NodeTables.into``)."""
        context = self.context
        context.tables.into(
            self.arc_lengths,
            self.unknowns,
            context.n_body,
            self.strains,
            self.aircraft_positions,
            columns,
            first,
        )

    def row_values(self, cable_length: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """The per-level values of their rows of timeseries.csv besides the node tables', by
        their columns' names (as ``DeferredRecord``'s fields give them); ``cable_length``:
        the meshes' last arc lengths, if read already."""
        levels = len(self.tows)
        if cable_length is None:
            cable_length = np.fromiter(map(itemgetter(-1), self.arc_lengths), float, levels)
        return {
            "time_s": np.fromiter(self.times, float, levels),
            "cable_length_m": cable_length,
            "payout_speed_m_s": np.fromiter(map(_PAYOUT, self.winches), float, levels),
            "solver_iterations": np.fromiter(self.iterations, float, levels),
            "aircraft_position_m": self.aircraft_positions,
            "aircraft_velocity_m_s": self.aircraft_velocities,
        }


def _joined(vectors: Sequence[np.ndarray]) -> np.ndarray:
    """(levels, 3) float64 from ``levels`` vectors of 3 (``joined_floats``: ``np.array``
    of a list of arrays costs ~1 us an array, ``concatenate`` ~0.3 us)."""
    return joined_floats(vectors).reshape(len(vectors), 3)
