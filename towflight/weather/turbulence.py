"""Continuous turbulence: a frozen, three-dimensional random field with the Dryden or
von Karman spectra, carried by the mean wind (Taylor's hypothesis).

Why a 3-D field of random Fourier modes. A towed cable is hundreds of metres to kilometres
long: its nodes trail behind the aircraft, hang below it (a 500 m cable at 30-60 degrees of
depression spans 250-430 m of height) and swing sideways in a turn, so points are separated
along, across and down, by distances comparable with the scale length (533 m Dryden, 762 m
von Karman above 2000 ft). A 1-D field along the flight path would give the body the gust
the aircraft met earlier, perfectly correlated, whatever its depth: wrong once the separation
across the path reaches L. A gridded 3-D FFT field would have to span the whole flight
(10 minutes at 150 m/s is 90 km) at a spacing finer than the cable's elements: 10^9 cells.
A sum of random Fourier modes (Kraichnan 1970; Fung et al. 1992)

    u(x) = sum_n q_n s_n cos(k_n . x + psi_n),    s_n . k_n = 0,

is defined everywhere without a grid or a period, costs O(points x modes) per evaluation,
and is incompressible and isotropic by construction: with directions of k_n uniform on the
sphere and q_n^2 = 4 E(k_n) dk_n from the energy spectrum (``spectra.energy_spectrum``), the
component spectra along *any* line are the specification's longitudinal and transverse ones
and E[u_i^2] = sigma^2 (modes in triads make it hold in each realisation: ``random_modes``).
The wavenumbers are log-spaced (placed at random inside log-spaced bins, so that no two modes
share a wavenumber and the field has no period) from 0.01/L,
below which E(k) ~ k^4 holds a 1e-10 share, to 2 pi / ``shortest_wavelength_m``; the share
of the variance above that cut is ``captured_variance`` short of 1 (0.05 % Dryden, 0.5 %
von Karman for 1 m and L = 533 / 762 m).

Frozen turbulence: the field is fixed in the air mass, u'(x, t) = u(x - W t) with W the mean
wind at the reference altitude, so the aircraft at 150 m/s crosses eddies in L/150 s and the
body behind meets the same air later. Low altitude (MIL-F-8785C below 2000 ft) is not
isotropic: sigma and L differ between u (along the mean wind), v and w (vertical). There each
component c is taken from its own isotropic field of scale L_c (the component's spectrum along
the wind is then the specification's; cross-correlations between components are dropped,
which the specification's independent 1-D processes drop too). The intensity of a
specification's level varies with each point's height (``sigma_at``); the scale lengths are
those at the reference height (constant above 2000 ft).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from towflight.weather.field import as_points
from towflight.weather.spectra import energy_spectrum

#: lowest wavenumber, in units of 1/L: E(k) below holds ~1e-10 of the energy
LOWEST_KL = 1e-2


@dataclass(frozen=True)
class FourierModes:
    """One realisation of a unit-sigma isotropic field: u(x) = cos(x . k + psi) @ amplitude.

    Attributes:
        wavevector: (M, 3) k_n, rad/m.
        amplitude: (M, 3) q_n s_n, m/s per (m/s of sigma), perpendicular to k_n.
        phase: (M,) psi_n, rad.
        captured_variance: sum of q_n^2 / 6: the share of sigma^2 the modes hold.
    """

    wavevector: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    captured_variance: float

    def velocity(self, points: np.ndarray, chunk: int = 128) -> np.ndarray:
        """(N, 3) velocity of the unit-sigma field at (N, 3) points (in the air's frame).

        In blocks of ``chunk`` points, so the (chunk, M) cosines stay in cache (128 x 510
        doubles: 0.5 MB; a single 1000 x 510 block was 1.5-2x slower,
        benchmarks/weather_field.py)."""
        out = np.empty((points.shape[0], 3))
        for start in range(0, points.shape[0], chunk):
            block = points[start : start + chunk]
            out[start : start + chunk] = np.cos(block @ self.wavevector.T + self.phase) @ (
                self.amplitude
            )
        return out


def _bin_energy(model: str, edges: np.ndarray, length: float, samples: int = 17) -> np.ndarray:
    """int E(k) dk over each bin [edges[i], edges[i+1]] (sigma = 1): Simpson's rule in ln k,
    where E(k) k is smooth."""
    log_edges = np.log(edges)
    t = np.linspace(0.0, 1.0, samples)
    logk = log_edges[:-1, None] + np.diff(log_edges)[:, None] * t[None, :]
    k = np.exp(logk)
    integrand = energy_spectrum(model, k, 1.0, length) * k
    weights = np.ones(samples)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return (integrand @ weights) * np.diff(log_edges) / (3.0 * (samples - 1))


def _random_rotations(count: int, rng: np.random.Generator) -> np.ndarray:
    """(count, 3, 3) rotation matrices uniform over the rotation group (unit quaternions
    from normalised 4-D Gaussians)."""
    q = rng.standard_normal((count, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def random_modes(
    model: str,
    length_scale_m: float,
    n_modes: int,
    rng: np.random.Generator,
    shortest_wavelength_m: float = 1.0,
) -> FourierModes:
    """The modes of one realisation (unit sigma) of the model's isotropic field of scale L.

    The wavenumber range is cut into n_modes / 3 log-spaced bins; each bin's energy
    int E dk goes to a triad of modes whose velocity directions s_j are the columns of a
    random rotation R and whose wavevectors k_j = |k_j| R (cos b e_{j+1} + sin b e_{j+2}) lie
    across them (b random, |k_j| log-uniform in the bin). Each mode on its own is the
    isotropic one (k uniform on the sphere, s uniform across it), so the ensemble statistics
    are those of independent modes; the triad makes sum_j s_j s_j^T = I, so that every
    realisation, not only the average of many, has the variance sigma^2 in every direction
    (with independently drawn directions it is off by 6.7 % rms with 510 modes, 12.5 % with
    150, component by component).
    """
    bins = max(n_modes // 3, 1)
    k_max = 2.0 * np.pi / shortest_wavelength_m
    k_min = LOWEST_KL / length_scale_m
    if k_max <= k_min:
        raise ValueError("the shortest wavelength must be well below the scale length")
    edges = np.geomspace(k_min, k_max, bins + 1)
    energy = _bin_energy(model, edges, length_scale_m)
    log_edges = np.log(edges)
    magnitude = np.exp(
        log_edges[:-1, None] + np.diff(log_edges)[:, None] * rng.uniform(size=(bins, 3))
    )
    rotation = _random_rotations(bins, rng)
    b = rng.uniform(0.0, 2.0 * np.pi, bins)
    velocity_dir = np.empty((bins, 3, 3))
    wave_dir = np.empty((bins, 3, 3))
    for j in range(3):
        velocity_dir[:, j] = rotation[:, :, j]
        wave_dir[:, j] = (
            np.cos(b)[:, None] * rotation[:, :, (j + 1) % 3]
            + np.sin(b)[:, None] * rotation[:, :, (j + 2) % 3]
        )
    # each of the triad's modes holds a third of the bin's energy: q^2 = 4 E dk / 3
    amplitude = (2.0 * np.sqrt(energy / 3.0))[:, None, None] * velocity_dir
    phase = rng.uniform(0.0, 2.0 * np.pi, 3 * bins)
    return FourierModes(
        wavevector=(magnitude[:, :, None] * wave_dir).reshape(-1, 3),
        amplitude=amplitude.reshape(-1, 3),
        phase=phase,
        captured_variance=float(np.sum(energy) / 1.5),
    )


@dataclass(frozen=True)
class FrozenTurbulence:
    """Dryden or von Karman turbulence frozen in the air and carried by the mean wind.

    Attributes:
        model: "dryden" or "von_karman".
        length_scale_m: L of u, v, w, m (one isotropic field when all equal).
        axes: (3, 3) rows: the u, v, w directions in the fixed frame (u along the mean wind,
            w vertical; any orthonormal rows when isotropic).
        advection_m_s: the mean wind that carries the field, m/s.
        seed: the realisation (the same seed gives the same field).
        sigma_m_s: (3,) standard deviations of u, v, w, m/s, or None with ``sigma_of_height``.
        sigma_of_height: heights above ground (N,) -> (N, 3) sigma (a specification level).
        origin_height_m: height above ground of the fixed frame's origin, m (for
            ``sigma_of_height``: a point at depth z is at ``origin_height_m - z``).
        n_modes: Fourier modes per distinct scale length.
        shortest_wavelength_m: the finest scale represented, m.
    """

    model: str
    length_scale_m: tuple[float, float, float]
    seed: int
    sigma_m_s: tuple[float, float, float] | None = None
    sigma_of_height: Callable[[np.ndarray], np.ndarray] | None = None
    origin_height_m: float = 0.0
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))
    advection_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    n_modes: int = 510
    shortest_wavelength_m: float = 1.0

    def __post_init__(self) -> None:
        if (self.sigma_m_s is None) == (self.sigma_of_height is None):
            raise ValueError("give exactly one of sigma_m_s and sigma_of_height")
        rng = np.random.default_rng(self.seed)
        modes: dict[float, FourierModes] = {}
        for length in self.length_scale_m:  # in u, v, w order: deterministic draws
            if length not in modes:
                modes[length] = random_modes(
                    self.model, length, self.n_modes, rng, self.shortest_wavelength_m
                )
        object.__setattr__(self, "_modes", modes)

    @property
    def captured_variance(self) -> tuple[float, float, float]:
        """Share of each component's sigma^2 the modes hold (1 - the part above the cut)."""
        return tuple(self._modes[length].captured_variance for length in self.length_scale_m)

    def sigma_at(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) standard deviations of u, v, w at (N, 3) fixed-frame points."""
        if self.sigma_m_s is not None:
            return np.broadcast_to(np.asarray(self.sigma_m_s, dtype=float), points.shape)
        return self.sigma_of_height(self.origin_height_m - points[:, 2])

    def velocity(self, positions: np.ndarray, time: float | np.ndarray) -> np.ndarray:
        points, times = as_points(positions, time)
        in_air = points - times[:, None] * np.asarray(self.advection_m_s, dtype=float)
        sigma = self.sigma_at(points)
        axes = np.asarray(self.axes, dtype=float)
        unit = {length: m.velocity(in_air) for length, m in self._modes.items()}
        if len(unit) == 1 and np.all(sigma == sigma[:, :1]):
            return sigma[:, :1] * next(iter(unit.values()))
        out = np.zeros_like(points)
        for c, length in enumerate(self.length_scale_m):
            along = unit[length] @ axes[c]
            out += (sigma[:, c] * along)[:, None] * axes[c]
        return out
