"""The graded mesh: element lengths grow geometrically from the body end (section 3)."""

import numpy as np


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
