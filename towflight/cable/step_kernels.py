"""The cable's per-step bookkeeping outside the equations, compiled: one call each instead of
several numpy calls on arrays of a few tens of nodes.

``old_level`` packs the old level for the box cells (``box_scheme.prepare_cells``): the node
states and rates node-major, and the strain at both of their levels. ``domain_violation`` is
the test of ``simulation.diagnosis.check_cable_state`` on a converged level: equations (1)-(6)
divide by the tension T and, in (2), (5) and (6), by cos(phi), so a level with T <= 0
somewhere (slack) or |cos(phi)| below a limit (vertical) is outside the model. Its answer is
that of ``np.min`` on the nodes: a NaN anywhere makes the minimum NaN, which fails neither
comparison (the solver itself reports non-finite iterates).

``advanced_history`` is ``CableHistory.advanced``: the new strain and every rate of the level
just accepted, in one pass over the nodes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: ``domain_violation``'s answers
INSIDE, SLACK, VERTICAL = 0, 1, 2


@njit(cache=True)
def domain_violation(tension, depression, cos_limit):  # noqa: ANN001, ANN201
    """SLACK if min(T) <= 0, else VERTICAL if min |cos(phi)| < cos_limit, else INSIDE (both
    minima as ``np.min`` takes them: NaN if any entry is NaN)."""
    lowest = math.inf
    for value in tension:
        if value != value:  # NaN: np.min is NaN, and NaN <= 0 is false
            lowest = value
            break
        lowest = min(lowest, value)
    if lowest <= 0.0:
        return SLACK
    # |phi| below acos(cos_limit) (less a margin far above cos's rounding) has
    # |cos(phi)| > cos_limit for certain: cos is even and falls on [0, pi]. Only the other
    # nodes (none in a taut tow) need their cosine: the answer is the same, without a
    # cosine a node every step (~20 us at 1000 nodes, docs/performance.md round 7)
    safe = math.acos(cos_limit) * (1.0 - 1e-6) if cos_limit <= 1.0 else -1.0
    flattest = math.inf
    for phi in depression:
        if abs(phi) <= safe:
            continue
        c = abs(math.cos(phi))
        if c != c:
            flattest = c
            break
        flattest = min(flattest, c)
    if flattest < cos_limit:
        return VERTICAL
    return INSIDE


@njit(cache=True)
def old_level(y_old, node_rates, strain, strain_rate, compliance, damped, old, strain_old):  # noqa: ANN001, ANN201, PLR0913
    """Fill ``old`` (2, N, 6) with the old node states y_old (6, N) and their rates
    node_rates (6, N), node-major, and ``strain_old`` (2, N) with the old strain and its rate:
    the history's ``strain``, ``strain_rate`` with Kelvin-Voigt damping (``damped``), else eT
    and e T_t (the strain of the paper's cable at both levels)."""
    for j in range(y_old.shape[1]):
        for k in range(6):
            old[0, j, k] = y_old[k, j]
            old[1, j, k] = node_rates[k, j]
        if damped:
            strain_old[0, j] = strain[j]
            strain_old[1, j] = strain_rate[j]
        else:
            strain_old[0, j] = compliance * y_old[0, j]
            strain_old[1, j] = compliance * node_rates[0, j]


@njit(cache=True)
def advanced_history(  # noqa: ANN201, PLR0913
    y_old,  # noqa: ANN001
    y_new,  # noqa: ANN001
    strain,  # noqa: ANN001
    strain_rate,  # noqa: ANN001
    node_rates,  # noqa: ANN001
    strain_slope,  # noqa: ANN001
    strain_intercept,  # noqa: ANN001
    damped,  # noqa: ANN001
    gamma,  # noqa: ANN001
    dt,  # noqa: ANN001
):
    """The history at the new level (``CableHistory.advanced``) in one pass over the nodes:
    (strain, strain rate, node rates) as new arrays (N,), (N,), (6, N).

    The new strain is slope * T_new + intercept with Kelvin-Voigt damping (``damped``), else
    slope * T_new with slope = e (cable/damping.py); every rate is generalised-alpha's
    v_{n+1} = (y_{n+1} - y_n) / (gamma dt) - ((1 - gamma) / gamma) v_n
    (numerics/level_kernels.py), evaluated in the same order, so the same floats as numpy's."""
    nodes = y_old.shape[1]
    scale = gamma * dt
    carry = (1.0 - gamma) / gamma
    strain_new = np.empty(nodes)
    strain_rate_new = np.empty(nodes)
    node_rates_new = np.empty((6, nodes))
    for j in range(nodes):
        if damped:
            value = strain_slope * y_new[0, j] + strain_intercept[j]
        else:
            value = strain_slope * y_new[0, j]
        strain_new[j] = value
        strain_rate_new[j] = (value - strain[j]) / scale - carry * strain_rate[j]
        for k in range(6):
            node_rates_new[k, j] = (y_new[k, j] - y_old[k, j]) / scale - carry * node_rates[k, j]
    return strain_new, strain_rate_new, node_rates_new
