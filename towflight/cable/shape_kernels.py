"""The cable's shape and node velocities from the states, compiled (what every record needs).

The same arithmetic, in the same order, as the numpy forms they replaced (so the records are
bitwise those of before): the triad of cable/equations.py, t = (-cos th cos ph, -sin th cos ph,
sin ph), n = (cos th sin ph, sin th sin ph, cos ph), b = (-sin th, cos th, 0); positions by
dR/ds = -(1 + strain) t integrated from the aircraft end with the trapezoidal rule; velocities
V = u_t t + u_n n + u_b b. One call per record instead of some twenty numpy calls on arrays of
a few tens of nodes; ``node_table`` gives both from one evaluation of each node's triad,
with the states, as the one per-node array a record holds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _stretched_tangent(stretch, ct, st, cp, sp, stretched, j):  # noqa: ANN001, ANN202, PLR0913
    """Column j of (1 + strain) t, the shape's dR/ds up to sign."""
    stretched[0, j] = stretch * (-ct * cp)
    stretched[1, j] = stretch * (-st * cp)
    stretched[2, j] = stretch * sp


@njit(cache=True)
def _velocity(ut, un, ub, ct, st, cp, sp, velocities, j):  # noqa: ANN001, ANN202, PLR0913
    """Row j of the velocities: u_t t + u_n n + u_b b."""
    velocities[j, 0] = ut * (-ct * cp) + un * (ct * sp) + ub * (-st)
    velocities[j, 1] = ut * (-st * cp) + un * (st * sp) + ub * ct
    velocities[j, 2] = ut * sp + un * cp + ub * 0.0


@njit(cache=True)
def _integrated(stretched, ds, aircraft_position, positions):  # noqa: ANN001, ANN202
    """R(L) = aircraft_position, R_j = R_{j+1} + ds_j <(1 + e) t>_j, into ``positions``."""
    nodes = stretched.shape[1]
    for k in range(3):
        positions[nodes - 1, k] = aircraft_position[k]
        offset = 0.0
        for j in range(nodes - 2, -1, -1):
            increment = 0.5 * ds[j] * (stretched[k, j + 1] + stretched[k, j])
            # the first term as it is (0.0 + -0.0 would be +0.0): a running sum from the end
            offset = increment if j == nodes - 2 else offset + increment
            positions[j, k] = aircraft_position[k] + offset


@njit(cache=True)
def node_positions(y, ds, strain, aircraft_position):  # noqa: ANN001, ANN201
    """Node positions (N, 3): R(L) = aircraft_position, R_j = R_{j+1} + ds_j <(1 + e) t>_j."""
    nodes = y.shape[1]
    stretched = np.empty((3, nodes))
    for j in range(nodes):
        ct, st = math.cos(y[1, j]), math.sin(y[1, j])
        cp, sp = math.cos(y[2, j]), math.sin(y[2, j])
        _stretched_tangent(1.0 + strain[j], ct, st, cp, sp, stretched, j)
    positions = np.empty((nodes, 3))
    _integrated(stretched, ds, aircraft_position, positions)
    return positions


@njit(cache=True)
def node_velocities(y):  # noqa: ANN001, ANN201
    """Node velocities (N, 3) in the fixed frame."""
    nodes = y.shape[1]
    velocities = np.empty((nodes, 3))
    for j in range(nodes):
        ct, st = math.cos(y[1, j]), math.sin(y[1, j])
        cp, sp = math.cos(y[2, j]), math.sin(y[2, j])
        _velocity(y[3, j], y[4, j], y[5, j], ct, st, cp, sp, velocities, j)
    return velocities


@njit(cache=True)
def node_table(arc_length, states, ds, strain, compliance, aircraft_position):  # noqa: ANN001, ANN201, PLR0913
    """A level's per-node values as one (N, 13) array, a row per node: s, the position (3),
    T, theta, phi, u_t, u_n, u_b and the velocity (3) (the columns of
    ``results.records.NODE_COLUMNS``), from the node states node-major (``states[6 j + k]``,
    as the unknowns hold them); positions and velocities as ``node_positions`` and
    ``node_velocities`` make them, from one evaluation of each node's triad. ``strain`` at
    every node, or empty for the paper's cable, eT (``compliance`` times the tension)."""
    nodes = arc_length.shape[0]
    stretched = np.empty((3, nodes))
    table = np.empty((nodes, 13))
    for j in range(nodes):
        for k in range(6):
            table[j, 4 + k] = states[6 * j + k]
        theta, phi = table[j, 5], table[j, 6]
        ct, st = math.cos(theta), math.sin(theta)
        cp, sp = math.cos(phi), math.sin(phi)
        strain_j = compliance * table[j, 4] if strain.shape[0] == 0 else strain[j]
        _stretched_tangent(1.0 + strain_j, ct, st, cp, sp, stretched, j)
        table[j, 0] = arc_length[j]
        _velocity(table[j, 7], table[j, 8], table[j, 9], ct, st, cp, sp, table[:, 10:13], j)
    _integrated(stretched, ds, aircraft_position, table[:, 1:4])
    return table
