"""The Dryden and von Karman turbulence spectra (MIL-F-8785C, MIL-HDBK-1797) and the
isotropic three-dimensional energy spectra they come from.

The specifications give one-sided spectra of each velocity component along the flight path,
in spatial frequency Omega (rad/m), for a component of standard deviation sigma and scale L:

    Dryden      Phi_u(Omega) = sigma^2 (2 L / pi) / (1 + (L Omega)^2)
                Phi_v(Omega) = sigma^2 (L / pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2
    von Karman  Phi_u(Omega) = sigma^2 (2 L / pi) / (1 + (a L Omega)^2)^(5/6)
                Phi_v(Omega) = sigma^2 (L / pi) (1 + 8/3 (a L Omega)^2) / (1 + (a L Omega)^2)^(11/6)

(u along the path: longitudinal; v and w across it: transverse, the same form), each with
integral over 0 < Omega < inf equal to sigma^2. a = Gamma(1/3) / (sqrt(pi) Gamma(5/6)) =
1.3390 makes L the longitudinal integral scale (the specifications round it to 1.339).
MIL-F-8785C writes the transverse spectra with the same L as the longitudinal one (L_u =
L_v = L_w above 2000 ft); MIL-HDBK-1797 writes the same curves with L_v = L_w = L_u / 2.

Both pairs are the longitudinal and transverse spectra of an isotropic, incompressible field
with the energy spectrum (one-sided, integral = 3/2 sigma^2)

    Dryden      E(k) = (8 / pi) sigma^2 L (k L)^4 / (1 + (k L)^2)^3
    von Karman  E(k) = (55 / (9 pi)) sigma^2 L (a k L)^4 / (1 + (a k L)^2)^(17/6)

through E_11(k1) = int_k1^inf E(k)/k (1 - k1^2/k^2) dk and
E_22(k1) = 1/2 int_k1^inf E(k)/k (1 + k1^2/k^2) dk (Pope, Turbulent Flows, eq. 6.211-6.212);
tests/unit/test_weather_spectra.py derives both with sympy. The synthesis
(``turbulence.py``) samples E(k), so a frozen field has the specified spectra along any line,
not only along the flight path.
"""

from __future__ import annotations

import math

import numpy as np

#: von Karman's constant a: L is the longitudinal integral scale (MIL specs round to 1.339)
VON_KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))

MODELS = ("dryden", "von_karman")


def energy_spectrum(model: str, k: np.ndarray, sigma: float, length: float) -> np.ndarray:
    """E(k), m^3/s^2, of the isotropic field whose component spectra are the model's
    (the module docstring's formulas); k in rad/m, sigma in m/s, length L in m."""
    kl = np.asarray(k, dtype=float) * length
    if model == "dryden":
        return (8.0 / math.pi) * sigma**2 * length * kl**4 / (1.0 + kl**2) ** 3
    if model == "von_karman":
        x = VON_KARMAN_A * kl
        return (55.0 / (9.0 * math.pi)) * sigma**2 * length * x**4 / (1.0 + x**2) ** (17.0 / 6.0)
    raise ValueError(f"unknown turbulence model {model!r}; allowed: {', '.join(MODELS)}")


def longitudinal_spectrum(model: str, omega: np.ndarray, sigma: float, length: float) -> np.ndarray:
    """Phi_u(Omega), m^3/s^2 per rad/m: the specifications' one-sided longitudinal spectrum."""
    lo = np.asarray(omega, dtype=float) * length
    if model == "dryden":
        return sigma**2 * (2.0 * length / math.pi) / (1.0 + lo**2)
    if model == "von_karman":
        return sigma**2 * (2.0 * length / math.pi) / (1.0 + (VON_KARMAN_A * lo) ** 2) ** (5.0 / 6.0)
    raise ValueError(f"unknown turbulence model {model!r}; allowed: {', '.join(MODELS)}")


def transverse_spectrum(model: str, omega: np.ndarray, sigma: float, length: float) -> np.ndarray:
    """Phi_v(Omega) = Phi_w(Omega): the specifications' one-sided transverse spectrum
    (MIL-F-8785C's form, L the field's longitudinal scale)."""
    lo = np.asarray(omega, dtype=float) * length
    if model == "dryden":
        return sigma**2 * (length / math.pi) * (1.0 + 3.0 * lo**2) / (1.0 + lo**2) ** 2
    if model == "von_karman":
        x2 = (VON_KARMAN_A * lo) ** 2
        return sigma**2 * (length / math.pi) * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2) ** (11.0 / 6.0)
    raise ValueError(f"unknown turbulence model {model!r}; allowed: {', '.join(MODELS)}")
