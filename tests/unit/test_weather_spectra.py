"""The turbulence spectra derived here with sympy: the specifications' one-dimensional
spectra integrate to sigma^2, and they are the longitudinal and transverse spectra of the
isotropic energy spectra E(k) that towflight.weather samples (Pope, Turbulent Flows,
eq. 6.211-6.212, written out below), and ``spectra.py`` evaluates the same formulas."""

import math

import numpy as np
import pytest
import sympy as sp
from scipy import integrate

from towflight.weather import spectra

k, k1, L, sigma, x = sp.symbols("k k1 L sigma x", positive=True)
A = sp.gamma(sp.Rational(1, 3)) / (sp.sqrt(sp.pi) * sp.gamma(sp.Rational(5, 6)))


def _dryden(dimensionless: bool = False):
    """E(k), Phi_u, Phi_v; ``dimensionless``: L = sigma = 1 (k in 1/L, spectra in sigma^2 L:
    every form is sigma^2 L times a function of k L, so this loses nothing and integrates
    faster)."""
    e = sp.Rational(8) / sp.pi * sigma**2 * L * (k * L) ** 4 / (1 + (k * L) ** 2) ** 3
    phi_u = sigma**2 * 2 * L / sp.pi / (1 + (L * k1) ** 2)
    phi_v = sigma**2 * L / sp.pi * (1 + 3 * (L * k1) ** 2) / (1 + (L * k1) ** 2) ** 2
    if dimensionless:
        return tuple(f.subs({L: 1, sigma: 1}) for f in (e, phi_u, phi_v))
    return e, phi_u, phi_v


def test_dryden_spectra_integrate_to_sigma_squared():
    e, phi_u, phi_v = _dryden()
    assert sp.simplify(sp.integrate(phi_u, (k1, 0, sp.oo)) - sigma**2) == 0
    assert sp.simplify(sp.integrate(phi_v, (k1, 0, sp.oo)) - sigma**2) == 0
    # the energy spectrum holds the kinetic energy of three components: 3/2 sigma^2
    assert sp.simplify(sp.integrate(e, (k, 0, sp.oo)) - sp.Rational(3, 2) * sigma**2) == 0


def test_dryden_component_spectra_come_from_the_isotropic_energy_spectrum():
    e, phi_u, phi_v = _dryden(dimensionless=True)
    e11 = sp.integrate(e / k * (1 - k1**2 / k**2), (k, k1, sp.oo))
    e22 = sp.integrate(e / k * (1 + k1**2 / k**2), (k, k1, sp.oo)) / 2
    assert sp.simplify(e11 - phi_u) == 0
    assert sp.simplify(e22 - phi_v) == 0


def test_von_karman_constant_makes_L_the_integral_scale_and_normalises():
    # Phi_u(0) = 2 L sigma^2 / pi (L the integral scale) and int Phi_u = sigma^2 fix a
    integral = sp.integrate((1 + x**2) ** sp.Rational(-5, 6), (x, 0, sp.oo))  # x = a L Omega
    assert sp.simplify(2 / (sp.pi * A) * integral - 1) == 0
    assert float(A) == pytest.approx(1.339, abs=5e-4)
    assert pytest.approx(float(A), rel=1e-14) == spectra.VON_KARMAN_A
    # the energy spectrum's constant 55 / (9 pi): int E dk = 3/2 sigma^2
    shape = sp.integrate(x**4 * (1 + x**2) ** sp.Rational(-17, 6), (x, 0, sp.oo))  # x = a k L
    assert sp.simplify(sp.Rational(55) / (9 * sp.pi) / A * shape - sp.Rational(3, 2)) == 0


def test_von_karman_component_spectra_come_from_the_energy_spectrum():
    # E_11 and E_22 by quadrature of the energy spectrum against the specification's forms
    length, s = 762.0, 1.7
    for omega in (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 0.1):

        def e11(kk, om=omega):
            return spectra.energy_spectrum("von_karman", kk, s, length) / kk * (1 - om**2 / kk**2)

        def e22(kk, om=omega):
            return (
                spectra.energy_spectrum("von_karman", kk, s, length) / kk * (1 + om**2 / kk**2) / 2
            )

        got_u = integrate.quad(e11, omega, np.inf, limit=400, epsrel=1e-10)[0]
        got_v = integrate.quad(e22, omega, np.inf, limit=400, epsrel=1e-10)[0]
        phi_u = s**2 * 2 * length / math.pi / (1 + (float(A) * length * omega) ** 2) ** (5 / 6)
        x2 = (float(A) * length * omega) ** 2
        phi_v = s**2 * length / math.pi * (1 + 8 / 3 * x2) / (1 + x2) ** (11 / 6)
        assert got_u == pytest.approx(phi_u, rel=1e-7)
        assert got_v == pytest.approx(phi_v, rel=1e-7)
        assert spectra.longitudinal_spectrum("von_karman", omega, s, length) == pytest.approx(
            got_u, rel=1e-7
        )
        assert spectra.transverse_spectrum("von_karman", omega, s, length) == pytest.approx(
            got_v, rel=1e-7
        )


def test_code_evaluates_the_derived_dryden_formulas():
    e, phi_u, phi_v = _dryden()
    values = {sigma: 2.3, L: 533.4}
    for kk in (1e-4, 1e-3, 2e-3, 0.05):
        assert spectra.energy_spectrum("dryden", kk, 2.3, 533.4) == pytest.approx(
            float(e.subs(values).subs(k, kk)), rel=1e-13
        )
        assert spectra.longitudinal_spectrum("dryden", kk, 2.3, 533.4) == pytest.approx(
            float(phi_u.subs(values).subs(k1, kk)), rel=1e-13
        )
        assert spectra.transverse_spectrum("dryden", kk, 2.3, 533.4) == pytest.approx(
            float(phi_v.subs(values).subs(k1, kk)), rel=1e-13
        )
    with pytest.raises(ValueError, match="allowed: dryden, von_karman"):
        spectra.energy_spectrum("kaimal", 1.0, 1.0, 1.0)
