"""Equations (1)-(6) against the vector momentum balance and compatibility, derived here.

For a material element of unstretched length ds and mass mu ds:

    momentum       mu dV/dt = d(T tau)/ds + F          tau = -t (aircraft-ward tangent)
    compatibility  dV/ds    = d/dt((1 + eT) tau)       (dR/ds = (1 + eT) tau, R_st = R_ts)

with V = u_t t + u_n n + u_b b and F = mu g k - drag. The triad, the chain rule and the drag
are written here with sympy, independently of towflight.cable.equations. For random states and
time derivatives, y_s is taken from the implementation and both vector residuals are evaluated:
the material form must satisfy them to rounding, the printed form must leave exactly the
momentum residual mu e T_t V / (1 + eT) (its inertia is (1 + eT) d/dt(mu V / (1 + eT))).
"""

import numpy as np
import pytest
import sympy as sp

from towflight.cable.equations import slope
from towflight.cable.properties import CableProperties
from towflight.environment import Environment


def _vector_residuals():
    T, th, ph, ut, un, ub = sp.symbols("T theta phi u_t u_n u_b", real=True)
    y = sp.Matrix([T, th, ph, ut, un, ub])
    ys = sp.Matrix(sp.symbols("T_s theta_s phi_s ut_s un_s ub_s", real=True))
    yt = sp.Matrix(sp.symbols("T_t theta_t phi_t ut_t un_t ub_t", real=True))
    mu, e, g, rho, d, c_t, c_n = sp.symbols("mu e g rho d c_t c_n", positive=True)
    wind = sp.Matrix(sp.symbols("w_x w_y w_z", real=True))

    # t obtained by rotating -i: depression phi about b, then azimuth theta about the vertical
    Rz = sp.Matrix([[sp.cos(th), -sp.sin(th), 0], [sp.sin(th), sp.cos(th), 0], [0, 0, 1]])
    Ry = sp.Matrix([[sp.cos(ph), 0, sp.sin(ph)], [0, 1, 0], [-sp.sin(ph), 0, sp.cos(ph)]])
    frame = Rz * Ry
    t = frame * sp.Matrix([-1, 0, 0])
    n = frame * sp.Matrix([0, 0, 1])
    b = t.cross(n)
    V = ut * t + un * n + ub * b

    def d_ds(expr):
        return expr.jacobian(y) * ys

    def d_dt(expr):
        return expr.jacobian(y) * yt

    rel = V - wind
    rel_t = rel.dot(t)
    rel_normal = rel - rel_t * t
    stretch = 1 + e * T
    drag = (
        sp.Rational(1, 2)
        * rho
        * d
        * sp.sqrt(stretch)
        * (
            sp.pi * c_t * rel_t * sp.Abs(rel_t) * t
            + c_n * sp.sqrt(rel_normal.dot(rel_normal)) * rel_normal
        )
    )
    F = mu * g * sp.Matrix([0, 0, 1]) - drag
    tau = -t
    momentum = mu * d_dt(V) - d_ds(T * tau) - F
    compat = d_ds(V) - d_dt(stretch * tau)
    extra = mu * e * yt[0] * V / stretch
    args = [y, ys, yt, mu, e, g, rho, d, c_t, c_n, wind]
    flat = [*y, *ys, *yt, mu, e, g, rho, d, c_t, c_n, *wind]
    return (
        sp.lambdify(flat, momentum, "numpy"),
        sp.lambdify(flat, compat, "numpy"),
        sp.lambdify(flat, extra, "numpy"),
        args,
    )


@pytest.fixture(scope="module")
def vector_form():
    return _vector_residuals()


def _random_states(rng, count):
    y = np.array(
        [
            rng.uniform(50, 5000, count),  # tension, N
            rng.uniform(-np.pi, np.pi, count),  # azimuth
            rng.uniform(-1.3, 1.3, count),  # depression (away from vertical)
            rng.uniform(-200, 200, count),
            rng.uniform(-200, 200, count),
            rng.uniform(-200, 200, count),
        ]
    )
    y_t = np.array(
        [
            rng.uniform(-5e4, 5e4, count),  # dT/dt, N/s: sharp transients included
            rng.uniform(-1, 1, count),
            rng.uniform(-1, 1, count),
            rng.uniform(-50, 50, count),
            rng.uniform(-50, 50, count),
            rng.uniform(-50, 50, count),
        ]
    )
    return y, y_t


@pytest.mark.parametrize("form", ["material", "printed"])
@pytest.mark.parametrize("wind", [(0.0, 0.0, 0.0), (12.0, -7.0, 3.0)])
def test_equations_match_vector_balance(vector_form, form, wind, measured):
    momentum, compat, extra, _ = vector_form
    # exaggerated compliance so the printed terms are far above rounding
    cable = CableProperties(compliance=1e-4, inertia_form=form)
    env = Environment(air_density=1.22, gravity=9.81, wind=np.array(wind))
    rng = np.random.default_rng(7)
    y, y_t = _random_states(rng, 200)
    y_s = slope(y, y_t, cable, env)
    consts = [
        cable.mass_per_length,
        cable.compliance,
        env.gravity,
        env.air_density,
        cable.diameter,
        cable.drag_coeff_tangential,
        cable.drag_coeff_normal,
        *wind,
    ]
    worst = 0.0
    for i in range(y.shape[1]):
        flat = [*y[:, i], *y_s[:, i], *y_t[:, i], *consts]
        mom = np.asarray(momentum(*flat), dtype=float).ravel()
        com = np.asarray(compat(*flat), dtype=float).ravel()
        ext = np.asarray(extra(*flat), dtype=float).ravel()
        # Scale of the terms that cancel: inertia mu |V_t|, tension T and the velocity
        # gradients. Rounding leaves ~1e-15 of the largest term (sums of ~20 terms with
        # factors up to 1/cos(1.3) ~ 4), so 1e-8 relative is safe, and it is still many orders
        # below any single missing or mis-signed term (the mutations tried were ~1e-2).
        scale_m = (
            cable.mass_per_length * (np.abs(y_t[3:, i]).sum() + np.abs(y[3:, i]).sum()) + y[0, i]
        )
        scale_c = np.abs(y_s[3:, i]).sum() + (1 + cable.compliance * y[0, i]) * 3
        expected = ext if form == "printed" else np.zeros(3)
        worst = max(worst, np.abs(mom - expected).max() / scale_m, np.abs(com).max() / scale_c)
        assert np.allclose(mom, expected, atol=1e-8 * scale_m), (i, mom, expected)
        assert np.allclose(com, 0.0, atol=1e-8 * scale_c), (i, com)
        if form == "printed":
            # the extra term itself is well above the tolerance, so the check means something
            assert np.abs(ext).max() > 1e-6 * scale_m
    windy = "wind" if any(wind) else "still air"
    measured(f"derivation residual, {form}, {windy} (relative)", worst)


def test_printed_and_material_differ_only_by_extra_terms():
    rng = np.random.default_rng(3)
    y, y_t = _random_states(rng, 50)
    env = Environment()
    printed = slope(y, y_t, CableProperties(inertia_form="printed"), env)
    material = slope(y, y_t, CableProperties(inertia_form="material"), env)
    y_t_no_tension_rate = y_t.copy()
    y_t_no_tension_rate[0] = 0.0
    # with T_t = 0 the two forms coincide exactly
    assert np.array_equal(
        slope(y, y_t_no_tension_rate, CableProperties(inertia_form="printed"), env),
        slope(y, y_t_no_tension_rate, CableProperties(inertia_form="material"), env),
    )
    assert np.abs(printed - material).max() > 0
