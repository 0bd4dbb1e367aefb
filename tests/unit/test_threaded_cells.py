"""The cells' residual and Jacobian split between threads give the one thread's, bitwise.

From ``kernels.PARALLEL_CELLS`` cells on, ``cell_residuals`` and ``cell_jacobian`` run one
contiguous run of cells per thread (numba's ``prange``, ``kernels.CELL_RUNS`` runs). Each
cell's rows (and, for the Jacobian, each band entry) are written by that cell alone, with the
same operations in the same order, so the results must be bit for bit those of the serial
loop over all the cells, whatever the split: on
the paper's cable and on a damped cable on generalised-alpha levels with a 6-DOF body, with
the winch paying out (the last cell differenced in both its nodes, in the last run), for node
counts that put the runs' boundary at either parity of a node. The threaded Jacobian is also
the coloured finite differences of the whole residual (numerics/banded.py), entry for entry
where both difference.
"""

from __future__ import annotations

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable import kernels
from towflight.cable.box_scheme import CellEquations
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.banded import finite_difference_jacobian
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import discrete_equilibrium

pytestmark = pytest.mark.skipif(kernels.CELL_RUNS < 2, reason="one thread: nothing is split")


def _step(nodes: int, module: bool) -> tuple:
    env = Environment(wind=np.array([3.0, -2.0, 0.5]))
    if module:
        body = ModuleBody(ModuleParameters(), env)
        cable = CableProperties(axial_damping=4500.0)
        levels = TimeLevels.generalized_alpha(0.5)
    else:
        body, cable, levels = Drogue(31.0, 0.05, env), CableProperties(), TimeLevels.centred()
    system = StepSystem(cable, graded_arc_lengths(500.0, nodes, 1.0005), body, env, levels)
    velocity = np.array([150.0, 0.0, 0.0])
    x = discrete_equilibrium(system, velocity)
    rng = np.random.default_rng(nodes)
    x_old = x * (1.0 + 1e-3 * rng.normal(size=x.size))
    system.accept(x, x_old, 0.1)
    x_new = x_old * (1.0 + 1e-3 * rng.normal(size=x.size))
    fun = system.step_equations(x_old, velocity + [0.0, 3.0, 0.0], 1.5, 0.1, 500.15)
    scales, _ = system.scales(float(np.max(x[system.n_body :: 6])), 150.0)
    return system, fun, x_new, scales


def _cells(fun) -> CellEquations:  # noqa: ANN001
    """The step's cell equations, from the residual's closure."""
    (cells,) = [c.cell_contents for c in fun.__closure__ if type(c.cell_contents) is CellEquations]
    return cells


@pytest.mark.parametrize(("nodes", "module"), [(401, False), (402, False), (301, True)])
def test_threaded_cells_are_the_single_threads_bitwise(nodes, module):
    system, fun, x_new, scales = _step(nodes, module)
    cells = nodes - 1
    assert cells >= kernels.PARALLEL_CELLS and kernels.CELL_RUNS > 1  # the threaded path runs
    f_threaded = fun(x_new)
    ab_threaded = fun.banded_jacobian(x_new, f_threaded, scales)
    # one run on this thread: the kernels' serial loops called directly
    arguments = _cells(fun)._arguments(x_new[system.n_body :].reshape(nodes, 6).copy())
    out = np.empty(6 * cells)
    kernels._cell_residual_range(0, cells, *arguments, out)
    assert np.array_equal(f_threaded[system.n_body + 3 : -3], out)
    ab_single = np.zeros_like(ab_threaded)
    steps = 1.49e-8 * np.maximum(np.abs(x_new), scales)  # banded_jacobian's
    kl, ku = system.pattern.kl, system.pattern.ku
    diagonal = kl + ku
    kernels._cell_jacobian_range(
        0,
        cells,
        *arguments,
        steps[system.n_body :].reshape(nodes, 6),
        ab_single,
        diagonal,
        system.n_body + 3,
        system.n_body,
    )
    cell_rows = np.zeros(ab_threaded.shape, dtype=bool)  # the entries the cells write
    for r, c in zip(system.pattern.rows, system.pattern.cols, strict=True):
        inside = (r >= system.n_body + 3) & (r < system.size - 3)
        cell_rows[diagonal + r[inside] - c[inside], c[inside]] = True
    assert np.array_equal(ab_threaded[cell_rows], ab_single[cell_rows])
    assert np.count_nonzero(ab_single[~cell_rows]) == 0
    # and the threaded Jacobian is the residual's: the coloured differences, where both
    # difference (a fixed cell's second node comes from its first: tests/unit/test_kernels.py)
    coloured = finite_difference_jacobian(fun, x_new, f_threaded, system.pattern, scales)
    assert np.count_nonzero(ab_threaded) == np.count_nonzero(coloured)
    row0, col0 = system.n_body + 3, system.n_body
    differenced = np.ones(coloured.shape, dtype=bool)
    for j in range(system.nodes - 2):  # the last cell's end moves: both nodes differenced
        for i in range(6):
            for k in range(6):
                row, column = row0 + 6 * j + i, col0 + 6 * (j + 1) + k
                differenced[kl + ku + row - column, column] = False
    scale = np.max(np.abs(coloured))
    assert np.max(np.abs(ab_threaded - coloured)[differenced]) / scale < 1e-12
