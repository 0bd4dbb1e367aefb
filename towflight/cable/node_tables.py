"""The node tables of many output levels in one compiled call (the results writer's flush).

A level's node table (``box_scheme.node_table``: s, positions, the states, velocities) is
derived from the state the step already has: the mesh, the unknowns, the strain and the tow
point. The results writer keeps those at each level and derives the tables of all the levels
of a flush at once, straight into the arrays the files hold; each is ``node_table``'s bit for
bit (tests/unit/test_node_tables.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import repeat
from operator import attrgetter, is_not
from typing import Protocol

import numpy as np

from towflight.cable import shape_kernels
from towflight.cable.box_scheme import node_table

#: no strain array: the paper's cable, strain eT
_NO_STRAIN = np.empty(0)


_FLOAT64 = np.dtype(np.float64)
_DTYPE = attrgetter("dtype")


def joined_floats(arrays: Sequence[np.ndarray]) -> np.ndarray:
    """``np.concatenate(arrays)`` as float64 (read-only when joined fast): for float64
    arrays, the bytes joined by ``bytes.join`` (a memcpy an array, ~0.06 us, against
    concatenate's ~0.3 us an array, which a flush pays for every level), else by
    ``concatenate``; the same values either way."""
    if all(map(_FLOAT64.__eq__, map(_DTYPE, arrays))):
        try:
            return np.frombuffer(b"".join(arrays), dtype=np.float64)
        except (BufferError, TypeError, ValueError):  # a view that is not contiguous
            pass
    return np.concatenate(arrays).astype(float, copy=False)


class FlatLevels:
    """Many levels' states joined for the compiled calls (``joined_floats``, an array each):
    ``offsets`` (levels + 1,) where each level's nodes start, ``arc_lengths`` (nodes,),
    ``unknowns`` (the levels' x one after the other, ``n_body`` of the body's first in
    each), ``strains`` ((nodes,), read where ``damped``; empty if no level is damped),
    ``damped`` (levels,), ``aircraft_positions`` (levels, 3)."""

    __slots__ = (
        "aircraft_positions",
        "arc_lengths",
        "counts",
        "damped",
        "n_body",
        "offsets",
        "strains",
        "unknowns",
    )

    def __init__(
        self,
        arc_lengths: Sequence[np.ndarray],
        unknowns: Sequence[np.ndarray],
        n_body: int,
        strains: Sequence[np.ndarray | None],
        aircraft_positions: Sequence[np.ndarray] | np.ndarray,
    ) -> None:
        levels = len(arc_lengths)
        self.counts = np.fromiter(map(len, arc_lengths), np.int64, levels)
        self.offsets = np.zeros(levels + 1, dtype=np.int64)
        np.cumsum(self.counts, out=self.offsets[1:])
        self.n_body = int(n_body)
        self.arc_lengths = joined_floats(arc_lengths)
        self.unknowns = joined_floats(unknowns)
        self.damped = np.fromiter(map(is_not, strains, repeat(None)), np.bool_, levels)
        self.strains = _NO_STRAIN
        if self.damped.any():
            self.strains = joined_floats(
                [np.zeros(n) if s is None else s for s, n in zip(strains, self.counts, strict=True)]
            )
        self.aircraft_positions = np.ascontiguousarray(aircraft_positions, dtype=float)
        self._check()

    @classmethod
    def joined(  # noqa: PLR0913
        cls,
        counts: np.ndarray,
        arc_lengths: np.ndarray,
        states: np.ndarray,
        strains: np.ndarray,
        damped: np.ndarray,
        aircraft_positions: np.ndarray,
    ) -> FlatLevels:
        """Levels whose arrays are joined already (a chunk file's): the node states only
        (no body unknowns), ``strains`` empty when no level is damped."""
        levels = cls.__new__(cls)
        levels.counts = np.asarray(counts, dtype=np.int64)
        levels.offsets = np.zeros(levels.counts.size + 1, dtype=np.int64)
        np.cumsum(levels.counts, out=levels.offsets[1:])
        levels.n_body = 0
        levels.arc_lengths = np.ascontiguousarray(arc_lengths, dtype=float)
        levels.unknowns = np.ascontiguousarray(states, dtype=float).reshape(-1)
        levels.strains = np.ascontiguousarray(strains, dtype=float).reshape(-1)
        levels.damped = np.ascontiguousarray(damped, dtype=np.bool_)
        levels.aircraft_positions = np.ascontiguousarray(aircraft_positions, dtype=float)
        levels._check()
        return levels

    def _check(self) -> None:
        levels = self.counts.size
        nodes = int(self.offsets[-1])
        if (
            self.unknowns.shape != (levels * self.n_body + 6 * nodes,)
            or self.arc_lengths.shape != (nodes,)
            or self.strains.shape not in ((0,), (nodes,))
            or self.aircraft_positions.shape != (levels, 3)
            or self.damped.shape != (levels,)
            or (self.damped.any() and self.strains.shape != (nodes,))
            or int(self.counts.min(initial=2)) < 2
        ):  # no bounds checks in the compiled calls
            raise ValueError(
                f"{levels} levels of {self.counts.tolist()} nodes, {self.unknowns.shape} "
                f"unknowns, {self.strains.shape} strains, {self.aircraft_positions.shape} "
                "tow points"
            )


def node_tables(  # noqa: PLR0913
    arc_lengths: Sequence[np.ndarray],
    unknowns: Sequence[np.ndarray],
    n_body: int,
    strains: Sequence[np.ndarray | None],
    compliance: float,
    aircraft_positions: Sequence[np.ndarray] | np.ndarray,
    columns: tuple[np.ndarray, ...],
    first: int,
) -> None:
    """The node tables of many levels (each ``node_table``'s, bit for bit) in one compiled
    call, written into ``columns`` (s, position, T, theta, phi, (u_t, u_n, u_b), velocity:
    (rows, width) or (rows, width, 3) arrays) from row ``first`` on, NaN past each level's
    node count. Level k: ``arc_lengths[k]`` (its ds their differences), ``unknowns[k]`` (x:
    ``n_body`` of the body, then the node states node-major), ``strains[k]`` or None for
    eT, ``aircraft_positions[k]``."""
    flat_tables(
        FlatLevels(arc_lengths, unknowns, n_body, strains, aircraft_positions),
        compliance,
        columns,
        first,
    )


def flat_tables(
    levels: FlatLevels, compliance: float, columns: tuple[np.ndarray, ...], first: int
) -> None:
    """``node_tables`` of levels already joined."""
    rows, width = columns[0].shape
    count = levels.counts.size
    if (
        first < 0
        or first + count > rows
        or int(levels.counts.max(initial=0)) > width
        or any(c.shape[:2] != (rows, width) for c in columns)
    ):  # no bounds checks in the compiled call
        raise ValueError(
            f"{count} levels of {levels.counts.tolist()} nodes, rows {first}.. of "
            f"{[c.shape for c in columns]}"
        )
    shape_kernels.node_tables(
        levels.offsets,
        levels.arc_lengths,
        levels.unknowns,
        levels.n_body,
        levels.strains,
        levels.damped,
        float(compliance),
        levels.aircraft_positions,
        first,
        columns,
    )


def flat_ends(levels: FlatLevels, compliance: float) -> np.ndarray:
    """(levels, 6): each level's body-end position and velocity, its node table's row 0
    (columns 1-3 and 10-12) bit for bit, without the rest of the table
    (``shape_kernels.node_ends``)."""
    ends = np.empty((levels.counts.size, 6))
    shape_kernels.node_ends(
        levels.offsets,
        levels.arc_lengths,
        levels.unknowns,
        levels.n_body,
        levels.strains,
        levels.damped,
        float(compliance),
        levels.aircraft_positions,
        ends,
    )
    return ends


class LevelCable(Protocol):
    """A level's cable (``results.deferred.NodeState``): the mesh, the node unknowns
    node-major, the damped strain (None: eT) and the tow point."""

    arc_length: np.ndarray
    states: np.ndarray
    strain: np.ndarray | None
    aircraft_position: np.ndarray


class CableTables:
    """The node tables of one cable's levels (``results.deferred.NodeTables``): one level's
    by ``box_scheme.node_table``, many levels' by ``node_tables``, from level states with
    ``arc_length``, ``states``, ``strain`` (None: eT) and ``aircraft_position``."""

    __slots__ = ("compliance",)

    def __init__(self, compliance: float) -> None:
        self.compliance = float(compliance)

    def table(self, state: LevelCable) -> np.ndarray:
        """One level's (N, 13) node table."""
        arc = state.arc_length
        return node_table(
            arc,
            state.states,
            np.diff(arc),
            self.compliance,
            np.asarray(state.aircraft_position, dtype=float),
            state.strain,
        )

    def join(
        self,
        arc_lengths: Sequence[np.ndarray],
        unknowns: Sequence[np.ndarray],
        n_body: int,
        strains: Sequence[np.ndarray | None],
        aircraft_positions: Sequence[np.ndarray] | np.ndarray,
    ) -> FlatLevels:
        """Many levels' states joined (``FlatLevels``), for ``ends`` and the files."""
        return FlatLevels(arc_lengths, unknowns, n_body, strains, aircraft_positions)

    def ends(self, levels: FlatLevels) -> np.ndarray:
        """(levels, 6): the body end's position and velocity of each level (``flat_ends``)."""
        return flat_ends(levels, self.compliance)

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
        """Many levels' tables into ``columns`` from row ``first`` on (``node_tables``)."""
        node_tables(
            arc_lengths, unknowns, n_body, strains, self.compliance, aircraft_positions,
            columns, first,
        )  # fmt: skip
