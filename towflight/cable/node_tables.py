"""The node tables of many output levels in one compiled call (the results writer's flush).

A level's node table (``box_scheme.node_table``: s, positions, the states, velocities) is
derived from the state the step already has: the mesh, the unknowns, the strain and the tow
point. The results writer keeps those at each level and derives the tables of all the levels
of a flush at once, straight into the arrays the files hold; each is ``node_table``'s bit for
bit (tests/unit/test_node_tables.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from towflight.cable import shape_kernels
from towflight.cable.box_scheme import node_table

#: no strain array: the paper's cable, strain eT
_NO_STRAIN = np.empty(0)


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
    levels = len(arc_lengths)
    counts = np.fromiter(map(len, arc_lengths), np.int64, levels)
    offsets = np.zeros(levels + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    flat_unknowns = np.concatenate(unknowns)
    damped = np.fromiter((s is not None for s in strains), np.bool_, levels)
    flat_strains = _NO_STRAIN
    if damped.any():
        flat_strains = np.concatenate(
            [np.zeros(n) if s is None else s for s, n in zip(strains, counts, strict=True)]
        )
    positions = np.ascontiguousarray(aircraft_positions, dtype=float)
    rows, width = columns[0].shape
    if (
        flat_unknowns.shape != (levels * n_body + 6 * offsets[-1],)
        or flat_strains.shape not in ((0,), (offsets[-1],))
        or positions.shape != (levels, 3)
        or first < 0
        or first + levels > rows
        or int(counts.max(initial=0)) > width
        or int(counts.min(initial=2)) < 2
        or any(c.shape[:2] != (rows, width) for c in columns)
    ):  # no bounds checks in the compiled call
        raise ValueError(
            f"{levels} levels of {counts.tolist()} nodes, {flat_unknowns.shape} unknowns, rows "
            f"{first}.. of {[c.shape for c in columns]}"
        )
    shape_kernels.node_tables(
        offsets,
        np.concatenate(arc_lengths).astype(float, copy=False),
        flat_unknowns.astype(float, copy=False),
        int(n_body),
        flat_strains,
        damped,
        float(compliance),
        positions,
        first,
        columns,
    )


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
