"""Compiled kernels of the cable equations: the loads, the slope (1)-(6) and the box cells.

These are the only implementation of the equations (``equations.loads``/``slope`` and
``box_scheme.prepare_cells`` are thin wrappers over them): one point at a time, on plain floats
and arrays, compiled by numba (``cache=True``: the machine code is kept next to this module,
so only the first process after an install compiles). The derivation and the symbolic check
are those of cable/equations.py (docs/derivation.md, tests/unit/test_derivation.py).

``point_loads``, ``point_slope`` and ``_cell`` are inlined into their compiled callers
(``inline="always"``: numba's IR-level inlining, same operations in the same order, so the
residuals are bitwise those of a call): as calls, their tuple returns and array arguments cost
more than the arithmetic, 0.55-0.66 us a cell against 0.15-0.23 us inlined (1000 cells, this
machine, docs/performance.md round 4).

``params`` packs the constants of a cable in the air, in this order:

    mass_per_length mu, gravity g, diameter d_0, c_t, c_n, extra_inertia k, wind (3, fixed frame)

The wind in ``params`` is the uniform one (the steady solves, ``loads_many``, ``slope_many``);
the box cells take a wind per cell instead (``cell_wind``, (N-1, 3), fixed frame: a wind field
evaluated where the cells are, ``towflight.node_wind``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MU, GRAVITY, DIAMETER, CT, CN, EXTRA, WX, WY, WZ = range(9)


@njit(cache=True, inline="always")
def point_loads(theta, phi, ut, un, ub, strain, rho, wind, params):  # noqa: ANN001, ANN201
    """(f_t, f_n, f_b) of section 2 at one point: gravity plus tangential and normal drag on
    the velocity relative to the air ``wind`` (3, fixed frame), drag diameter
    d_0 sqrt(1 + strain) (constant volume)."""
    cp, sp = math.cos(phi), math.sin(phi)
    wx, wy, wz = wind[0], wind[1], wind[2]
    if wx != 0.0 or wy != 0.0 or wz != 0.0:
        ct, st = math.cos(theta), math.sin(theta)
        # components of the wind on t, n, b (cable/equations.py's triad)
        ut = ut - (-wx * ct * cp - wy * st * cp + wz * sp)
        un = un - (wx * ct * sp + wy * st * sp + wz * cp)
        ub = ub - (-wx * st + wy * ct)
    mu, g = params[MU], params[GRAVITY]
    half_rho_d = 0.5 * rho * params[DIAMETER] * math.sqrt(1.0 + strain)
    cross = math.sqrt(un * un + ub * ub)
    f_t = mu * g * sp - half_rho_d * math.pi * params[CT] * ut * abs(ut)
    f_n = -mu * g * cp + half_rho_d * params[CN] * un * cross
    f_b = half_rho_d * params[CN] * ub * cross
    return f_t, f_n, f_b


@njit(cache=True, inline="always")
def point_slope(y, y_t, strain, strain_rate, rho, wind, params):  # noqa: ANN001, ANN201
    """y_s of (1)-(6) at one point, as a 6-tuple, from y, y_t (6-tuples or (6,) arrays), the
    strain and its rate, and the wind there (3, fixed frame).

    The terms multiplied by k = params[EXTRA] are the printed form's mu strain_t / (1 + strain)
    terms (zero in the material form); see cable/equations.py.
    """
    T, theta, phi, ut, un, ub = y[0], y[1], y[2], y[3], y[4], y[5]
    # the tension rate enters through strain_rate only
    theta_t, phi_t, ut_t, un_t, ub_t = y_t[1], y_t[2], y_t[3], y_t[4], y_t[5]
    mu, k = params[MU], params[EXTRA]
    f_t, f_n, f_b = point_loads(theta, phi, ut, un, ub, strain, rho, wind, params)
    cp, sp = math.cos(phi), math.sin(phi)
    tp = sp / cp
    stretch = 1.0 + strain
    inv_T = 1.0 / T
    mu_T = mu * inv_T
    extra = k * mu * strain_rate * inv_T / stretch
    w = ut - un * tp  # u_t - u_n tan(phi) of (2), (6)
    T_s = (
        k * mu * ut / stretch * strain_rate
        - mu * ut_t
        - mu * ub * cp * theta_t
        + mu * un * phi_t
        + f_t
    )
    theta_s = -extra * ub / cp + mu_T / cp * ub_t - mu_T * w * theta_t + f_b * inv_T / cp
    phi_s = extra * un + mu_T * ub * sp * theta_t - mu_T * un_t - mu_T * ut * phi_t - f_n * inv_T
    ut_s = (
        extra * (un * un + ub * ub)
        - strain_rate
        - mu_T * un * un_t
        - mu_T * ub * ub_t
        + mu_T * ub * ut * cp * theta_t
        - mu_T * ut * un * phi_t
        - inv_T * (un * f_n + ub * f_b)
    )
    un_s = (
        -extra * (ut * un + ub * ub * tp)
        + mu_T * ut * un_t
        + mu_T * ub * tp * ub_t
        - mu_T * ub * (2.0 * ut - un * tp) * sp * theta_t
        + (mu_T * ut * ut - stretch) * phi_t
        + inv_T * (ut * f_n + ub * tp * f_b)
    )
    ub_s = (
        -extra * ub * w
        + mu_T * w * ub_t
        - cp * (mu_T * w * w - stretch) * theta_t
        + inv_T * w * f_b
    )
    return T_s, theta_s, phi_s, ut_s, un_s, ub_s


@njit(cache=True)
def loads_many(y, strain, rho, params):  # noqa: ANN001, ANN201
    """point_loads at every column of y (6, M): returns (3, M)."""
    m = y.shape[1]
    out = np.empty((3, m))
    wind = params[WX : WZ + 1]
    for i in range(m):
        f = point_loads(
            y[1, i], y[2, i], y[3, i], y[4, i], y[5, i], strain[i], rho[i], wind, params
        )
        out[0, i], out[1, i], out[2, i] = f
    return out


@njit(cache=True)
def slope_many(y, y_t, strain, strain_rate, rho, params):  # noqa: ANN001, ANN201
    """point_slope at every column of y, y_t (6, M): returns (6, M)."""
    m = y.shape[1]
    out = np.empty((6, m))
    wind = params[WX : WZ + 1]
    for i in range(m):
        column = point_slope(y[:, i], y_t[:, i], strain[i], strain_rate[i], rho[i], wind, params)
        for r in range(6):
            out[r, i] = column[r]
    return out


@njit(cache=True, inline="always")
def _cell(j, nodes, old, levels, strain_old, strain_intercept, ds, rho, wind, params, work):  # noqa: ANN001, ANN201, PLR0913
    """The six residuals of cell j (nodes j, j+1) as a tuple:

        y_{j+1} - y_j - ds_j [A(ybar) ybar_t + b(ybar)]

    at the equations' time level: states y_a = y_old + alpha_f (y_new - y_old) and rates
    v_m = ratio (y_new - y_old) / dt + (1 - ratio) v_old (numerics/generalized_alpha.py), with
    ybar, ybar_t the means of the two nodes'. ``nodes`` (N, 6) are the new node states,
    ``old`` (2, N, 6) the old states and rates; ``levels`` = (alpha_f, ratio, 1/dt, strain
    slope, centre speed / last cell length); the new strain is strain slope * T_new +
    ``strain_intercept`` (cable/damping.py). On the last cell of a paying-out cable the rate is
    taken at fixed s: minus the centre speed times the slope (cable/box_scheme.py).
    """
    af, ratio, inv_dt = levels[0], levels[1], levels[2]
    strain_slope, end_speed = levels[3], levels[4]
    a, b = j, j + 1
    speed = end_speed if b == nodes.shape[0] - 1 else 0.0
    centre, centre_rate, difference = work[0], work[1], work[2]
    for i in range(6):
        da = nodes[a, i] - old[0, a, i]
        db = nodes[b, i] - old[0, b, i]
        ya = old[0, a, i] + af * da
        yb = old[0, b, i] + af * db
        ra = ratio * da * inv_dt + (1.0 - ratio) * old[1, a, i]
        rb = ratio * db * inv_dt + (1.0 - ratio) * old[1, b, i]
        centre[i] = 0.5 * (ya + yb)
        difference[i] = yb - ya
        centre_rate[i] = 0.5 * (ra + rb) - speed * (yb - ya)
    ea_new = strain_slope * nodes[a, 0] + strain_intercept[a]
    eb_new = strain_slope * nodes[b, 0] + strain_intercept[b]
    dea, deb = ea_new - strain_old[0, a], eb_new - strain_old[0, b]
    ea = strain_old[0, a] + af * dea
    eb = strain_old[0, b] + af * deb
    era = ratio * dea * inv_dt + (1.0 - ratio) * strain_old[1, a]
    erb = ratio * deb * inv_dt + (1.0 - ratio) * strain_old[1, b]
    e = 0.5 * (ea + eb)
    e_t = 0.5 * (era + erb) - speed * (eb - ea)
    slope = point_slope(centre, centre_rate, e, e_t, rho[j], wind[j], params)
    h = ds[j]
    return (
        difference[0] - h * slope[0],
        difference[1] - h * slope[1],
        difference[2] - h * slope[2],
        difference[3] - h * slope[3],
        difference[4] - h * slope[4],
        difference[5] - h * slope[5],
    )


@njit(cache=True)
def cell_residuals(nodes, old, levels, strain_old, strain_intercept, ds, rho, wind, params, out):  # noqa: ANN001, ANN201, PLR0913, E501
    """The residuals of every cell into out (6 (N-1),), cell-major (``_cell``'s arguments);
    ``strain_old`` (2, N): old strain and strain rate, ``ds``, ``rho`` (N-1,): the cell
    lengths at the equations' level and the air density at the cells; ``wind`` (N-1, 3):
    the wind at the cells."""
    work = np.empty((3, 6))
    for j in range(nodes.shape[0] - 1):
        r = _cell(j, nodes, old, levels, strain_old, strain_intercept, ds, rho, wind, params, work)
        for i in range(6):
            out[6 * j + i] = r[i]


@njit(cache=True)
def cell_jacobian(  # noqa: ANN201, PLR0913
    nodes,
    old,
    levels,
    strain_old,
    strain_intercept,
    ds,
    rho,
    wind,
    params,
    base,
    steps,
    ab,
    diagonal,
    row0,
    col0,  # noqa: ANN001, E501
):
    """Forward differences of every cell's residuals in its own 12 unknowns, into the LAPACK
    band storage ``ab`` (row ``diagonal`` + r - c holds entry (r, c)); cell j's rows start at
    row0 + 6 j, node n's unknowns at col0 + 6 n. ``steps`` (N, 6): the difference steps;
    ``base`` (6 (N-1),): the cells' residuals at ``nodes`` (``cell_residuals``' output: the
    step's residual has them, so each cell is evaluated only at its perturbed states).

    A cell's residual r = y_b - y_a - ds A(ybar) ybar_t - ds b(ybar) (``_cell``) depends on
    its two nodes' new states through y_b - y_a and through the centre's state, rate and
    strain, which take the two nodes' states with equal weights (alpha_f / 2, ratio / (2 dt),
    and the strain slope for the tension) unless the cell's end moves (the last cell of a
    paying-out cable: the rate then has -speed (y_b - y_a)). So, on a fixed cell,

        d r / d y_b,k = d r / d y_a,k + 2 alpha_f e_k,

    e_k the k-th unit vector (y_b - y_a at the equations' level is alpha_f (y_b - y_a) new
    plus old terms): node b's six columns follow from node a's differences, and each cell is
    evaluated 6 times (12 for a moving last cell, both nodes differenced) besides ``base``.
    The identity is checked against differences of both nodes in tests/unit/test_kernels.py."""
    af, end_speed = levels[0], levels[4]
    last = nodes.shape[0] - 2  # the last cell, whose end may move
    work = np.empty((3, 6))
    for j in range(nodes.shape[0] - 1):
        fixed = j != last or end_speed == 0.0
        for n in range(j, j + 1 if fixed else j + 2):
            for k in range(6):
                value = nodes[n, k]
                nodes[n, k] = value + steps[n, k]
                h = nodes[n, k] - value  # the representable step
                r = _cell(
                    j,
                    nodes,
                    old,
                    levels,
                    strain_old,
                    strain_intercept,
                    ds,
                    rho,
                    wind,
                    params,
                    work,
                )
                nodes[n, k] = value
                column = col0 + 6 * n + k
                row = diagonal + row0 + 6 * j - column
                for i in range(6):
                    ab[row + i, column] = (r[i] - base[6 * j + i]) / h
                if fixed:  # node b's column: the same but for y_b - y_a's own term
                    for i in range(6):
                        ab[row - 6 + i, column + 6] = ab[row + i, column]
                    ab[row - 6 + k, column + 6] += 2.0 * af


@njit(cache=True)
def aircraft_end_rows(top, tow_velocity, release, out):  # noqa: ANN001, ANN201
    """The three aircraft-end rows into out (3,): (u_t, u_n, u_b) at s = L minus the tow
    point's velocity (U, V, W) on the triad and ``release`` = (1 + strain) u_c along t.

    The tow point holds the material point s = L(t), so R(L(t), t) = R_tow(t) and
    V(L) = V_tow - L' dR/ds = V_tow + (1 + strain) u_c t: the winch releases stretched cable
    (docs/derivation.md, "The payout boundary"). The paper's section 2 writes u_c alone, the
    limit strain -> 0.
    """
    theta, phi = top[1], top[2]
    U, V, W = tow_velocity[0], tow_velocity[1], tow_velocity[2]
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(phi), math.sin(phi)
    out[0] = top[3] - (-U * ct * cp - V * st * cp + W * sp + release)
    out[1] = top[4] - (U * ct * sp + V * st * sp + W * cp)
    out[2] = top[5] - (-U * st + V * ct)


@njit(cache=True)
def body_end(node):  # noqa: ANN001, ANN201
    """(cable force on the body -T t, cable velocity u_t t + u_n n + u_b b) at s = 0, fixed
    frame, from the states (T, theta, phi, u_t, u_n, u_b) of the body-end node."""
    tension, theta, phi = node[0], node[1], node[2]
    ut, un, ub = node[3], node[4], node[5]
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(phi), math.sin(phi)
    t = np.array([-ct * cp, -st * cp, sp])
    n = np.array([ct * sp, st * sp, cp])
    b = np.array([-st, ct, 0.0])
    return -tension * t, ut * t + un * n + ub * b


@njit(cache=True)
def _steady_shape_slope(shape, velocity, compliance, rho, params):  # noqa: ANN001, ANN201
    """(T_s, theta_s, phi_s) of the steady cable: (1)-(3) with y_t = 0 and the velocity on
    the triad that of the tow point (steady/cable_ode.py)."""
    theta, phi = shape[1], shape[2]
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(phi), math.sin(phi)
    U, V, W = velocity[0], velocity[1], velocity[2]
    y = (
        shape[0],
        theta,
        phi,
        -U * ct * cp - V * st * cp + W * sp,
        U * ct * sp + V * st * sp + W * cp,
        -U * st + V * ct,
    )
    zero = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    s = point_slope(y, zero, compliance * shape[0], 0.0, rho, params[WX : WZ + 1], params)
    out = np.empty(3)
    out[0], out[1], out[2] = s[0], s[1], s[2]
    return out


@njit(cache=True)
def steady_shape_rk4(arc, start, velocity, compliance, rho, params, max_step):  # noqa: ANN001, ANN201
    """(T, theta, phi) at the arc lengths ``arc`` by the classical Runge-Kutta method from
    ``start`` at arc[0], steps of at most ``max_step``; returns (shape (3, N), the index of
    the first element where T <= 0 was met, or -1)."""
    n = arc.shape[0]
    out = np.empty((3, n))
    state = start.copy()
    out[:, 0] = state
    for j in range(n - 1):
        length = arc[j + 1] - arc[j]
        m = max(1, int(math.ceil(length / max_step)))
        h = length / m
        for _ in range(m):
            k1 = _steady_shape_slope(state, velocity, compliance, rho, params)
            k2 = _steady_shape_slope(state + 0.5 * h * k1, velocity, compliance, rho, params)
            k3 = _steady_shape_slope(state + 0.5 * h * k2, velocity, compliance, rho, params)
            k4 = _steady_shape_slope(state + h * k3, velocity, compliance, rho, params)
            state = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if not state[0] > 0.0:
                return out, j
        out[:, j + 1] = state
    return out, -1
