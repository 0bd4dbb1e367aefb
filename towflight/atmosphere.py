"""The International Standard Atmosphere (troposphere and lower stratosphere), for the air
density the cable and body see when ``environment.atmosphere = "isa"``."""

from __future__ import annotations

import math

SEA_LEVEL_TEMPERATURE_K = 288.15
SEA_LEVEL_PRESSURE_PA = 101325.0
LAPSE_RATE_K_M = 0.0065
GAS_CONSTANT_J_KG_K = 287.05287
STANDARD_GRAVITY = 9.80665
TROPOPAUSE_M = 11000.0


EARTH_RADIUS_M = 6356766.0  # for geopotential altitude (US Standard Atmosphere 1976)


def isa_density(altitude_m: float) -> float:
    """Air density, kg/m^3, at a geometric altitude up to 20 km (1.225 at sea level, 0.9093 at
    3000 m), as JSBSim's altitude above sea level is geometric."""
    if not -500.0 <= altitude_m <= 20000.0:
        raise ValueError(f"altitude {altitude_m} m is outside the ISA range used here (-0.5-20 km)")
    geopotential = EARTH_RADIUS_M * altitude_m / (EARTH_RADIUS_M + altitude_m)
    exponent = STANDARD_GRAVITY / (GAS_CONSTANT_J_KG_K * LAPSE_RATE_K_M)
    h = min(geopotential, TROPOPAUSE_M)
    temperature = SEA_LEVEL_TEMPERATURE_K - LAPSE_RATE_K_M * h
    pressure = SEA_LEVEL_PRESSURE_PA * (temperature / SEA_LEVEL_TEMPERATURE_K) ** exponent
    if geopotential > TROPOPAUSE_M:  # isothermal above the tropopause
        pressure *= math.exp(
            -STANDARD_GRAVITY * (geopotential - TROPOPAUSE_M) / (GAS_CONSTANT_J_KG_K * temperature)
        )
    return pressure / (GAS_CONSTANT_J_KG_K * temperature)
