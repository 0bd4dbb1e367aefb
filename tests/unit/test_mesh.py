"""The graded mesh of section 3, its nested refinement, and its following of the winch."""

import numpy as np
import pytest

from towflight.cable.history import CableHistory
from towflight.cable.mesh import (
    GradedMesh,
    PayoutTooFastError,
    first_element_length,
    graded_arc_lengths,
    refined_arc_lengths,
    remesh_end,
)
from towflight.cable.properties import CableProperties


def test_paper_mesh_first_element_and_grading():
    s = graded_arc_lengths(500.0, 31, 1.15)
    ds = np.diff(s)
    assert s[0] == 0.0 and s[-1] == 500.0 and s.size == 31
    # paper-notes: a = L (r - 1) / (r^(n-1) - 1) = 1.15 m for 500 m and 31 nodes
    assert ds[0] == pytest.approx(1.1501, abs=1e-4)
    assert np.allclose(ds[1:] / ds[:-1], 1.15, rtol=1e-12)


def test_38_elements_from_the_same_first_element_span_about_1545_m():
    # paper-notes: 39 nodes at 1500 m after payout, keeping the body-end elements
    a = first_element_length(500.0, 31, 1.15)
    assert a * (1.15**38 - 1) / 0.15 == pytest.approx(1545.0, rel=2e-3)


def test_refinement_is_nested_and_halves_every_element():
    base = graded_arc_lengths(500.0, 31, 1.15)
    fine = refined_arc_lengths(500.0, 31, 1.15, 2)
    assert fine.size == 61
    assert np.allclose(fine[::2], base, rtol=1e-12, atol=1e-9)
    halves = np.diff(fine)
    assert np.allclose(halves[0::2] + halves[1::2], np.diff(base), rtol=1e-12)
    # each sub-element is between 45 % and 55 % of its parent: a real halving everywhere
    assert np.all((halves[0::2] / np.diff(base) > 0.45) & (halves[0::2] / np.diff(base) < 0.55))


def test_uniform_mesh_and_too_few_nodes():
    assert np.allclose(np.diff(graded_arc_lengths(100.0, 11, 1.0)), 10.0)
    with pytest.raises(ValueError, match="at least 3 nodes"):
        graded_arc_lengths(100.0, 2, 1.15)


# --- following the winch: remesh_end -------------------------------------------------------
PAPER_MESH = GradedMesh.for_cable(500.0, 31, 1.15)


def linear_states(arc_length: np.ndarray) -> np.ndarray:
    """Six node states linear in s (so the interpolation along an element is exact)."""
    slopes = np.array([2.0, -0.01, 0.003, 0.5, -0.2, 0.1])
    offsets = np.array([300.0, 0.1, 0.2, 150.0, 1.0, -2.0])
    return offsets[:, None] + slopes[:, None] * arc_length[None, :]


def paid_out_mesh(end: float, last_interior: int) -> np.ndarray:
    """Ideal nodes 0 .. last_interior, then the end node at ``end`` (a running cable)."""
    return np.array([PAPER_MESH.ideal(j) for j in range(last_interior + 1)] + [end])


def test_remesh_keeps_a_mesh_that_needs_nothing():
    arc = graded_arc_lengths(500.0, 31, 1.15)
    y = linear_states(arc)
    new_arc, new_y, history, changed = remesh_end(PAPER_MESH, arc, y, 500.5)
    assert not changed and history is None
    assert new_arc is arc and new_y is y


def test_remesh_inserts_the_ideal_node_with_the_states_interpolated():
    element = PAPER_MESH.element(30)
    arc = paid_out_mesh(500.0 + 0.29 * element, 29)
    y = linear_states(arc)
    cable = CableProperties()
    history = CableHistory.steady(y, cable)
    new_arc, new_y, new_history, changed = remesh_end(
        PAPER_MESH, arc, y, 500.0 + 0.31 * element, history
    )
    assert changed and new_arc.size == arc.size + 1
    # the ideal node 30 (exactly L = 500 m for this mesh) goes in before the end node
    assert new_arc[-2] == pytest.approx(500.0, rel=1e-12)
    assert new_arc[-1] == arc[-1] and np.array_equal(new_arc[:-2], arc[:-1])
    # every state of the new node lies on the line through its neighbours: shape unchanged
    assert np.allclose(new_y, linear_states(new_arc), rtol=1e-13, atol=1e-12)
    # the history follows the mesh: still the steady strain eT of the new node states
    assert np.allclose(new_history.strain, cable.compliance * new_y[0], rtol=1e-13)
    assert new_history.node_rates.shape == new_y.shape


def test_remesh_inserts_as_many_nodes_as_the_end_has_passed():
    arc = paid_out_mesh(PAPER_MESH.ideal(31) + 0.5 * PAPER_MESH.element(31), 29)
    new_length = arc[-1] + 0.01
    new_arc, new_y, _, changed = remesh_end(PAPER_MESH, arc, linear_states(arc), new_length)
    assert changed and new_arc.size == arc.size + 2
    assert np.allclose(new_arc[-3:-1], [PAPER_MESH.ideal(30), PAPER_MESH.ideal(31)], rtol=1e-12)
    assert np.all(np.diff(new_arc) > 0.0)
    assert np.allclose(new_y, linear_states(new_arc), rtol=1e-13, atol=1e-12)


def test_remesh_removes_the_last_interior_node_when_the_end_reaches_it():
    element = PAPER_MESH.element(29)
    arc = paid_out_mesh(PAPER_MESH.ideal(29) + 0.5 * element, 29)
    y = linear_states(arc)
    history = CableHistory.steady(y, CableProperties())
    new_length = PAPER_MESH.ideal(29) + 0.05 * element  # within REMOVE_FRACTION of node 29
    new_arc, new_y, new_history, changed = remesh_end(PAPER_MESH, arc, y, new_length, history)
    assert changed and np.array_equal(new_arc, np.delete(arc, 29))
    assert np.array_equal(new_y, np.delete(y, 29, axis=1))
    assert np.array_equal(new_history.strain, np.delete(history.strain, 29))


def test_remesh_refuses_a_payout_of_more_than_an_element_per_step():
    """The ideal node to insert lies beyond the old end: the step would skip an element."""
    arc = paid_out_mesh(499.9, 29)  # the end short of the ideal node 30 at 500 m
    new_length = 500.0 + 0.5 * PAPER_MESH.element(30)
    with pytest.raises(PayoutTooFastError, match="more than an element per step") as caught:
        remesh_end(PAPER_MESH, arc, linear_states(arc), new_length)
    assert caught.value.end == 499.9 and caught.value.new_length == new_length
    assert caught.value.new_node == pytest.approx(500.0, rel=1e-12)
