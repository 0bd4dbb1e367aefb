"""Turbulence intensities and scale lengths against altitude (MIL-F-8785C section 3.7,
MIL-HDBK-1797 appendix A, section 4.9.1).

The specifications state these in feet and knots; the published figures are kept here as
published (so that they can be checked against the documents) and converted to SI once, in
the functions below.

- Medium and high altitude (above 2000 ft): isotropic, sigma_u = sigma_v = sigma_w from the
  probability-of-exceedance curves (MIL-F-8785C figure 7, MIL-HDBK-1797 figure 266), here as
  digitised in JSBSim's FGWinds (its ``POE_Table``): light = exceedance 1e-2, moderate = 1e-3,
  severe = 1e-5 (MIL-HDBK-1797's definitions); scale L = 1750 ft (Dryden) or 2500 ft
  (von Karman) for all three components (MIL-F-8785C's convention, ``spectra.py``).
- Low altitude (below 1000 ft, h in ft above ground, 10 ft at least): axes along the mean
  wind, sigma_w = 0.1 W_20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4,
  L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 ft, with the wind at 20 ft W_20 = 15, 30,
  45 kt for light, moderate, severe. (MIL-F-8785C gives the same low-altitude lengths for
  both models.)
- 1000-2000 ft: linear in altitude between the two (MIL-HDBK-1797's interpolation).

Altitude here is height above the ground; the caller gives the ground's height (none given:
sea level).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FOOT_M = 0.3048
KNOT_M_S = 1852.0 / 3600.0

INTENSITIES = ("light", "moderate", "severe")

# MIL-F-8785C figure 7 as digitised in JSBSim's FGWinds POE_Table: sigma, ft/s, against
# altitude, ft, for exceedance 1e-2 (light), 1e-3 (moderate), 1e-5 (severe)
_POE_ALTITUDE_FT = np.array(
    [500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000, 75000, 80000], dtype=float
)
_POE_SIGMA_FT_S = {
    "light": np.array([6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0]),
    "moderate": np.array([8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0]),
    "severe": np.array([15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1]),
}
_W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
_HIGH_SCALE_FT = {"dryden": 1750.0, "von_karman": 2500.0}
_LOW_TOP_FT, _HIGH_BOTTOM_FT, _LOWEST_FT = 1000.0, 2000.0, 10.0


@dataclass(frozen=True)
class TurbulenceScales:
    """Standard deviations (m/s) and scale lengths (m) of u, v, w at one height (u along the
    mean wind, w vertical, v across; the axes do not matter when ``isotropic``)."""

    sigma_m_s: tuple[float, float, float]
    length_scale_m: tuple[float, float, float]

    @property
    def isotropic(self) -> bool:
        return len(set(self.sigma_m_s)) == 1 and len(set(self.length_scale_m)) == 1


def _high(model: str, intensity: str, height_ft: np.ndarray) -> tuple[np.ndarray, float]:
    sigma = np.interp(height_ft, _POE_ALTITUDE_FT, _POE_SIGMA_FT_S[intensity])
    return sigma, _HIGH_SCALE_FT[model]


def _low(intensity: str, height_ft: np.ndarray) -> tuple[np.ndarray, ...]:
    h = np.maximum(height_ft, _LOWEST_FT)
    factor = 0.177 + 0.000823 * h
    sigma_w = 0.1 * _W20_KT[intensity] * KNOT_M_S / FOOT_M * np.ones_like(h)
    sigma_uv = sigma_w / factor**0.4
    return sigma_uv, sigma_w, h / factor**1.2, h


def sigma_at(intensity: str, height_m: np.ndarray) -> np.ndarray:
    """(N, 3) standard deviations of u, v, w, m/s, at heights above ground (m)."""
    h_ft = np.atleast_1d(np.asarray(height_m, dtype=float)) / FOOT_M
    high, _ = _high("dryden", intensity, np.maximum(h_ft, _HIGH_BOTTOM_FT))
    uv, w, _, _ = _low(intensity, np.minimum(h_ft, _LOW_TOP_FT))
    blend = np.clip((h_ft - _LOW_TOP_FT) / (_HIGH_BOTTOM_FT - _LOW_TOP_FT), 0.0, 1.0)
    u = (1.0 - blend) * uv + blend * high
    w = (1.0 - blend) * w + blend * high
    return np.stack([u, u, w], axis=-1) * FOOT_M


def scales_at(model: str, intensity: str, height_m: float) -> TurbulenceScales:
    """The specification's sigma and L of u, v, w at one height above ground (m)."""
    h_ft = float(height_m) / FOOT_M
    sigma = tuple(float(s) for s in sigma_at(intensity, np.array([height_m]))[0])
    _, high_length = _high(model, intensity, np.array(h_ft))
    _, _, low_uv, low_w = _low(intensity, np.array(min(h_ft, _LOW_TOP_FT)))
    blend = min(max((h_ft - _LOW_TOP_FT) / (_HIGH_BOTTOM_FT - _LOW_TOP_FT), 0.0), 1.0)
    luv = (1.0 - blend) * float(low_uv) + blend * high_length
    lw = (1.0 - blend) * float(low_w) + blend * high_length
    return TurbulenceScales(
        sigma_m_s=sigma,  # type: ignore[arg-type]
        length_scale_m=(luv * FOOT_M, luv * FOOT_M, lw * FOOT_M),
    )
