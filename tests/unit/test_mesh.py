"""The graded mesh of section 3 and its nested refinement."""

import numpy as np
import pytest

from towflight.cable.mesh import first_element_length, graded_arc_lengths, refined_arc_lengths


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
