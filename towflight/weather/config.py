"""The weather's configuration: validated dataclasses in the model's words, and the pure
function that builds the wind field from them.

``from_mapping`` reads the ``[environment]`` table of a scenario (docs/weather.md lists the
keys); every refusal is a ``WeatherConfigError`` naming the key (``environment.…``) and what
is allowed, for the scenario layer to report (exit 2). Nothing here reads files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from towflight.weather import milspec
from towflight.weather.field import CompositeWind, SteadyWind, WindField
from towflight.weather.gust import SpatialGust, TimedGust
from towflight.weather.profile import WindProfile
from towflight.weather.spectra import MODELS
from towflight.weather.turbulence import FrozenTurbulence

Vector = tuple[float, float, float]


class WeatherConfigError(ValueError):
    """A weather setting that cannot be used; ``key`` is its scenario key."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key}: {message}")
        self.key = key


def _finite(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise WeatherConfigError(key, f"must be a finite number, got {value!r}")
    return float(value)


def _positive(key: str, value: Any) -> float:
    number = _finite(key, value)
    if number <= 0.0:
        raise WeatherConfigError(key, f"must be positive, got {value!r}")
    return number


def _vector(key: str, value: Any) -> Vector:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise WeatherConfigError(key, f"must be a 3-vector [x, y, z], got {value!r}")
    return tuple(_finite(key, v) for v in value)  # type: ignore[return-value]


def _unit(key: str, value: Any) -> Vector:
    vector = np.asarray(_vector(key, value))
    norm = float(np.linalg.norm(vector))
    if norm == 0.0:
        raise WeatherConfigError(key, "must be a non-zero direction")
    return tuple(float(v) for v in vector / norm)  # type: ignore[return-value]


def _triple(key: str, value: Any) -> Vector:
    """A positive number for all of u, v, w, or three of them."""
    if isinstance(value, list | tuple):
        if len(value) != 3:
            raise WeatherConfigError(key, f"must be a number or [u, v, w], got {value!r}")
        return tuple(_positive(key, v) for v in value)  # type: ignore[return-value]
    number = _positive(key, value)
    return (number, number, number)


@dataclass(frozen=True)
class ProfileConfig:
    """The wind against altitude above sea level: ``wind_m_s[i]`` at ``altitude_m[i]``."""

    altitude_m: tuple[float, ...]
    wind_m_s: tuple[Vector, ...]

    def __post_init__(self) -> None:
        key = "environment.wind_profile"
        if len(self.altitude_m) < 1 or len(self.altitude_m) != len(self.wind_m_s):
            raise WeatherConfigError(
                key, "altitude_m and wind_m_s need the same number (at least one) of rows"
            )
        if any(b <= a for a, b in zip(self.altitude_m, self.altitude_m[1:], strict=False)):
            raise WeatherConfigError(f"{key}.altitude_m", "must increase strictly")


@dataclass(frozen=True)
class GustConfig:
    """A 1 - cosine gust (``gust.py``): in space (``start_m``, ``length_m``, frozen in the air
    and met by each point in turn) or in time (``start_s``, ``duration_s``, everywhere)."""

    amplitude_m_s: float
    direction: Vector = (0.0, 0.0, -1.0)
    start_m: float | None = None
    length_m: float | None = None
    front_normal: Vector = (1.0, 0.0, 0.0)
    start_s: float | None = None
    duration_s: float | None = None
    index: int = 0

    def __post_init__(self) -> None:
        key = f"environment.gust[{self.index}]"
        _finite(f"{key}.amplitude_m_s", self.amplitude_m_s)
        object.__setattr__(self, "direction", _unit(f"{key}.direction", self.direction))
        object.__setattr__(self, "front_normal", _unit(f"{key}.front_normal", self.front_normal))
        if self.length_m is not None:
            _positive(f"{key}.length_m", self.length_m)
        if self.duration_s is not None:
            _positive(f"{key}.duration_s", self.duration_s)
        spatial = self.start_m is not None or self.length_m is not None
        timed = self.start_s is not None or self.duration_s is not None
        if spatial == timed:
            raise WeatherConfigError(
                key,
                "give either start_m and length_m (a gust in space) or start_s and "
                "duration_s (a gust in time)",
            )
        if spatial and (self.start_m is None or self.length_m is None):
            raise WeatherConfigError(key, "a gust in space needs both start_m and length_m")
        if timed and (self.start_s is None or self.duration_s is None):
            raise WeatherConfigError(key, "a gust in time needs both start_s and duration_s")


@dataclass(frozen=True)
class TurbulenceConfig:
    """Continuous turbulence: a specification level (``intensity``) or explicit sigma."""

    model: str = "none"
    intensity: str | None = None
    sigma_m_s: Vector | None = None
    length_scale_m: Vector | None = None
    seed: int = 0
    modes: int = 510
    shortest_wavelength_m: float = 1.0

    def __post_init__(self) -> None:
        key = "environment.turbulence"
        if self.model not in ("none", *MODELS):
            raise WeatherConfigError(
                f"{key}.model", f"{self.model!r} is not one of none, {', '.join(MODELS)}"
            )
        if self.model == "none":
            return
        if self.intensity is not None and self.intensity not in milspec.INTENSITIES:
            raise WeatherConfigError(
                f"{key}.intensity",
                f"{self.intensity!r} is not one of {', '.join(milspec.INTENSITIES)}",
            )
        if (self.intensity is None) == (self.sigma_m_s is None):
            raise WeatherConfigError(
                key, "give either intensity (light, moderate, severe) or sigma_m_s"
            )
        if self.sigma_m_s is not None:
            object.__setattr__(self, "sigma_m_s", _triple(f"{key}.sigma_m_s", self.sigma_m_s))
        if self.length_scale_m is not None:
            object.__setattr__(
                self, "length_scale_m", _triple(f"{key}.length_scale_m", self.length_scale_m)
            )
        _positive(f"{key}.shortest_wavelength_m", self.shortest_wavelength_m)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise WeatherConfigError(
                f"{key}.seed", f"must be a whole number >= 0, not {self.seed!r}"
            )
        if isinstance(self.modes, bool) or not isinstance(self.modes, int) or self.modes < 3:
            raise WeatherConfigError(
                f"{key}.modes", f"must be a whole number >= 3, not {self.modes!r}"
            )


@dataclass(frozen=True)
class WeatherConfig:
    """The wind of a run: steady (or a profile, which replaces it), gusts, turbulence."""

    wind_m_s: Vector = (0.0, 0.0, 0.0)
    profile: ProfileConfig | None = None
    gusts: tuple[GustConfig, ...] = ()
    turbulence: TurbulenceConfig = TurbulenceConfig()

    def __post_init__(self) -> None:
        if self.profile is not None and any(self.wind_m_s):
            raise WeatherConfigError(
                "environment.wind_m_s",
                "give either a uniform wind_m_s or a wind_profile, not both",
            )


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key.rsplit(".", 1)[-1], {})
    if not isinstance(value, Mapping):
        raise WeatherConfigError(key, f"must be a table, got {value!r}")
    return value


def _unknown(table: Mapping[str, Any], allowed: tuple[str, ...], key: str) -> None:
    for name in table:
        if name not in allowed:
            raise WeatherConfigError(f"{key}.{name}", f"unknown key; allowed: {', '.join(allowed)}")


def from_mapping(environment: Mapping[str, Any]) -> WeatherConfig:
    """The weather of an ``[environment]`` table (other keys of the table are ignored)."""
    wind = _vector("environment.wind_m_s", environment.get("wind_m_s", [0.0, 0.0, 0.0]))
    profile = None
    if "wind_profile" in environment:
        table = _table(environment, "environment.wind_profile")
        _unknown(table, ("altitude_m", "wind_m_s"), "environment.wind_profile")
        altitudes = table.get("altitude_m", [])
        winds = table.get("wind_m_s", [])
        if not isinstance(altitudes, list | tuple) or not isinstance(winds, list | tuple):
            raise WeatherConfigError(
                "environment.wind_profile", "altitude_m and wind_m_s are lists"
            )
        profile = ProfileConfig(
            altitude_m=tuple(_finite("environment.wind_profile.altitude_m", a) for a in altitudes),
            wind_m_s=tuple(_vector("environment.wind_profile.wind_m_s", w) for w in winds),
        )
    gusts = []
    entries = environment.get("gust", [])
    if not isinstance(entries, list | tuple):
        raise WeatherConfigError(
            "environment.gust", "must be an array of tables [[environment.gust]]"
        )
    gust_keys = (
        "amplitude_m_s",
        "direction",
        "start_m",
        "length_m",
        "front_normal",
        "start_s",
        "duration_s",
    )
    for i, entry in enumerate(entries):
        key = f"environment.gust[{i}]"
        if not isinstance(entry, Mapping):
            raise WeatherConfigError(key, "must be a table")
        _unknown(entry, gust_keys, key)
        if "amplitude_m_s" not in entry:
            raise WeatherConfigError(f"{key}.amplitude_m_s", "is required (the peak, m/s)")

        def optional(name: str, check=_finite, e=entry, k=key) -> float | None:
            return None if name not in e else check(f"{k}.{name}", e[name])

        gusts.append(
            GustConfig(
                amplitude_m_s=_finite(f"{key}.amplitude_m_s", entry["amplitude_m_s"]),
                direction=_unit(f"{key}.direction", entry.get("direction", [0.0, 0.0, -1.0])),
                start_m=optional("start_m"),
                length_m=optional("length_m", _positive),
                front_normal=_unit(f"{key}.front_normal", entry.get("front_normal", [1, 0, 0])),
                start_s=optional("start_s"),
                duration_s=optional("duration_s", _positive),
                index=i,
            )
        )
    turbulence = TurbulenceConfig()
    if "turbulence" in environment:
        key = "environment.turbulence"
        table = _table(environment, key)
        allowed = (
            "model",
            "intensity",
            "sigma_m_s",
            "length_scale_m",
            "seed",
            "modes",
            "shortest_wavelength_m",
        )
        _unknown(table, allowed, key)
        sigma = table.get("sigma_m_s")
        length = table.get("length_scale_m")
        turbulence = TurbulenceConfig(
            model=str(table.get("model", "none")),
            intensity=None if "intensity" not in table else str(table["intensity"]),
            sigma_m_s=None if sigma is None else _triple(f"{key}.sigma_m_s", sigma),
            length_scale_m=None if length is None else _triple(f"{key}.length_scale_m", length),
            seed=table.get("seed", 0),
            modes=table.get("modes", 510),
            shortest_wavelength_m=_positive(
                f"{key}.shortest_wavelength_m", table.get("shortest_wavelength_m", 1.0)
            ),
        )
    return WeatherConfig(wind_m_s=wind, profile=profile, gusts=tuple(gusts), turbulence=turbulence)


def _mean_wind(config: WeatherConfig, origin_altitude_m: float) -> WindField:
    if config.profile is None:
        return SteadyWind(config.wind_m_s)
    return WindProfile(config.profile.altitude_m, config.profile.wind_m_s, origin_altitude_m)


def _turbulence_axes(mean_wind: np.ndarray) -> np.ndarray:
    """Rows u, v, w: u along the horizontal mean wind (x when calm), w down, v = w x u."""
    horizontal = np.array([mean_wind[0], mean_wind[1], 0.0])
    norm = float(np.linalg.norm(horizontal))
    u = horizontal / norm if norm > 0.0 else np.array([1.0, 0.0, 0.0])
    w = np.array([0.0, 0.0, 1.0])
    return np.stack([u, np.cross(w, u), w])


def build_wind_field(
    config: WeatherConfig, origin_altitude_m: float, ground_altitude_m: float = 0.0
) -> WindField:
    """The wind field of ``config`` for a fixed frame whose origin is at ``origin_altitude_m``
    above sea level, over ground at ``ground_altitude_m`` (the specification's intensities
    and scale lengths depend on the height above the ground).

    Gusts and turbulence drift with the mean wind at the origin's altitude (the reference,
    where the aircraft flies)."""
    mean = _mean_wind(config, origin_altitude_m)
    drift = tuple(float(v) for v in mean.velocity(np.zeros((1, 3)), 0.0)[0])
    components: list[WindField] = [mean]
    for gust in config.gusts:
        if gust.start_m is not None:
            components.append(
                SpatialGust(
                    gust.amplitude_m_s,
                    gust.direction,
                    gust.length_m,
                    gust.start_m,
                    gust.front_normal,
                    drift,
                )  # fmt: skip
            )
        else:
            components.append(
                TimedGust(gust.amplitude_m_s, gust.direction, gust.start_s, gust.duration_s)
            )
    t = config.turbulence
    if t.model != "none":
        height = origin_altitude_m - ground_altitude_m
        if t.intensity is not None:
            spec = milspec.scales_at(t.model, t.intensity, height)
            lengths = t.length_scale_m or spec.length_scale_m
            intensity = t.intensity

            def sigma_of_height(h: np.ndarray, level: str = intensity) -> np.ndarray:
                return milspec.sigma_at(level, h)

            sigma_kwargs: dict[str, Any] = {"sigma_of_height": sigma_of_height}
        else:
            lengths = t.length_scale_m or milspec.scales_at(t.model, "light", 1e4).length_scale_m
            sigma_kwargs = {"sigma_m_s": t.sigma_m_s}
        if t.shortest_wavelength_m >= min(lengths):
            raise WeatherConfigError(
                "environment.turbulence.shortest_wavelength_m",
                f"{t.shortest_wavelength_m:g} m must be below the scale lengths "
                f"({min(lengths):g} m here)",
            )
        components.append(
            FrozenTurbulence(
                model=t.model,
                length_scale_m=tuple(lengths),
                seed=t.seed,
                origin_height_m=height,
                axes=_turbulence_axes(np.asarray(drift)),
                advection_m_s=drift,
                n_modes=t.modes,
                shortest_wavelength_m=t.shortest_wavelength_m,
                **sigma_kwargs,
            )
        )
    return components[0] if len(components) == 1 else CompositeWind(tuple(components))
