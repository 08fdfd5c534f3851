"""GRAM-style stochastic weather: a mean climatology plus seeded random perturbation profiles.

Model (after the Earth-GRAM perturbation model, Justus & Leslie, NASA/TM-2008-215581 §2.3 and
Leslie & Justus, NASA/TM-2011-216467, as summarised in docs/references.md §2.3). For each of the
four quantities v ∈ {east wind, north wind, density, temperature} and altitude z [m MSL]::

    x_v(z) = mean_v(z) + σ_v(z) · ( √f(z) · W_v(z) + √(1 − f(z)) · S_v(z) )

with W_v and S_v independent unit-variance, zero-mean processes, so the total σ is exactly σ_v:

* W_v, the **large-scale** part, one cosine wave per flight:
  ``W = a·√(2/E[a²])·cos(2π·Φ(z) + φ)``, amplitude a ~ U[0.48, 1.44] (E[a²] = 0.9984, hence the
  normalisation: E[W²] = E[a²]·(2/E[a²])·½ = 1), phase φ ~ U[0, 2π), and Φ(z) = ∫₀^z dz'/λ(z')
  the number of cycles for the local vertical wavelength
  ``λ(h) = min((25 + 3Q) + 0.045·h^1.5, 200) km`` (h in km above MSL). Q is the climatology's
  ``wave_q`` (default 0: 25 km at the ground, 26 km at 10 km, 41 km at 50 km, 84 km at 120 km).
* S_v, the **small-scale** part, a first-order Markov (AR(1)) process in altitude:
  ``S_0 ~ N(0, 1)``, ``S_i = ρ_i·S_{i−1} + √(1 − ρ_i²)·ε_i``, ``ρ_i = exp(−Δz_i / L_z(z_mid))``,
  which keeps unit variance at every level on any (non-uniform) grid and gives the correlation
  exp(−∫ dz/L_z) between two altitudes. L_z(h) is interpolated linearly between Earth-GRAM's
  values: 0.27 km at the surface (the site's ground elevation), 4.5 km at 10 km, 0.57 km at 20 km,
  3.2 km at 50 km, 8 km at 120 km (constant beyond the ends), unless the climatology gives its own.
* f, the large-scale share of the variance, is the climatology's ``large_scale_fraction``
  (default 0.5 at every level).

Density and temperature are multiplicative factors on the US76 values: mean factor·(1 + σ·(…)),
floored at 0.05 (never reached with realistic σ). The four quantities are drawn independently
(Earth-GRAM correlates density, temperature and wind through its physics; this model does not).
Below and above the climatology's altitudes the flight environment holds the end values.

Seeds: a dispersed Monte Carlo run ``i`` of a campaign draws its weather from
``np.random.default_rng(weather_seed)`` with
``weather_seed = SeedSequence(campaign_seed, spawn_key=(i, 1)).generate_state(1, uint64)[0] >> 1``
— the sub-stream 1 of run ``i`` (the qualification module draws the design inputs from sub-stream 0,
``spawn_key=(i, 0)``, and hands this same ``weather_seed`` to the weather model, so
:func:`environment_for_run` and :func:`environment_from_seed` with ``RunInputs.weather_seed`` give
the same atmosphere). Per run, draws are in a fixed order: launch-time fraction, 4 amplitudes,
4 phases, then 4 × n_alt standard normals; :func:`generate` gives row j exactly the profile of run
``first_index + j``.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from functools import lru_cache

import numpy as np
from numba import njit

from .climatology import Climatology, LaunchWindow
from .environment import Environment, Perturbation
from .gram import ProfileDatabase
from .wind import WindProfile

AMPLITUDE_RANGE = (0.48, 1.44)
AMPLITUDE_MEAN_SQUARE = (AMPLITUDE_RANGE[1] ** 3 - AMPLITUDE_RANGE[0] ** 3) / (
    3.0 * (AMPLITUDE_RANGE[1] - AMPLITUDE_RANGE[0])
)  # E[a²] for a ~ U[0.48, 1.44] = 0.9984
WAVELENGTH_CAP_KM = 200.0
# Earth-GRAM small-scale vertical correlation lengths (docs/references.md §2.3): altitude km ->
# L_z km. The first node is "the surface"; it is moved to the site's ground elevation.
GRAM_LENGTH_NODES_KM = ((0.0, 0.27), (10.0, 4.5), (20.0, 0.57), (50.0, 3.2), (120.0, 8.0))
FACTOR_FLOOR = 0.05
VARIABLES = ("east", "north", "density", "temperature")
_N_UNIFORM = 1 + 2 * len(VARIABLES)  # launch-time fraction, amplitudes, phases


def large_scale_wavelength_km(altitude_m: np.ndarray, q: float = 0.0) -> np.ndarray:
    """Large-scale vertical wavelength [km]: min((25 + 3Q) + 0.045·h^1.5, 200), h in km MSL."""
    h_km = np.maximum(np.asarray(altitude_m, dtype=float) * 1e-3, 0.0)
    return np.minimum(25.0 + 3.0 * q + 0.045 * h_km**1.5, WAVELENGTH_CAP_KM)


@lru_cache(maxsize=8)
def _phase_table(q: float) -> tuple[np.ndarray, np.ndarray]:
    z = np.linspace(-5_000.0, 1_000_000.0, 100_501)  # 10 m steps
    inv = 1.0 / (large_scale_wavelength_km(z, q) * 1e3)
    cyc = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(z))])
    return z, cyc - np.interp(0.0, z, cyc)


def wave_cycles(altitude_m: np.ndarray, q: float = 0.0) -> np.ndarray:
    """Φ(z) = ∫₀^z dz'/λ(z') [cycles]: phase of the large-scale wave (trapezoid on 10 m steps)."""
    z, cyc = _phase_table(float(q))
    return np.interp(np.asarray(altitude_m, dtype=float), z, cyc)


def correlation_length_m(
    altitude_m: np.ndarray, surface_m: float = 0.0, climatology: Climatology | None = None
) -> np.ndarray:
    """Small-scale vertical correlation length L_z [m] at ``altitude_m`` [m MSL].

    The climatology's own table if it has one, else Earth-GRAM's nodes (module docstring) with the
    surface node at ``surface_m`` (the site's ground elevation, kept below 10 km).
    """
    h = np.asarray(altitude_m, dtype=float)
    if climatology is not None and climatology.length_scale_m is not None:
        return np.interp(h, climatology.length_scale_altitude_m, climatology.length_scale_m)
    nodes = np.array(GRAM_LENGTH_NODES_KM) * 1e3
    nodes[0, 0] = min(max(surface_m, -5_000.0), 9_000.0)
    return np.interp(h, nodes[:, 0], nodes[:, 1])


def markov_coefficients(altitude_m: np.ndarray, length_m: np.ndarray) -> np.ndarray:
    """AR(1) coefficients ρ_i = exp(−Δz_i / L_z(z_mid)) between consecutive levels (length n−1).

    ``length_m`` is a callable-free array: L_z evaluated at the n−1 mid-points.
    """
    dz = np.diff(np.asarray(altitude_m, dtype=float))
    return np.exp(-dz / np.asarray(length_m, dtype=float))


def small_scale(normals: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """Unit-variance first-order Markov process along the last axis from standard normals.

    ``normals`` (..., n), ``rho`` (n−1,): S_0 = ε_0, S_i = ρ_i·S_{i−1} + √(1−ρ_i²)·ε_i,
    for every profile of the leading axes.
    """
    normals = np.asarray(normals, dtype=float)
    flat = np.ascontiguousarray(normals.reshape(-1, normals.shape[-1]))
    rho = np.ascontiguousarray(rho, dtype=float)
    out = np.empty_like(flat)
    _ar1(flat, rho, np.sqrt(1.0 - rho * rho), out)
    return out.reshape(normals.shape)


# Compiled: a recursion along altitude cannot be vectorised, and one run's weather (4 profiles
# of ~150–300 levels) cost ~0.6 ms as a numpy loop, 7 % of a solid-motor Monte Carlo run.
@njit(cache=True)
def _ar1(normals: np.ndarray, rho: np.ndarray, innov: np.ndarray, out: np.ndarray) -> None:
    for k in range(normals.shape[0]):
        out[k, 0] = normals[k, 0]
        for i in range(1, normals.shape[1]):
            out[k, i] = rho[i - 1] * out[k, i - 1] + innov[i - 1] * normals[k, i]


def large_scale(u_amp: np.ndarray, u_phase: np.ndarray, cycles: np.ndarray) -> np.ndarray:
    """Unit-variance large-scale waves from uniforms: shape (*u_amp.shape, n_alt).

    a = 0.48 + 0.96·u_amp, φ = 2π·u_phase, W = a·√(2/E[a²])·cos(2π·cycles + φ).
    """
    lo, hi = AMPLITUDE_RANGE
    amp = (lo + (hi - lo) * np.asarray(u_amp)) * np.sqrt(2.0 / AMPLITUDE_MEAN_SQUARE)
    phase = 2.0 * np.pi * np.asarray(u_phase)
    return amp[..., None] * np.cos(2.0 * np.pi * cycles + phase[..., None])


def default_grid(climatology: Climatology) -> np.ndarray:
    """Generation altitudes [m MSL]: the climatology's levels plus points at spacing
    clip(L_z/3, 50 m, 1000 m), so the small-scale part is resolved (ρ ≥ 0.72 per step)."""
    c = climatology
    z0, z1 = float(c.altitude_m[0]), float(c.altitude_m[-1])
    fine = np.arange(z0, z1, 50.0)
    step = np.clip(correlation_length_m(fine, c.surface_m, c) / 3.0, 50.0, 1000.0)
    # Walk the 50 m lattice, keeping a point whenever the distance since the last kept one
    # reaches the local step (vectorised via the cumulative "steps travelled").
    travelled = np.concatenate([[0.0], np.cumsum(50.0 / step[:-1])])
    keep = np.flatnonzero(np.diff(np.floor(travelled), prepend=-1.0) > 0)
    return np.union1d(np.append(fine[keep], z1), c.altitude_m)


def weather_seed_for_run(campaign_seed: int, run_index: int) -> int:
    """The 63-bit weather seed of run ``run_index``: sub-stream ``spawn_key=(run_index, 1)``."""
    ss = np.random.SeedSequence(campaign_seed, spawn_key=(run_index, 1))
    return int(ss.generate_state(1, np.uint64)[0] >> np.uint64(1))


@dataclass(frozen=True)
class WeatherBatch:
    """n generated profiles on ``altitude_m`` [m MSL]: arrays of shape (n, n_alt).

    ``local_hour`` (n,) and ``launch_time`` (n datetimes, None without a window) record the drawn
    launch time. ``large_scale``/``small_scale`` (n, 4, n_alt; order of :data:`VARIABLES`) are the
    unit processes, kept only when asked for (``components=True``).
    """

    altitude_m: np.ndarray
    east_mps: np.ndarray
    north_mps: np.ndarray
    density_factor: np.ndarray
    temperature_factor: np.ndarray
    local_hour: np.ndarray
    launch_time: tuple[datetime | None, ...]
    large_scale: np.ndarray | None = None
    small_scale: np.ndarray | None = None

    def environment(self, j: int) -> Environment:
        """Profile j as a flight :class:`Environment` (wind + density/temperature factors)."""
        wind = WindProfile(self.altitude_m, self.east_mps[j], self.north_mps[j])
        pert = Perturbation(self.altitude_m, self.density_factor[j], self.temperature_factor[j])
        return Environment(wind=wind, perturbation=pert)


def _profiles(c: Climatology, h: np.ndarray) -> dict[str, np.ndarray]:
    def on(a: np.ndarray) -> np.ndarray:
        return np.interp(h, c.altitude_m, a)

    return {
        "mean": np.stack(
            [
                on(c.east_mean_mps),
                on(c.north_mean_mps),
                on(c.density_mean_factor),
                on(c.temperature_mean_factor),
            ]
        ),
        "sigma": np.stack(
            [
                on(c.east_sigma_mps),
                on(c.north_sigma_mps),
                on(c.density_sigma_fraction),
                on(c.temperature_sigma_fraction),
            ]
        ),
        "f": on(c.large_scale_fraction),
    }


def generate_from_seeds(
    climatology: Climatology,
    weather_seeds: list[int],
    window: LaunchWindow | None = None,
    altitude_m: np.ndarray | None = None,
    components: bool = False,
) -> WeatherBatch:
    """Profiles for the given weather seeds, one row each (see the module docstring)."""
    c = climatology
    h = default_grid(c) if altitude_m is None else np.asarray(altitude_m, dtype=float)
    if h.ndim != 1 or h.size < 1 or np.any(np.diff(h) <= 0):
        raise ValueError("altitude_m must be a non-empty, strictly increasing 1-D array")
    n, nv, na = len(weather_seeds), len(VARIABLES), h.size
    uni = np.empty((n, _N_UNIFORM))
    eps = np.empty((n, nv, na))
    for j, s in enumerate(weather_seeds):
        rng = np.random.default_rng(s)
        uni[j] = rng.random(_N_UNIFORM)
        eps[j] = rng.standard_normal((nv, na))
    mid = 0.5 * (h[1:] + h[:-1])
    rho = markov_coefficients(h, correlation_length_m(mid, c.surface_m, c))
    ss = small_scale(eps, rho)
    ls = large_scale(uni[:, 1 : 1 + nv], uni[:, 1 + nv :], wave_cycles(h, c.wave_q))
    p = _profiles(c, h)
    sf, sl = np.sqrt(p["f"]), np.sqrt(1.0 - p["f"])
    unit = sf * ls + sl * ss  # (n, 4, na), unit variance
    hours, times = [], []
    for j in range(n):
        hr, when = c.draw_hour(uni[j, 0], window)
        hours.append(hr)
        times.append(when)
    hours_a = np.array(hours)
    if c.hour_factor is None:
        wf = np.ones((n, na))
    else:
        wf = np.stack([c.mean_wind_factor(hr, h) for hr in hours])
    mean, sig = p["mean"], p["sigma"]
    east = wf * mean[0] + sig[0] * unit[:, 0]
    north = wf * mean[1] + sig[1] * unit[:, 1]
    dens = np.maximum(mean[2] * (1.0 + sig[2] * unit[:, 2]), FACTOR_FLOOR)
    temp = np.maximum(mean[3] * (1.0 + sig[3] * unit[:, 3]), FACTOR_FLOOR)
    return WeatherBatch(
        altitude_m=h,
        east_mps=east,
        north_mps=north,
        density_factor=dens,
        temperature_factor=temp,
        local_hour=hours_a,
        launch_time=tuple(times),
        large_scale=ls if components else None,
        small_scale=ss if components else None,
    )


def generate(
    climatology: Climatology,
    n: int,
    seed: int,
    *,
    first_index: int = 1,
    window: LaunchWindow | None = None,
    altitude_m: np.ndarray | None = None,
    components: bool = False,
) -> WeatherBatch:
    """``n`` profiles: row j is the weather of run ``first_index + j`` of campaign ``seed``.

    Vectorised over profiles (one Python step per altitude for the Markov part); arrays (n, n_alt)
    on ``altitude_m`` (default :func:`default_grid`).
    """
    if n < 0:
        raise ValueError(f"n must be >= 0 (got {n})")
    seeds = [weather_seed_for_run(seed, first_index + j) for j in range(n)]
    return generate_from_seeds(climatology, seeds, window, altitude_m, components)


def nominal_environment(source) -> Environment:
    """The undispersed environment of a weather source: the climatology's mean profiles (mean
    winds at the middle of its daytime window), or a profile database's mean realisation."""
    if isinstance(source, Climatology):
        c = source
        h = default_grid(c)
        p = _profiles(c, h)
        h0, h1 = c.window_local_hours
        wf = c.mean_wind_factor(0.5 * (h0 + h1), h)
        wind = WindProfile(h, wf * p["mean"][0], wf * p["mean"][1])
        return Environment(wind=wind, perturbation=Perturbation(h, p["mean"][2], p["mean"][3]))
    return source.mean_environment()


@dataclass(frozen=True)
class WeatherDraw:
    """One run's weather: its environment and what was drawn (for the run's record)."""

    environment: Environment
    weather_seed: int | None
    local_hour: float | None
    launch_time: datetime | None
    realisation: int | None  # index into a profile database, None for generated weather


def draw_weather(
    source, weather_seed: int | None, window: LaunchWindow | None = None
) -> WeatherDraw:
    """The weather of one run from ``source`` (a :class:`Climatology` or a
    :class:`~sim_core.atmosphere.gram.ProfileDatabase`) and its ``weather_seed``.

    ``weather_seed=None`` is the nominal run: :func:`nominal_environment`.
    """
    if weather_seed is None:
        return WeatherDraw(nominal_environment(source), None, None, None, None)
    if isinstance(source, Climatology):
        b = generate_from_seeds(source, [weather_seed], window)
        return WeatherDraw(
            b.environment(0), weather_seed, float(b.local_hour[0]), b.launch_time[0], None
        )
    if not isinstance(source, ProfileDatabase):
        raise TypeError(
            f"weather source must be a Climatology or ProfileDatabase, got {type(source)}"
        )
    rng = np.random.default_rng(weather_seed)
    u_time, u_pick = rng.random(2)
    index, when = source.select(u_time, u_pick, window)
    return WeatherDraw(source.environment(index), weather_seed, None, when, index)


def environment_from_seed(
    source, weather_seed: int | None, window: LaunchWindow | None = None
) -> Environment:
    """Environment for a run's ``weather_seed`` (``RunInputs.weather_seed``); None: nominal."""
    return draw_weather(source, weather_seed, window).environment


def environment_for_run(
    source, campaign_seed: int, run_index: int, window: LaunchWindow | None = None
) -> Environment:
    """Environment of dispersed run ``run_index`` of campaign ``campaign_seed``.

    Seeded from ``SeedSequence(campaign_seed, spawn_key=(run_index, 1))`` (module docstring), so a
    run is reproducible alone. Every index, 0 included, gets a random draw: a campaign's nominal
    run 0 should use :func:`nominal_environment` (or ``environment_from_seed(source, None)``).
    """
    return environment_from_seed(source, weather_seed_for_run(campaign_seed, run_index), window)
