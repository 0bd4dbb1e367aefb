"""The wind the aircraft, the cable and the body fly through (issue 15, section 2).

A physics layer: it knows positions, times and velocities in the fixed frame, and nothing of
files, the loop or JSBSim. ``WindField.velocity(positions, time)`` is the one interface;
``build_wind_field(from_mapping(environment), origin_altitude_m)`` makes one from a scenario's
``[environment]`` table (docs/weather.md).
"""

from towflight.weather.config import (
    GustConfig,
    ProfileConfig,
    TurbulenceConfig,
    WeatherConfig,
    WeatherConfigError,
    build_wind_field,
    from_mapping,
)
from towflight.weather.field import CompositeWind, SteadyWind, WindField
from towflight.weather.gust import SpatialGust, TimedGust
from towflight.weather.profile import WindProfile
from towflight.weather.turbulence import FrozenTurbulence

__all__ = [
    "CompositeWind",
    "FrozenTurbulence",
    "GustConfig",
    "ProfileConfig",
    "SpatialGust",
    "SteadyWind",
    "TimedGust",
    "TurbulenceConfig",
    "WeatherConfig",
    "WeatherConfigError",
    "WindField",
    "WindProfile",
    "build_wind_field",
    "from_mapping",
]
