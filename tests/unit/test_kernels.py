"""The compiled step Jacobian against the coloured forward differences of the residual.

``StepSystem``'s residual carries a ``banded_jacobian`` (cells differenced one at a time in
compiled code, boundary rows in their own unknowns). Where it differences (a cell in its
first node's unknowns, a moving last cell in both, the boundary rows) it must give, with the
same difference steps, the coloured finite differences of the whole residual
(numerics/banded.py), which only read the residual: entry for entry. A fixed cell's columns
of its second node come from the first node's through the cell's symmetry
(``kernels.cell_jacobian``): those must agree with the coloured differences and with central
differences to the forward differences' own accuracy, in every feature the cell kernel
handles.
"""

from __future__ import annotations

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.body.module import ModuleBody
from towflight.body.module_parameters import ModuleParameters
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.numerics.banded import finite_difference_jacobian
from towflight.numerics.generalized_alpha import TimeLevels
from towflight.simulation.step_system import StepSystem
from towflight.steady.straight import discrete_equilibrium

WIND = np.array([3.0, -2.0, 0.5])


@pytest.mark.parametrize(
    "case", ["drogue, box, payout", "module, alpha, damped, printed", "drogue, layered"]
)
def test_compiled_jacobian_equals_coloured_differences(case, measured):
    env = Environment(wind=WIND)
    if case.startswith("module"):
        body = ModuleBody(ModuleParameters(), env)
        cable = CableProperties(axial_damping=4500.0, inertia_form="printed")
        levels = TimeLevels.generalized_alpha(0.5)
    else:
        body, cable, levels = Drogue(31.0, 0.05, env), CableProperties(), TimeLevels.centred()
    if case.endswith("layered"):
        env = Environment.standard(3000.0, wind=WIND)
        body = Drogue(31.0, 0.05, env)
    system = StepSystem(cable, graded_arc_lengths(500.0, 21, 1.15), body, env, levels)
    velocity = np.array([150.0, 0.0, 0.0])
    x = discrete_equilibrium(system, velocity)
    # a moving old level, so that rates and strain histories are not zero
    rng = np.random.default_rng(2)
    x_old = x * (1.0 + 1e-3 * rng.normal(size=x.size))
    system.accept(x, x_old, 0.1)
    if env.layered:
        system.node_density = env.density_at(np.linspace(400.0, 0.0, system.nodes))
    x_new = x_old * (1.0 + 1e-3 * rng.normal(size=x.size))
    payout = 0.0 if case.endswith("layered") else 1.5
    fun = system.step_equations(x_old, velocity + [0.0, 3.0, 0.0], payout, 0.1, 500.15)
    f0 = fun(x_new)
    scales, _ = system.scales(float(np.max(x[system.n_body :: 6])), 150.0)
    coloured = finite_difference_jacobian(fun, x_new, f0, system.pattern, scales)
    compiled = fun.banded_jacobian(x_new, f0, scales)
    assert np.count_nonzero(compiled) == np.count_nonzero(coloured)
    # the entries taken from the symmetry: cell j's rows in node j + 1's columns, but for a
    # last cell whose end moves (differenced in both nodes)
    kl, ku = system.pattern.kl, system.pattern.ku
    row0, col0 = system.n_body + 3, system.n_body
    derived = np.zeros(compiled.shape, dtype=bool)
    moving_end = payout != 0.0
    for j in range(system.nodes - 1 - int(moving_end)):
        for i in range(6):
            for k in range(6):
                row, column = row0 + 6 * j + i, col0 + 6 * (j + 1) + k
                derived[kl + ku + row - column, column] = True
    scale = np.max(np.abs(coloured))
    differenced = np.max(np.abs(compiled - coloured)[~derived]) / scale
    measured(f"compiled - coloured, differenced entries, {case} (relative)", differenced)
    assert differenced < 1e-12
    # central differences (error O(h^2) + rounding / h, ~1e-10 here) as the reference
    dense = system.pattern.to_dense(coloured)
    central = np.zeros_like(dense)
    for column in range(x_new.size):
        h = 6e-6 * max(abs(x_new[column]), scales[column])
        xp, xm = x_new.copy(), x_new.copy()
        xp[column] += h
        xm[column] -= h
        central[:, column] = (fun(xp) - fun(xm)) / (xp[column] - xm[column])
    central_band = np.zeros_like(coloured)
    for r, c in zip(system.pattern.rows, system.pattern.cols, strict=True):
        central_band[kl + ku + r - c, c] = central[r, c]
    error_derived = np.max(np.abs(compiled - central_band)[derived]) / scale
    error_coloured = np.max(np.abs(coloured - central_band)[derived]) / scale
    measured(f"symmetry entries - central differences, {case} (relative)", error_derived)
    measured(f"coloured entries - central differences, {case} (relative)", error_coloured)
    # forward differences with steps sqrt(eps) |x|: ~1e-8 relative; a wrong symmetry (a
    # missing or misplaced 2 alpha_f, a rate term that is not shared) is O(1)
    assert error_derived < 1e-6
    assert error_coloured < 1e-6
