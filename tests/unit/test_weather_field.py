"""The deterministic parts of the wind field: steady wind, profile, 1 - cosine gusts, the
configuration layer and its refusals."""

import numpy as np
import pytest

from towflight.weather import (
    CompositeWind,
    FrozenTurbulence,
    GustConfig,
    SpatialGust,
    SteadyWind,
    TimedGust,
    TurbulenceConfig,
    WeatherConfig,
    WeatherConfigError,
    WindProfile,
    build_wind_field,
    from_mapping,
    milspec,
)


def test_steady_wind_is_the_same_everywhere_and_always():
    wind = SteadyWind((3.0, -1.0, 0.5))
    points = np.random.default_rng(1).normal(size=(7, 3)) * 1e3
    out = wind.velocity(points, np.arange(7.0))
    assert out.shape == (7, 3)
    np.testing.assert_array_equal(out, np.tile([3.0, -1.0, 0.5], (7, 1)))


def test_profile_interpolates_linearly_at_each_point_altitude_and_holds_beyond():
    profile = WindProfile(
        altitude_m=(1000.0, 2000.0, 4000.0),
        wind_m_s=((2.0, 0.0, 0.0), (6.0, 4.0, 0.0), (10.0, -4.0, 1.0)),
        origin_altitude_m=3000.0,
    )
    # depth z below an origin at 3000 m: altitude 3000 - z
    z = np.array([1000.0, 0.0, -500.0, 2500.0, -2000.0])  # 2000, 3000, 3500, 500, 5000 m
    points = np.column_stack([np.zeros(5), np.zeros(5), z])
    out = profile.velocity(points, 0.0)
    expected = np.array(
        [[6.0, 4.0, 0.0], [8.0, 0.0, 0.5], [9.0, -2.0, 0.75], [2.0, 0.0, 0.0], [10.0, -4.0, 1.0]]
    )
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="increase strictly"):
        WindProfile((0.0, 0.0), ((0, 0, 0), (1, 0, 0)), 0.0)


def test_spatial_gust_has_the_specification_shape_and_peak():
    # v(x) = V_m / 2 (1 - cos(pi x / d_m)) for 0 <= x <= 2 d_m (MIL-F-8785C), d_m = length / 2
    v_m, d_m, start = 7.0, 60.0, 250.0
    gust = SpatialGust(v_m, (0.0, 0.0, -1.0), 2 * d_m, start)
    x = np.linspace(start - 50.0, start + 2 * d_m + 50.0, 4001)
    points = np.column_stack([x, np.full_like(x, 30.0), np.full_like(x, -80.0)])
    out = gust.velocity(points, 12.0)  # no drift: time does not matter
    into = x - start
    expected = np.where(
        (into >= 0) & (into <= 2 * d_m), v_m / 2 * (1 - np.cos(np.pi * into / d_m)), 0
    )
    np.testing.assert_allclose(out[:, 2], -expected, atol=1e-12)
    np.testing.assert_array_equal(out[:, :2], 0.0)
    assert -out[:, 2].min() == pytest.approx(v_m, rel=1e-6)
    assert x[np.argmin(out[:, 2])] == pytest.approx(start + d_m, abs=0.1)


def test_spatial_gust_is_met_by_each_point_in_turn_and_drifts_with_the_air():
    # an aircraft at 150 m/s and a body 500 m behind it meet the peak 500/150 s apart
    speed, gust = 150.0, SpatialGust(5.0, (0.0, 1.0, 0.0), 100.0, 1000.0)
    t = np.linspace(0.0, 20.0, 20001)
    aircraft = gust.velocity(np.column_stack([speed * t, 0 * t, 0 * t]), t)[:, 1]
    body = gust.velocity(np.column_stack([speed * t - 500.0, 0 * t, 400 + 0 * t]), t)[:, 1]
    assert t[np.argmax(aircraft)] == pytest.approx(1050.0 / speed, abs=1e-3)
    assert t[np.argmax(body)] - t[np.argmax(aircraft)] == pytest.approx(500.0 / speed, abs=2e-3)
    # carried by a 10 m/s head wind (-x) the front comes to the aircraft: met sooner
    drifting = SpatialGust(5.0, (0.0, 1.0, 0.0), 100.0, 1000.0, drift_m_s=(-10.0, 0.0, 0.0))
    met = drifting.velocity(np.column_stack([speed * t, 0 * t, 0 * t]), t)[:, 1]
    assert t[np.argmax(met)] == pytest.approx(1050.0 / (speed + 10.0), abs=1e-3)


def test_timed_gust_blows_everywhere_at_once():
    gust = TimedGust(4.0, (1.0, 0.0, 0.0), start_s=2.0, duration_s=3.0)
    points = np.array([[0.0, 0.0, 0.0], [-800.0, 20.0, 500.0]])
    np.testing.assert_allclose(gust.velocity(points, 3.5)[:, 0], [4.0, 4.0])
    np.testing.assert_allclose(gust.velocity(points, 2.75)[:, 0], [2.0, 2.0])
    np.testing.assert_array_equal(gust.velocity(points, 1.9), 0.0)
    np.testing.assert_array_equal(gust.velocity(points, 5.1), 0.0)


def test_specification_intensity_is_continuous_across_its_altitude_bands():
    for level in milspec.INTENSITIES:
        for band_ft in (1000.0, 2000.0):
            h = band_ft * milspec.FOOT_M + np.array([-1e-6, 1e-6])
            sigma = milspec.sigma_at(level, h)
            np.testing.assert_allclose(sigma[0], sigma[1], rtol=1e-6)
            lengths = [milspec.scales_at("dryden", level, float(v)).length_scale_m for v in h]
            np.testing.assert_allclose(lengths[0], lengths[1], rtol=1e-6)
    # the table's figures where it has rows; low altitude's formulas at 500 ft
    assert milspec.sigma_at("moderate", 15000 * 0.3048)[0, 0] == pytest.approx(8.0 * 0.3048)
    low = milspec.scales_at("von_karman", "severe", 500 * 0.3048)
    factor = 0.177 + 0.000823 * 500
    assert low.sigma_m_s[2] == pytest.approx(0.1 * 45 * 1852 / 3600)
    assert low.sigma_m_s[0] == pytest.approx(0.1 * 45 * 1852 / 3600 / factor**0.4)
    assert low.length_scale_m[0] == pytest.approx(500 / factor**1.2 * 0.3048)
    assert low.length_scale_m[2] == pytest.approx(500 * 0.3048)
    assert not low.isotropic
    high = milspec.scales_at("von_karman", "severe", 3000.0)
    assert high.isotropic and high.length_scale_m[0] == pytest.approx(2500 * 0.3048)


ENVIRONMENT = {
    "wind_profile": {"altitude_m": [0.0, 6000.0], "wind_m_s": [[0, 0, 0], [12, -6, 0]]},
    "gust": [
        {"amplitude_m_s": 5.0, "direction": [0, 0, -2], "start_m": 800.0, "length_m": 120.0},
        {"amplitude_m_s": 2.0, "direction": [0, 1, 0], "start_s": 30.0, "duration_s": 4.0},
    ],
    "turbulence": {"model": "von_karman", "intensity": "moderate", "seed": 7},
}


def test_configuration_builds_the_sum_of_its_parts():
    config = from_mapping(ENVIRONMENT)
    field = build_wind_field(config, origin_altitude_m=3000.0)
    assert isinstance(field, CompositeWind)
    profile, gust, timed, turbulence = field.components
    assert isinstance(turbulence, FrozenTurbulence) and turbulence.seed == 7
    # gusts and turbulence drift with the mean wind at the origin's altitude (6, -3, 0)
    assert gust.drift_m_s == pytest.approx((6.0, -3.0, 0.0))
    assert turbulence.advection_m_s == pytest.approx((6.0, -3.0, 0.0))
    assert gust.direction == pytest.approx((0.0, 0.0, -1.0))
    points = np.array([[0.0, 0.0, 0.0], [-300.0, 0.0, 200.0]])
    total = sum(c.velocity(points, 31.0) for c in field.components)
    np.testing.assert_allclose(field.velocity(points, 31.0), total)
    # the frozen turbulence's axes follow the mean wind: u along (2, -1, 0) / sqrt 5
    np.testing.assert_allclose(turbulence.axes[0], np.array([2.0, -1.0, 0.0]) / 5**0.5)


@pytest.mark.parametrize(
    "change, key",
    [
        ({"turbulence": {"model": "kolmogorov"}}, "environment.turbulence.model"),
        (
            {"turbulence": {"model": "dryden", "intensity": "strong"}},
            "environment.turbulence.intensity",
        ),
        ({"turbulence": {"model": "dryden"}}, "environment.turbulence"),
        ({"turbulence": {"model": "dryden", "sigma_m_s": -1}}, "environment.turbulence.sigma_m_s"),
        (
            {"turbulence": {"model": "dryden", "intensity": "light", "seed": 1.5}},
            "environment.turbulence.seed",
        ),
        (
            {"turbulence": {"model": "dryden", "intensity": "light", "sead": 1}},
            "environment.turbulence.sead",
        ),
        ({"gust": [{"amplitude_m_s": 1.0, "start_m": 3.0}]}, "environment.gust[0]"),
        (
            {"gust": [{"amplitude_m_s": 1.0, "start_m": 3.0, "length_m": 5, "start_s": 1}]},
            "environment.gust[0]",
        ),
        ({"gust": [{"start_m": 3.0, "length_m": 5.0}]}, "environment.gust[0].amplitude_m_s"),
        (
            {"gust": [{"amplitude_m_s": 1, "start_s": 0, "duration_s": 1, "direction": [0, 0, 0]}]},
            "environment.gust[0].direction",
        ),
        (
            {"wind_profile": {"altitude_m": [0, 0], "wind_m_s": [[0, 0, 0], [1, 0, 0]]}},
            "environment.wind_profile.altitude_m",
        ),
        (
            {"wind_profile": {"altitude_m": [0], "wind_m_s": [[0, 0]]}},
            "environment.wind_profile.wind_m_s",
        ),
        (
            {"wind_m_s": [1, 0, 0], "wind_profile": {"altitude_m": [0], "wind_m_s": [[1, 0, 0]]}},
            "environment.wind_m_s",
        ),
    ],
)
def test_bad_settings_are_refused_naming_the_key(change, key):
    with pytest.raises(WeatherConfigError) as caught:
        from_mapping(change)
    assert caught.value.key == key
    assert str(caught.value).startswith(key + ":")


def test_dataclasses_validate_when_built_directly():
    with pytest.raises(WeatherConfigError, match=r"environment.gust\[2\].duration_s"):
        GustConfig(amplitude_m_s=1.0, start_s=0.0, duration_s=-1.0, index=2)
    gust = GustConfig(amplitude_m_s=1.0, direction=(3.0, 0.0, 4.0), start_m=0.0, length_m=9.0)
    assert gust.direction == pytest.approx((0.6, 0.0, 0.8))
    with pytest.raises(WeatherConfigError, match="environment.turbulence.sigma_m_s"):
        TurbulenceConfig(model="dryden", sigma_m_s=(1.0, 0.0, 1.0))
    config = WeatherConfig(
        turbulence=TurbulenceConfig(
            model="dryden", sigma_m_s=1.0, length_scale_m=50.0, shortest_wavelength_m=80.0
        )  # fmt: skip
    )
    with pytest.raises(WeatherConfigError, match="shortest_wavelength_m"):
        build_wind_field(config, 1000.0)


def test_no_weather_is_the_steady_wind():
    field = build_wind_field(from_mapping({"wind_m_s": [4.0, 1.0, 0.0]}), 1000.0)
    assert isinstance(field, SteadyWind)
    np.testing.assert_array_equal(field.velocity(np.zeros((2, 3)), 0.0), [[4, 1, 0], [4, 1, 0]])
