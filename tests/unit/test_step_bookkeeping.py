"""The per-step bookkeeping kernels (issue 13's round 4) against the forms they compute.

The old level of the box cells (``step_kernels.old_level`` in ``prepare_cells``), the domain
check (``step_kernels.domain_violation``), the generalised-alpha rate update
(``level_kernels.new_rate``) and a record's node table, positions and velocities from one triad
(``shape_kernels.node_table``): each equal, bit for bit, to the numpy or
separate forms of the same quantities, in the array layouts the loop passes.
"""

from __future__ import annotations

import numpy as np
import pytest

from towflight.cable import shape_kernels
from towflight.cable.box_scheme import _cell_constants, node_table, prepare_cells
from towflight.cable.equations import kernel_params
from towflight.cable.history import CableHistory
from towflight.cable.properties import CableProperties
from towflight.cable.step_kernels import INSIDE, SLACK, VERTICAL, domain_violation
from towflight.environment import Environment
from towflight.errors import CableStateError
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.simulation.diagnosis import VERTICAL_COS_LIMIT, check_cable_state

NODES = 13


def _states(seed: int = 3) -> np.ndarray:
    """Node states (6, N) as the loop holds them: the transposed view of the unknowns."""
    rng = np.random.default_rng(seed)
    x = np.empty(6 * NODES)
    y = x.reshape(NODES, 6).T
    y[0] = rng.uniform(200.0, 1500.0, NODES)
    y[1] = rng.uniform(-0.5, 0.5, NODES)
    y[2] = rng.uniform(0.1, 1.2, NODES)
    y[3:] = rng.normal(0.0, 20.0, (3, NODES))
    return y


def _np_min_verdict(tension: np.ndarray, depression: np.ndarray) -> int:
    if np.min(tension) <= 0.0:
        return SLACK
    if np.min(np.abs(np.cos(depression))) < VERTICAL_COS_LIMIT:
        return VERTICAL
    return INSIDE


@pytest.mark.parametrize(
    "case",
    ["taut", "slack", "zero", "vertical", "nan", "nan and slack", "at the limit", "past pi"],
)
def test_the_domain_check_answers_as_np_min(case):
    y = _states()
    tension, depression = y[0].copy(), y[2].copy()
    if case == "slack":
        tension[5] = -3.0
    elif case == "zero":
        tension[-1] = 0.0
    elif case == "vertical":
        depression[7] = 0.5 * np.pi - 1e-4
    elif case == "nan":
        depression[2] = np.nan
    elif case == "nan and slack":  # np.min is NaN, so neither test fails
        tension[3], tension[4] = np.nan, -1.0
    elif case == "at the limit":  # either side of acos(limit), where the cosines are skipped
        edge = np.arccos(VERTICAL_COS_LIMIT)
        depression[3], depression[6] = -np.nextafter(edge, 0.0), edge * (1.0 - 2e-6)
        depression[8] = np.nextafter(edge, 4.0)
    elif case == "past pi":  # a depression beyond pi: its cosine decides
        depression[:] = np.pi + 0.3
    verdict = domain_violation(tension, depression, VERTICAL_COS_LIMIT)
    assert verdict == _np_min_verdict(tension, depression)
    expected = {"slack": SLACK, "zero": SLACK, "vertical": VERTICAL, "at the limit": VERTICAL}
    assert verdict == expected.get(case, INSIDE)
    for limit in (0.0, 0.3, 0.999, 1.0, 1.5):  # other limits, the same answers as np.min's
        answer = domain_violation(tension, depression, limit)
        minimum = np.min(np.abs(np.cos(depression)))
        if np.min(tension) <= 0.0:
            assert answer == SLACK
        else:
            assert answer == (VERTICAL if minimum < limit else INSIDE), limit


def test_check_cable_state_names_the_node():
    y = np.array(_states())
    y[0, 4] = -2.0
    with pytest.raises(CableStateError, match=r"slack at t = 1\.500 s, node 4 "):
        check_cable_state(y, np.arange(NODES, dtype=float), 1.5)
    y = np.array(_states())
    y[2, 9] = -0.5 * np.pi
    with pytest.raises(CableStateError, match=r"vertical at t = 2\.000 s, node 9 .*-90\.00 deg"):
        check_cable_state(y, np.arange(NODES, dtype=float), 2.0)
    check_cable_state(_states(), np.arange(NODES, dtype=float), 0.0)  # taut: no error


@pytest.mark.parametrize("damping", [0.0, 4500.0])
def test_prepare_cells_packs_the_old_level_as_the_numpy_forms(damping):
    cable = CableProperties(axial_damping=damping)
    env = Environment(wind=np.array([2.0, -1.0, 0.5]))
    levels = TimeLevels.generalized_alpha(0.6)
    y_old = _states()
    rng = np.random.default_rng(4)
    history = CableHistory(
        strain=cable.compliance * y_old[0] * (1 + 1e-3 * rng.normal(size=NODES)),
        strain_rate=rng.normal(size=NODES),
        node_rates=rng.normal(size=(6, NODES)),
    )
    ds = np.linspace(30.0, 10.0, NODES - 1)
    cells = prepare_cells(y_old, ds, 0.1, cable, env, levels=levels, history=history)
    assert np.array_equal(cells.old, np.array([y_old.T, history.node_rates.T]))
    if damping:
        expected = np.array([history.strain, history.strain_rate])
    else:
        expected = cable.compliance * np.array([y_old[0], history.node_rates[0]])
    assert np.array_equal(cells.strain_old, expected)
    assert cells.old.flags.c_contiguous and cells.strain_old.flags.c_contiguous
    assert np.array_equal(cells.ds, ds)  # the old level's lengths when the end stays
    assert np.array_equal(cells.params, kernel_params(cable, env))
    assert np.array_equal(cells.density, np.full(NODES - 1, env.air_density))
    assert np.array_equal(cells.wind, np.tile(env.wind, (NODES - 1, 1)))
    # a moving end: the lengths at the equations' level
    ds_new = ds.copy()
    ds_new[-1] += 0.7
    moving = prepare_cells(y_old, ds, 0.1, cable, env, ds_new, 7.0, levels, history)
    assert np.array_equal(moving.ds, levels.value(ds_new, ds))


def test_the_cell_constants_are_built_once_per_cable_air_and_cell_count():
    cable, env = CableProperties(), Environment(air_density=0.9)
    first = _cell_constants(cable, env, 20)
    assert all(a is b for a, b in zip(first, _cell_constants(cable, env, 20), strict=True))
    other_air = _cell_constants(cable, Environment(air_density=0.9), 20)
    assert other_air[1] is not first[1] and np.array_equal(other_air[1], first[1])
    assert _cell_constants(cable, env, 21)[1].shape == (21,)


@pytest.mark.parametrize("layout", ["loop", "contiguous", "vector", "scalar"])
def test_the_rate_update_is_the_generalised_alpha_formula(layout):
    levels = TimeLevels.generalized_alpha(0.4)
    rng = np.random.default_rng(5)
    if layout == "loop":  # transposed views of the unknowns, as accept passes them
        new, old = _states(6), _states(7)
        rate = rng.normal(size=(6, NODES))
    elif layout == "contiguous":
        new, old, rate = (rng.normal(size=(6, NODES)) for _ in range(3))
    elif layout == "vector":
        new, old, rate = (rng.normal(size=3) for _ in range(3))
    else:
        new, old, rate = 1.25, -0.5, 3.0
    dt, gamma = 0.1, levels.gamma
    expected = (new - old) / (gamma * dt) - (1.0 - gamma) / gamma * rate
    got = levels.new_rate(new, old, rate, dt)
    assert np.array_equal(got, expected)
    # a state moving at a constant rate keeps it: the update is consistent
    ramp = levels.new_rate(np.asarray(old) + 2.0 * dt, old, np.full_like(np.asarray(old), 2.0), dt)
    assert np.allclose(ramp, 2.0, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("damped", [False, True])
def test_a_records_node_table_is_its_states_positions_and_velocities_bit_for_bit(damped):
    """The record's (N, 13) node table from the unknowns' node-major states: the states as
    they are, the positions and velocities of ``node_positions`` and ``node_velocities``
    (one triad a node), the strain eT or the history's."""
    y = _states(8)
    ds = np.linspace(40.0, 12.0, NODES - 1)
    arc = np.concatenate([[0.0], np.cumsum(ds)])
    compliance = 1.516e-6
    strain = np.random.default_rng(2).normal(1e-3, 1e-4, NODES) if damped else None
    aircraft = np.array([1200.0, -35.0, -3.5])
    states = np.ascontiguousarray(y.T).ravel()  # node-major, as the unknowns hold them
    table = node_table(arc, states, ds, compliance, aircraft, strain)
    expected_strain = compliance * y[0] if strain is None else strain
    assert table.shape == (NODES, 13)
    assert np.array_equal(table[:, 0], arc)
    assert np.array_equal(table[:, 4:10], y.T)
    positions = shape_kernels.node_positions(y, ds, expected_strain, aircraft)
    assert np.array_equal(table[:, 1:4], positions)
    assert np.array_equal(table[:, 10:13], shape_kernels.node_velocities(y))
    assert table[-1, 1:4].tolist() == aircraft.tolist()  # R(L) is the tow point
    with pytest.raises(ValueError, match="states"):
        node_table(arc, states[:-6], ds, compliance, aircraft, strain)


def test_a_history_of_another_mesh_is_refused_before_the_compiled_packing():
    cable, y_old = CableProperties(), _states()
    stale = CableHistory.steady(y_old[:, :-1], cable)  # one node short: a missed remesh
    with pytest.raises(ValueError, match="history must follow the mesh"):
        prepare_cells(y_old, np.ones(NODES - 1), 0.1, cable, Environment(), history=stale)


@pytest.mark.parametrize("damping", [0.0, 4500.0])
@pytest.mark.parametrize("scheme", ["centred", "alpha"])
def test_the_advanced_history_is_the_strain_law_and_the_rate_update(damping, scheme):
    """``CableHistory.advanced`` (one compiled pass) against its separate numpy forms: the new
    strain of damping.strain_update from the new tension, and TimeLevels.new_rate's formula
    for the strain and every node state, bit for bit, on the loop's transposed views."""
    from towflight.cable.damping import strain_update

    cable = CableProperties(axial_damping=damping)
    levels = TimeLevels.centred() if scheme == "centred" else TimeLevels.generalized_alpha(0.5)
    y_old, y_new = _states(9), _states(10)
    rng = np.random.default_rng(11)
    history = CableHistory(
        strain=cable.compliance * y_old[0] + rng.normal(0.0, 1e-5, NODES),
        strain_rate=rng.normal(0.0, 1e-4, NODES),
        node_rates=rng.normal(size=(6, NODES)),
    )
    dt, gamma = 0.1, levels.gamma
    got = history.advanced(y_old, y_new, cable, levels, dt, 1.5)
    strain = strain_update(cable, levels, dt, y_old[0], history.strain, history.strain_rate)(
        y_new[0]
    )

    def rate(new, old, rate_old):  # noqa: ANN001, ANN202
        return (new - old) / (gamma * dt) - (1.0 - gamma) / gamma * rate_old

    assert np.array_equal(got.strain, strain)
    assert np.array_equal(got.strain_rate, rate(strain, history.strain, history.strain_rate))
    assert np.array_equal(got.node_rates, rate(y_new, y_old, history.node_rates))
    assert got.end_speed == 1.5
    if damping == 0.0:  # the paper's cable: the strain is eT
        assert np.array_equal(got.strain, cable.compliance * y_new[0])
    else:  # the viscous part holds the strain back from eT as the tension changes
        assert not np.allclose(got.strain, cable.compliance * y_new[0], rtol=1e-3)
