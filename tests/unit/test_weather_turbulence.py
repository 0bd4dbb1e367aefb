"""Frozen turbulence against its specification: the variance, the correlation along and
across the path (the Fourier transforms of the specifications' 1-D spectra, computed here by
quadrature), the fitted longitudinal scale, the low-altitude anisotropy, Taylor's frozen
field and the seed.

Statistical tolerances are four standard errors of the estimate. The samples are points a
hundred scale lengths apart in independent realisations; the points of one realisation are
not independent of each other (a realisation has a finite set of modes, so its own
correlation function differs from the ensemble's by an amount that averaging over its points
does not remove), so the standard error comes from the spread of the estimate between
realisations, std / sqrt(realisations), not from the number of points. Where one
realisation's points are independent by construction (its variance), sqrt(2 / N) is used.
"""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from towflight.weather import FrozenTurbulence, build_wind_field, from_mapping, spectra

SIGMA = 1.6
LENGTH = {"dryden": 533.4, "von_karman": 762.0}
SEEDS, BASES, MODES = 250, 40, 150
N = SEEDS * BASES
SEPARATIONS = (0.25, 0.5, 1.0, 2.0)  # in units of L


def _expected_correlation(model: str, r: float, longitudinal: bool, length: float) -> float:
    """R(r) / sigma^2 = int_0^inf Phi(Omega) cos(Omega r) dOmega / sigma^2 (spectra from the
    specification's formulas)."""
    phi = spectra.longitudinal_spectrum if longitudinal else spectra.transverse_spectrum
    value = integrate.quad(
        lambda om: phi(model, om, 1.0, length), 0.0, np.inf, weight="cos", wvar=r
    )
    return value[0]


def _bases(length: float) -> np.ndarray:
    # points a hundred scale lengths apart: independent samples of one realisation
    i = np.arange(BASES, dtype=float)[:, None]
    return i * 100.0 * length * np.array([[1.0, 0.61, 0.37]])


def _ensemble(model: str):
    """u at the bases and at separations along x, y and z, over SEEDS realisations."""
    length = LENGTH[model]
    bases = _bases(length)
    offsets = [np.zeros(3)]
    for axis in range(3):
        for r in SEPARATIONS if axis == 0 else SEPARATIONS[1:3]:
            offsets.append(np.eye(3)[axis] * r * length)
    points = np.concatenate([bases + o for o in offsets])
    values = []
    for seed in range(SEEDS):
        field = FrozenTurbulence(model, (length,) * 3, seed, sigma_m_s=(SIGMA,) * 3, n_modes=MODES)
        values.append(field.velocity(points, 0.0).reshape(len(offsets), BASES, 3))
    return np.concatenate(values, axis=1), offsets, field


@pytest.fixture(scope="module", params=["dryden", "von_karman"])
def ensemble(request):
    return request.param, *_ensemble(request.param)


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sum(a * b) / math.sqrt(np.sum(a * a) * np.sum(b * b)))


def _between_realisations(estimate, *samples: np.ndarray) -> tuple[float, float]:
    """The estimate over all samples (shape (SEEDS * BASES,)), and its standard error from the
    spread of the per-realisation estimates."""
    pooled = estimate(*samples)
    per_seed = [estimate(*(x.reshape(-1, BASES)[s] for x in samples)) for s in range(SEEDS)]
    return pooled, float(np.std(per_seed, ddof=1)) / math.sqrt(SEEDS)


@pytest.mark.parametrize("model", ["dryden", "von_karman"])
def test_sampled_variance_is_sigma_squared(model):
    # 40 realisations at 2500 independent points each (random in a cube 2000 km wide, so
    # nearly all pairs are thousands of scale lengths apart): N = 1e5 samples
    seeds, count = 40, 2500
    points = np.random.default_rng(11).uniform(-1e6, 1e6, size=(count, 3))
    samples = np.concatenate(
        [
            FrozenTurbulence(
                model, (LENGTH[model],) * 3, s, sigma_m_s=(SIGMA,) * 3, n_modes=MODES
            ).velocity(points, 0.0)
            for s in range(seeds)
        ]
    )
    field = FrozenTurbulence(model, (LENGTH[model],) * 3, 0, sigma_m_s=(SIGMA,) * 3)
    # the share above the shortest wavelength, by quadrature of E(k): the expected shortfall
    k_max = 2 * math.pi / field.shortest_wavelength_m
    tail = (
        integrate.quad(
            lambda k: spectra.energy_spectrum(model, k, 1.0, LENGTH[model]), k_max, np.inf
        )[0]
        / 1.5
    )
    assert tail < 0.006
    assert field.captured_variance[0] == pytest.approx(1.0 - tail, abs=1e-4)
    tolerance = 4 * math.sqrt(2.0 / len(samples))
    variance = np.mean(samples**2, axis=0) / SIGMA**2
    np.testing.assert_allclose(variance, 1.0 - tail, atol=tolerance)


def test_correlation_along_and_across_the_path_is_the_specification(ensemble):
    model, values, offsets, _ = ensemble
    length = LENGTH[model]
    for index, offset in enumerate(offsets[1:], start=1):
        axis = int(np.argmax(np.abs(offset)))
        r = float(np.abs(offset).max())
        # u with separation along x: longitudinal; along y or z: transverse
        expected = _expected_correlation(model, r, axis == 0, length)
        got, error = _between_realisations(_correlation, values[0, :, 0], values[index, :, 0])
        assert got == pytest.approx(expected, abs=4 * error), (
            f"{model}: u-u correlation at {r / length:g} L along axis {axis}"
        )
        assert error < 0.02
        # and v (axis y) separated along y is longitudinal too
        if axis == 1:
            got_v, error_v = _between_realisations(
                _correlation, values[0, :, 1], values[index, :, 1]
            )
            expected_v = _expected_correlation(model, r, True, length)
            assert got_v == pytest.approx(expected_v, abs=4 * error_v)


def test_fitted_longitudinal_scale_is_the_specification(ensemble):
    model, values, offsets, _ = ensemble
    length = LENGTH[model]
    along = [(i, o[0]) for i, o in enumerate(offsets) if i and o[0] > 0]
    r = np.array([o for _, o in along])
    measured = np.array([_correlation(values[0, :, 0], values[i, :, 0]) for i, _ in along])

    def misfit(scale: float) -> float:
        model_rho = [_expected_correlation(model, float(x), True, scale) for x in r]
        return float(np.sum((measured - model_rho) ** 2))

    fit = optimize.minimize_scalar(misfit, bounds=(0.5 * length, 2 * length), method="bounded")
    # one standard error of L from that of rho at r = L: d rho / (rho |d ln rho / d ln L|)
    rho = _expected_correlation(model, length, True, length)
    at_l = next(i for i, o in enumerate(offsets) if o[0] == length)
    _, rho_error = _between_realisations(_correlation, values[0, :, 0], values[at_l, :, 0])
    h = 1e-3 * length
    slope = (
        math.log(_expected_correlation(model, length, True, length + h))
        - math.log(_expected_correlation(model, length, True, length - h))
    ) / (2 * h / length)
    standard_error = rho_error / (rho * abs(slope))
    assert fit.x / length == pytest.approx(1.0, abs=4 * standard_error)
    assert standard_error < 0.05


def test_every_realisation_has_the_variance_not_only_the_ensemble():
    # one realisation sampled at independent points: each component's variance is sigma^2
    # (the modes' triads); with independently drawn directions it is off by 12.5 % rms here
    points = np.random.default_rng(0).uniform(-1e6, 1e6, size=(20000, 3))
    tolerance = 4 * math.sqrt(2.0 / len(points))
    for seed in range(3):
        field = FrozenTurbulence(
            "dryden", (533.4,) * 3, seed, sigma_m_s=(SIGMA,) * 3, n_modes=MODES
        )
        variance = np.mean(field.velocity(points, 0.0) ** 2, axis=0) / SIGMA**2
        np.testing.assert_allclose(variance, 1.0, atol=tolerance)


def test_field_is_frozen_in_the_air_carried_by_the_mean_wind():
    wind = (12.0, -5.0, 0.0)
    field = FrozenTurbulence(
        "von_karman", (762.0,) * 3, 3, sigma_m_s=(2.0,) * 3, advection_m_s=wind
    )
    points = np.random.default_rng(4).uniform(-3000, 3000, size=(31, 3))
    for t in (0.7, 42.0):
        np.testing.assert_allclose(
            field.velocity(points + t * np.asarray(wind), t),
            field.velocity(points, 0.0),
            atol=1e-12,
        )
    # a point at rest in the ground frame sees it change
    assert np.abs(field.velocity(points, 42.0) - field.velocity(points, 0.0)).max() > 0.5


def test_the_seed_decides_the_realisation():
    points = np.random.default_rng(5).uniform(-5000, 5000, size=(200, 3))
    times = np.linspace(0.0, 60.0, 200)

    def sample(seed):
        config = from_mapping(
            {"turbulence": {"model": "dryden", "intensity": "severe", "seed": seed}}
        )
        return build_wind_field(config, origin_altitude_m=3000.0).velocity(points, times)

    np.testing.assert_array_equal(sample(7), sample(7))
    difference = np.sqrt(np.mean((sample(7) - sample(8)) ** 2))
    sigma = np.sqrt(np.mean(sample(7) ** 2))
    # independent realisations: the rms difference is sqrt(2) sigma, not a small perturbation
    assert difference > 0.9 * sigma


def test_low_altitude_components_have_their_own_intensity_and_scale():
    # 150 m above ground with a 10 m/s wind along y: u along y, w vertical (MIL-F-8785C)
    height, seeds = 150.0, 200
    h_ft = height / 0.3048
    factor = 0.177 + 0.000823 * h_ft
    sigma_w = 0.1 * 30 * 1852 / 3600  # moderate: W_20 = 30 kt
    sigma_u = sigma_w / factor**0.4
    length_u, length_w = h_ft / factor**1.2 * 0.3048, height
    environment = {
        "wind_m_s": [0.0, 10.0, 0.0],
        "turbulence": {"model": "dryden", "intensity": "moderate", "modes": MODES},
    }
    bases = np.arange(BASES)[:, None] * 100 * length_u * np.array([[1.0, 0.3, 0.0]])
    points = np.concatenate([bases, bases + [0, length_u, 0], bases + [0, length_w, 0]])
    values = []
    for seed in range(seeds):
        environment["turbulence"]["seed"] = seed
        field = build_wind_field(from_mapping(environment), origin_altitude_m=height)
        turbulence = field.components[1]
        values.append(turbulence.velocity(points, 0.0).reshape(3, BASES, 3))
    values = np.concatenate(values, axis=1)
    n = seeds * BASES
    tolerance = 4 * math.sqrt(2.0 / n)
    assert np.mean(values[0, :, 1] ** 2) / sigma_u**2 == pytest.approx(1.0, abs=tolerance)
    assert np.mean(values[0, :, 0] ** 2) / sigma_u**2 == pytest.approx(1.0, abs=tolerance)
    assert np.mean(values[0, :, 2] ** 2) / sigma_w**2 == pytest.approx(1.0, abs=tolerance)
    # along the wind: u longitudinal with L_u (exp(-1) at L_u), w transverse with L_w
    rho_u = _correlation(values[0, :, 1], values[1, :, 1])
    rho_w = _correlation(values[0, :, 2], values[2, :, 2])
    expected_u, expected_w = math.exp(-1.0), 0.5 * math.exp(-1.0)
    assert rho_u == pytest.approx(expected_u, abs=4 * (1 - expected_u**2) / math.sqrt(n))
    assert rho_w == pytest.approx(expected_w, abs=4 * (1 - expected_w**2) / math.sqrt(n))
