"""The compiled step Jacobian against the coloured forward differences of the residual.

``StepSystem``'s residual carries a ``banded_jacobian`` (cells differenced one at a time in
compiled code, boundary rows in their own unknowns). With the same difference steps it must
give the coloured finite differences of the whole residual (numerics/banded.py), which only
read the residual: entry for entry, in every feature the cell kernel handles.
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
    difference = np.max(np.abs(compiled - coloured)) / np.max(np.abs(coloured))
    measured(f"compiled - coloured Jacobian, {case} (relative)", difference)
    assert np.count_nonzero(compiled) == np.count_nonzero(coloured)
    assert difference < 1e-12
