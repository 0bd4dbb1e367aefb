"""The cable's shape and node velocities from the states, compiled (what every record needs).

The same arithmetic, in the same order, as the numpy forms they replaced (so the records are
bitwise those of before): the triad of cable/equations.py, t = (-cos th cos ph, -sin th cos ph,
sin ph), n = (cos th sin ph, sin th sin ph, cos ph), b = (-sin th, cos th, 0); positions by
dR/ds = -(1 + strain) t integrated from the aircraft end with the trapezoidal rule; velocities
V = u_t t + u_n n + u_b b. One call per record instead of some twenty numpy calls on arrays of
a few tens of nodes; ``node_table`` gives both from one evaluation of each node's triad,
with the states, as the one per-node array a record holds; ``node_tables`` makes those of
many levels in one call (the results writer's flush), into the arrays the files hold.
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
def _fill_table(table, arc_length, states, ds, strain, compliance, aircraft_position, stretched):  # noqa: ANN001, ANN202, PLR0913
    """A level's node table into ``table`` (N, 13); ``stretched`` (3, N) is scratch."""
    nodes = arc_length.shape[0]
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


@njit(cache=True)
def node_table(arc_length, states, ds, strain, compliance, aircraft_position):  # noqa: ANN001, ANN201, PLR0913
    """A level's per-node values as one (N, 13) array, a row per node: s, the position (3),
    T, theta, phi, u_t, u_n, u_b and the velocity (3) (the columns of
    ``results.records.NODE_COLUMNS``), from the node states node-major (``states[6 j + k]``,
    as the unknowns hold them); positions and velocities as ``node_positions`` and
    ``node_velocities`` make them, from one evaluation of each node's triad. ``strain`` at
    every node, or empty for the paper's cable, eT (``compliance`` times the tension)."""
    nodes = arc_length.shape[0]
    table = np.empty((nodes, 13))
    _fill_table(
        table, arc_length, states, ds, strain, compliance, aircraft_position, np.empty((3, nodes))
    )
    return table


@njit(cache=True, nogil=True)  # the results writer's thread runs it beside the loop
def node_tables(  # noqa: PLR0913
    offsets,  # noqa: ANN001
    arc_lengths,  # noqa: ANN001
    unknowns,  # noqa: ANN001
    n_body,  # noqa: ANN001
    strains,  # noqa: ANN001
    damped,  # noqa: ANN001
    compliance,  # noqa: ANN001
    aircraft_positions,  # noqa: ANN001
    first,  # noqa: ANN001
    columns,  # noqa: ANN001
):  # noqa: ANN201
    """Many levels' node tables (``node_table``'s, bit for bit: the same ``_fill_table``, the
    same ds = s_{j+1} - s_j as ``np.diff``) in one call, scattered into per-quantity arrays
    of levels x width rows. Level k has the nodes ``offsets[k]:offsets[k + 1]`` of the
    concatenated ``arc_lengths`` (and of ``strains``, read where ``damped[k]``; eT
    elsewhere), its unknowns x (``n_body`` of the body, then the node states node-major, 6 a
    node; the levels' x one after the other in ``unknowns``), the tow point
    ``aircraft_positions[k]``; it goes to row ``first + k`` of each of ``columns`` (a tuple
    of seven arrays: s, position (3), T, theta, phi, (u_t, u_n, u_b), velocity (3), each
    (rows, width) or (rows, width, 3)), NaN past its node count."""
    arc_out, position_out, tension_out, azimuth_out, depression_out, tnb_out, velocity_out = columns
    width = arc_out.shape[1]
    largest = 0
    for k in range(offsets.shape[0] - 1):
        largest = max(largest, offsets[k + 1] - offsets[k])
    table = np.empty((largest, 13))
    no_strain = np.empty(0)
    nan = math.nan
    for k in range(offsets.shape[0] - 1):
        start, nodes = offsets[k], offsets[k + 1] - offsets[k]
        arc = arc_lengths[start : start + nodes]
        ds = np.empty(nodes - 1)
        for j in range(nodes - 1):
            ds[j] = arc[j + 1] - arc[j]
        strain = strains[start : start + nodes] if damped[k] else no_strain
        level = table[:nodes]
        _fill_table(
            level,
            arc,
            unknowns[(k + 1) * n_body + 6 * start : (k + 1) * n_body + 6 * (start + nodes)],
            ds,
            strain,
            compliance,
            aircraft_positions[k],
            np.empty((3, nodes)),
        )
        row = first + k
        for j in range(nodes):
            arc_out[row, j] = level[j, 0]
            tension_out[row, j] = level[j, 4]
            azimuth_out[row, j] = level[j, 5]
            depression_out[row, j] = level[j, 6]
            for a in range(3):
                position_out[row, j, a] = level[j, 1 + a]
                tnb_out[row, j, a] = level[j, 7 + a]
                velocity_out[row, j, a] = level[j, 10 + a]
        for j in range(nodes, width):
            arc_out[row, j] = nan
            tension_out[row, j] = nan
            azimuth_out[row, j] = nan
            depression_out[row, j] = nan
            for a in range(3):
                position_out[row, j, a] = nan
                tnb_out[row, j, a] = nan
                velocity_out[row, j, a] = nan


@njit(cache=True, nogil=True)
def node_ends(  # noqa: PLR0913
    offsets,  # noqa: ANN001
    arc_lengths,  # noqa: ANN001
    unknowns,  # noqa: ANN001
    n_body,  # noqa: ANN001
    strains,  # noqa: ANN001
    damped,  # noqa: ANN001
    compliance,  # noqa: ANN001
    aircraft_positions,  # noqa: ANN001
    ends,  # noqa: ANN001
):  # noqa: ANN201
    """The body end's row of each level's node table, position and velocity (``ends[k]``:
    x, y, z, vx, vy, vz), without the rest of the table: what a row of timeseries.csv needs.
    The levels as ``node_tables`` takes them; the values ``node_table``'s bit for bit: the
    products of ``_stretched_tangent`` at every node and the same running sums from the aircraft
    end as ``_integrated`` (R_0 = R(L) + sum of ds_j <(1 + e) t>_j, j = N-2 ... 0, the
    same operations in the same order, one pass from the aircraft end instead of three),
    the same ``_velocity`` at node 0."""
    for k in range(offsets.shape[0] - 1):
        start, nodes = offsets[k], offsets[k + 1] - offsets[k]
        arc = arc_lengths[start : start + nodes]
        first = (k + 1) * n_body + 6 * start
        states = unknowns[first : first + 6 * nodes]
        x = y = z = 0.0
        # node j + 1's (1 + e) t, as _stretched_tangent makes it
        after_x = after_y = after_z = 0.0
        for j in range(nodes - 1, -1, -1):
            ct, st = math.cos(states[6 * j + 1]), math.sin(states[6 * j + 1])
            cp, sp = math.cos(states[6 * j + 2]), math.sin(states[6 * j + 2])
            stretch = 1.0 + (strains[start + j] if damped[k] else compliance * states[6 * j])
            # _stretched_tangent's products, in its order
            here_x, here_y, here_z = stretch * (-ct * cp), stretch * (-st * cp), stretch * sp
            if j < nodes - 1:
                half_ds = 0.5 * (arc[j + 1] - arc[j])
                dx = half_ds * (after_x + here_x)
                dy = half_ds * (after_y + here_y)
                dz = half_ds * (after_z + here_z)
                if j == nodes - 2:  # the first term as it is (0.0 + -0.0 would be +0.0)
                    x, y, z = dx, dy, dz
                else:
                    x, y, z = x + dx, y + dy, z + dz
            after_x, after_y, after_z = here_x, here_y, here_z
            if j == 0:
                _velocity(states[3], states[4], states[5], ct, st, cp, sp, ends[k : k + 1, 3:], 0)
        ends[k, 0] = aircraft_positions[k, 0] + x
        ends[k, 1] = aircraft_positions[k, 1] + y
        ends[k, 2] = aircraft_positions[k, 2] + z
