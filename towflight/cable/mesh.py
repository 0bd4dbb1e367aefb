"""The graded mesh: element lengths grow geometrically from the body end (section 3).

It also follows the winch: as the cable is paid out or reeled in, the aircraft-end node moves
with the length and ideal nodes are inserted before it or removed (``remesh_end``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from towflight.cable.history import CableHistory


def first_element_length(length: float, nodes: int, ratio: float) -> float:
    """a = L (r - 1) / (r^(n-1) - 1): 1.15 m for L = 500 m, 31 nodes, r = 1.15."""
    elements = nodes - 1
    if ratio == 1.0:
        return length / elements
    return length * (ratio - 1.0) / (ratio**elements - 1.0)


def graded_arc_lengths(length: float, nodes: int, ratio: float) -> np.ndarray:
    """Unstretched arc length s of each node from the body end (s = 0) to the aircraft (s = L).

    Element j (between nodes j and j+1) has length a r^j.
    """
    if nodes < 3:
        raise ValueError("the cable needs at least 3 nodes (2 elements)")
    a = first_element_length(length, nodes, ratio)
    elements = np.arange(nodes - 1)
    s = np.concatenate(([0.0], np.cumsum(a * ratio**elements)))
    s[-1] = length  # the sum reproduces L up to rounding; pin the end exactly
    return s


def refined_arc_lengths(length: float, nodes: int, ratio: float, factor: int) -> np.ndarray:
    """The mesh with every element split into ``factor`` geometric sub-elements.

    Sub-element ratio r^(1/factor) keeps the mesh map smooth, so successive refinements are
    nested and the element size shrinks like 1/factor everywhere: what a convergence study
    in element size needs (more nodes at the same ratio would not shrink the largest elements).
    """
    return graded_arc_lengths(length, (nodes - 1) * factor + 1, ratio ** (1.0 / factor))


#: a node is inserted once the end element reaches past the next ideal node by this fraction
#: of the next element's ideal length, and removed once the end comes within this fraction of
#: the last interior node; the gap between the two keeps a winch that reverses from chattering
INSERT_FRACTION = 0.3
REMOVE_FRACTION = 0.1


class GradedMesh:
    """Nodes at the ideal graded positions s_j = a (r^j - 1) / (r - 1) from the body end,
    plus an end node at s = L that moves with the cable length as the winch pays out or reels
    in (section 3; paper-notes: 31 nodes at 500 m, 39 at 1500 m).

    Attributes:
        first_element: a, m.
        ratio: r.
    """

    def __init__(self, first_element: float, ratio: float) -> None:
        self.first_element = first_element
        self.ratio = ratio

    @classmethod
    def for_cable(cls, length: float, nodes: int, ratio: float) -> GradedMesh:
        """The mesh whose ideal node ``nodes - 1`` is exactly at s = L."""
        return cls(first_element_length(length, nodes, ratio), ratio)

    @classmethod
    def from_arc_lengths(cls, arc_length: np.ndarray) -> GradedMesh:
        """The geometric mesh through the first three nodes of ``arc_length``."""
        ds = np.diff(arc_length)
        return cls(float(ds[0]), float(ds[1] / ds[0]) if ds.size > 1 else 1.0)

    def ideal(self, j: int) -> float:
        a, r = self.first_element, self.ratio
        return a * j if r == 1.0 else a * (r**j - 1.0) / (r - 1.0)

    def element(self, j: int) -> float:
        """Ideal length of element j (from node j to node j + 1)."""
        return self.first_element * self.ratio**j

    def arc_lengths(self, length: float) -> np.ndarray:
        """Node positions for a cable of length L: ideal nodes below L, then the end node.

        The last interior node is the largest ideal one not within ``REMOVE_FRACTION`` of an
        element of L (a fresh mesh, not a history: see ``adapt`` for the running cable).
        """
        k = 0
        while self.ideal(k + 1) < length - REMOVE_FRACTION * self.element(k + 1) + 1e-9:
            k += 1
        return np.array([self.ideal(j) for j in range(k + 1)] + [length])

    def adapt(self, arc_length: np.ndarray, new_length: float) -> tuple[str, int]:
        """What the mesh needs before the end node moves to ``new_length``.

        Returns ("insert", j) to insert the ideal node j before the end node, ("remove", j) to
        remove the interior node j (the last one), or ("keep", -1).
        """
        last = arc_length.size - 2  # index of the last interior node, at its ideal position
        nxt = last + 1
        if new_length > self.ideal(nxt) + INSERT_FRACTION * self.element(nxt):
            return "insert", nxt
        if last >= 1 and new_length < arc_length[last] + REMOVE_FRACTION * self.element(last):
            return "remove", last
        return "keep", -1


class PayoutTooFastError(ValueError):
    """The end would pass a whole new element in one step: more than the mesh can follow.

    Attributes:
        end: the end node's unstretched position before the step, m.
        new_length: where the end moves, m.
        new_node: the ideal node it would have to insert, m.
    """

    def __init__(self, end: float, new_length: float, new_node: float) -> None:
        super().__init__(
            f"the end moves from {end:.2f} m to {new_length:.2f} m past the new node at "
            f"{new_node:.2f} m: more than an element per step"
        )
        self.end, self.new_length, self.new_node = end, new_length, new_node


def insert_before_end(
    arc_length: np.ndarray, nodes: np.ndarray, s_new: float
) -> tuple[np.ndarray, np.ndarray]:
    """(arc lengths, node states) with a node inserted at s_new inside the last element.

    ``nodes`` has one column per node (shape (k, N)); the new column is interpolated linearly
    along the last element, so the cable's shape and motion are unchanged.
    """
    w = (s_new - arc_length[-2]) / (arc_length[-1] - arc_length[-2])
    inserted = (1.0 - w) * nodes[:, -2] + w * nodes[:, -1]
    nodes = np.column_stack([nodes[:, :-1], inserted, nodes[:, -1]])
    arc_length = np.concatenate([arc_length[:-1], [s_new], arc_length[-1:]])
    return arc_length, nodes


def remove_node(arc_length: np.ndarray, nodes: np.ndarray, j: int) -> tuple[np.ndarray, np.ndarray]:
    """(arc lengths, node states) without node j."""
    return np.delete(arc_length, j), np.delete(nodes, j, axis=1)


def remesh_end(
    mesh: GradedMesh,
    arc_length: np.ndarray,
    nodes: np.ndarray,
    new_length: float,
    history: CableHistory | None = None,
) -> tuple[np.ndarray, np.ndarray, CableHistory | None, bool]:
    """The mesh before the end node moves to ``new_length``: ideal nodes inserted before the
    end or removed from it (``GradedMesh.adapt``) until the mesh keeps; the end node itself
    stays where it is (the step moves it).

    Returns (arc lengths, node states (k, N'), history on the new mesh, changed). Raises
    ``PayoutTooFastError`` when an inserted node would not fall inside the last element.
    """
    changed = False
    while True:
        action, j = mesh.adapt(arc_length, new_length)
        if action == "keep":
            return arc_length, nodes, history, changed
        if action == "insert":
            s_new = mesh.ideal(j)
            if not arc_length[-2] < s_new < arc_length[-1]:
                raise PayoutTooFastError(float(arc_length[-1]), new_length, s_new)
            history = history and history.inserted(nodes, arc_length, s_new)
            arc_length, nodes = insert_before_end(arc_length, nodes, s_new)
        else:
            history = history and history.removed(j)
            arc_length, nodes = remove_node(arc_length, nodes, j)
        changed = True
