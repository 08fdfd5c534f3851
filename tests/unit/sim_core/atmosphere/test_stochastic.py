"""GRAM-style stochastic weather: statistics, correlation structure, seeding, launch window.

Tolerances follow from the Monte Carlo standard error (SE) of each estimate, with a family-wise
false-alarm probability far below 1 in 100 (Bonferroni over every altitude and variable tested):

* Mean over n profiles: SE = σ/√n. With n = 8000, the issue's 0.1 σ is 8.9 SE.
* Standard deviation: SE/σ = √((κ − 1)/(4n)), κ the kurtosis. The small-scale part is Gaussian
  (κ = 3), the large-scale cosine with random amplitude is platykurtic (κ = 1.5·E[a⁴]/E[a²]² =
  1.93), so the mixture has κ ≤ 3 and SE/σ ≤ 0.0079 at n = 8000: the issue's 5 % is ≥ 6.3 SE.
  P(|z| > 6.3) ≈ 3e-10 per test; over ~210 levels × 4 variables the family-wise chance is < 1e-6.
* Sample correlation r̂: SE = (1 − r²)/√n; tests allow 5 SE (P ≈ 6e-7 each).

n = 8000 is drawn in four batches of 2000 (rows of batch k are runs 1 + 2000k ...), which is the
same as one batch of 8000 and keeps memory small.
"""

from __future__ import annotations

import time
from datetime import datetime

import numpy as np
import pytest

from sim_core.atmosphere.climatology import LaunchWindow, climatology_from_dict, load_climatology
from sim_core.atmosphere.stochastic import (
    AMPLITUDE_MEAN_SQUARE,
    VARIABLES,
    correlation_length_m,
    default_grid,
    environment_for_run,
    environment_from_seed,
    generate,
    large_scale,
    large_scale_wavelength_km,
    nominal_environment,
    wave_cycles,
    weather_seed_for_run,
)

N_BATCH, N_BATCHES = 2000, 4
N = N_BATCH * N_BATCHES


@pytest.fixture(scope="module")
def clim():
    return load_climatology("spaceport_america_december")


@pytest.fixture(scope="module")
def moments(clim):
    """Sums of x and x² over 8000 profiles on the default grid, per variable."""
    s1 = s2 = 0.0
    for k in range(N_BATCHES):
        b = generate(clim, N_BATCH, seed=2021, first_index=1 + k * N_BATCH)
        x = np.stack([b.east_mps, b.north_mps, b.density_factor, b.temperature_factor], axis=1)
        s1 = s1 + x.sum(axis=0)
        s2 = s2 + (x * x).sum(axis=0)
    mean = s1 / N
    std = np.sqrt((s2 - N * mean * mean) / (N - 1))
    return b.altitude_m, mean, std


def _spec(clim, h):
    mean = [
        clim.east_mean_mps,
        clim.north_mean_mps,
        clim.density_mean_factor,
        clim.temperature_mean_factor,
    ]
    sig = [
        clim.east_sigma_mps,
        clim.north_sigma_mps,
        clim.density_sigma_fraction * clim.density_mean_factor,
        clim.temperature_sigma_fraction * clim.temperature_mean_factor,
    ]
    return (
        np.array([np.interp(h, clim.altitude_m, m) for m in mean]),
        np.array([np.interp(h, clim.altitude_m, s) for s in sig]),
    )


def test_sample_mean_is_within_a_tenth_sigma_of_the_climatology_at_every_altitude(clim, moments):
    h, mean, _ = moments
    spec_mean, spec_sig = _spec(clim, h)
    err = np.abs(mean - spec_mean) / spec_sig
    assert err.max() < 0.1, f"worst {err.max():.3f} σ ({VARIABLES[np.argmax(err.max(1))]})"


def test_sample_sigma_is_within_five_percent_of_the_climatology_at_every_altitude(clim, moments):
    h, _, std = moments
    _, spec_sig = _spec(clim, h)
    err = np.abs(std / spec_sig - 1.0)
    assert err.max() < 0.05, f"worst {err.max():.4f} ({VARIABLES[np.argmax(err.max(1))]})"


def test_statistics_hold_at_the_climatology_levels_themselves(clim, moments):
    h, _, _ = moments
    assert np.all(np.isin(clim.altitude_m, h))  # the grid contains every level of the file


def _expected_corr(clim, za, zb):
    z = np.linspace(za, zb, 2001)
    inv = 1.0 / correlation_length_m(z, clim.surface_m, clim)
    return float(np.exp(-np.trapezoid(inv, z)))


@pytest.fixture(scope="module")
def parts(clim):
    """4000 profiles with their unit large- and small-scale processes."""
    return generate(clim, N_BATCH * 2, seed=7, components=True)


@pytest.mark.parametrize("z0_km", [1.6, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0])
def test_small_scale_correlation_matches_the_specified_length_scale(clim, parts, z0_km):
    b = parts
    h = b.altitude_m
    ia = int(np.argmin(np.abs(h - z0_km * 1e3)))
    length = float(correlation_length_m(h[ia], clim.surface_m, clim))
    ib = int(np.argmin(np.abs(h - (h[ia] + length))))  # about one correlation length above
    s = b.small_scale  # (n, 4, n_alt), unit variance
    assert np.std(s[:, :, ia]) == pytest.approx(1.0, abs=5 * np.sqrt(2 / (4 * 4 * N_BATCH * 2)))
    xa = s[:, :, ia].ravel()  # the four variables are independent: pool them
    xb = s[:, :, ib].ravel()
    r_hat = float(np.corrcoef(xa, xb)[0, 1])
    r = _expected_corr(clim, h[ia], h[ib])
    se = (1.0 - r * r) / np.sqrt(xa.size)
    assert abs(r_hat - r) < 5.0 * se, f"r̂={r_hat:.4f}, spec {r:.4f}"
    # The implied length scale over that lag (for the report): L̂ = −Δz/ln r̂.
    l_hat = -(h[ib] - h[ia]) / np.log(r_hat)
    l_spec = -(h[ib] - h[ia]) / np.log(r)
    assert abs(l_hat / l_spec - 1.0) < 5.0 * se / (r * abs(np.log(r)))


def test_correlation_length_follows_the_earth_gram_nodes():
    h = np.array([1401.0, 10_000.0, 20_000.0, 50_000.0, 120_000.0, 200_000.0])
    assert np.allclose(
        correlation_length_m(h, surface_m=1401.0), [270, 4500, 570, 3200, 8000, 8000]
    )
    assert correlation_length_m(15_000.0, 1401.0) == pytest.approx(0.5 * (4500 + 570))


def test_large_scale_wavelength_formula_and_cap():
    assert large_scale_wavelength_km(0.0) == pytest.approx(25.0)
    assert large_scale_wavelength_km(100_000.0, q=2.0) == pytest.approx(31.0 + 45.0)
    assert large_scale_wavelength_km(400_000.0) == pytest.approx(200.0)


def test_large_scale_wave_has_unit_variance_and_the_specified_wavelength():
    rng = np.random.default_rng(3)
    n = 20_000
    h = np.array([5_000.0, 0.0, 0.0])
    lam = float(large_scale_wavelength_km(h[0])) * 1e3
    h[1] = h[0] + 0.25 * lam  # about a quarter cycle (wavelength varies slowly)
    h[2] = h[0] + 0.5 * lam
    w = large_scale(rng.random(n), rng.random(n), wave_cycles(h))
    cyc = wave_cycles(h)
    # Unit variance: E[W²] = 1 (SE of the mean square ≈ √(Var W²/n) < 0.01); mean zero.
    assert np.mean(w[:, 0] ** 2) == pytest.approx(1.0, abs=0.05)
    assert abs(np.mean(w[:, 0])) < 5.0 / np.sqrt(n)
    # Correlation between levels is cos(2π ΔΦ): ≈ 0 a quarter wave up, ≈ −1 half a wave up.
    for j in (1, 2):
        r = np.corrcoef(w[:, 0], w[:, j])[0, 1]
        assert r == pytest.approx(np.cos(2 * np.pi * (cyc[j] - cyc[0])), abs=0.03)
    amp_max = 1.44 * np.sqrt(2.0 / AMPLITUDE_MEAN_SQUARE)
    assert np.abs(w).max() <= amp_max + 1e-12
    assert abs(AMPLITUDE_MEAN_SQUARE - 0.9984) < 1e-12  # (1.44³ − 0.48³)/(3·0.96)


def test_same_seed_gives_identical_profiles(clim):
    a = generate(clim, 5, seed=11)
    b = generate(clim, 5, seed=11)
    assert np.array_equal(a.east_mps, b.east_mps)
    assert np.array_equal(a.temperature_factor, b.temperature_factor)
    ea = environment_for_run(clim, 11, 4).table()
    eb = environment_for_run(clim, 11, 4).table()
    assert np.array_equal(ea, eb)


def test_a_batch_row_is_exactly_that_runs_environment(clim):
    b = generate(clim, 3, seed=5, first_index=10)
    env = environment_for_run(clim, 5, 12)
    assert np.array_equal(env.wind.east_mps, b.east_mps[2])
    assert np.array_equal(env.perturbation.density_factor, b.density_factor[2])


def test_environment_for_run_uses_the_qualification_weather_seed(clim):
    from sim_core.qualify.sampling import sample_runs
    from sim_core.qualify.spec import DispersionSpec

    runs = sample_runs(DispersionSpec(dispersions=(), weather={}), {}, 42, 3)
    assert runs[0].weather_seed is None  # nominal run 0
    for r in runs[1:]:
        assert r.weather_seed == weather_seed_for_run(42, r.index)
        a = environment_from_seed(clim, r.weather_seed).wind.east_mps
        assert np.array_equal(a, environment_for_run(clim, 42, r.index).wind.east_mps)


def test_different_run_indices_give_independent_profiles(clim):
    b = generate(clim, N, seed=99)
    _, spec_sig = _spec(clim, b.altitude_m)
    even, odd = slice(0, None, 2), slice(1, None, 2)  # runs 1,3,5.. against runs 2,4,6..
    n_pairs = N // 2
    for x, k in (
        (b.east_mps, 0),
        (b.north_mps, 1),
        (b.density_factor, 2),
        (b.temperature_factor, 3),
    ):
        for ia in np.linspace(0, b.altitude_m.size - 1, 6).astype(int):
            r = np.corrcoef(x[even, ia], x[odd, ia])[0, 1]
            assert abs(r) < 5.0 / np.sqrt(n_pairs), (VARIABLES[k], b.altitude_m[ia], r)
    # Whole standardised profiles of neighbouring runs are uncorrelated too.
    z = (b.east_mps - b.east_mps.mean(0)) / spec_sig[0]
    r_prof = np.mean(np.sum(z[even] * z[odd], axis=1) / b.altitude_m.size)
    assert abs(r_prof) < 0.05


def test_other_campaign_seed_gives_other_weather(clim):
    a = environment_for_run(clim, 1, 3).wind.east_mps
    b = environment_for_run(clim, 2, 3).wind.east_mps
    assert not np.allclose(a, b)


def test_launch_hour_is_uniform_in_the_window(clim):
    w = LaunchWindow(datetime(2021, 12, 1, 8), datetime(2021, 12, 1, 16))
    b = generate(clim, 4000, seed=4, window=w)
    assert b.local_hour.min() >= 8.0 and b.local_hour.max() <= 16.0
    # Uniform on [8, 16]: mean 12 h, SE = 8/√12/√4000 = 0.037 h.
    assert b.local_hour.mean() == pytest.approx(12.0, abs=5 * 0.037)
    assert all(w.start <= t <= w.end for t in b.launch_time)
    # Without a window the hour comes from the file's daytime window (08:00-16:00 local).
    plain = generate(clim, 200, seed=4)
    assert plain.launch_time[0] is None
    assert plain.local_hour.min() >= 8.0 and plain.local_hour.max() <= 16.0


def test_hour_dependent_mean_factor_moves_the_mean_wind(clim):
    import json

    from sim_core.atmosphere.climatology import SITES_DIR

    d = json.loads((SITES_DIR / "spaceport_america_december.json").read_text())
    d["hour_wind_factor"] = {"hour": [8, 16], "factor": [2.0, 2.0]}
    c2 = climatology_from_dict(d)
    b = generate(c2, 4000, seed=8, altitude_m=np.array([12_000.0]))
    # Mean doubles (2·31 m/s); σ unchanged: SE of the mean = 14/√4000 = 0.22 m/s.
    assert b.east_mps.mean() == pytest.approx(62.0, abs=5 * 0.22)


def test_nominal_environment_is_the_mean_climatology(clim):
    env = nominal_environment(clim)
    h = default_grid(clim)
    assert np.allclose(env.wind.east_mps, np.interp(h, clim.altitude_m, clim.east_mean_mps))
    assert np.allclose(env.perturbation.density_factor, 1.0)
    assert environment_from_seed(clim, None).wind.east_mps.tolist() == env.wind.east_mps.tolist()


def test_generated_environment_feeds_the_flight_table(clim):
    env = environment_for_run(clim, 3, 1)
    tab = env.table()
    from sim_core.atmosphere.environment import WE_COL, altitude_grid

    hg = altitude_grid()
    assert np.allclose(tab[:, WE_COL], np.interp(hg, env.wind.altitude_m, env.wind.east_mps))


def test_two_thousand_profiles_generate_in_well_under_a_second(clim):
    # Not a wall-time assertion (docs/architecture.md §7): this prints the figure for the report and
    # checks only that generation is vectorised (shape), the benchmark lives in the report.
    t0 = time.perf_counter()
    b = generate(clim, 2000, seed=1)
    dt = time.perf_counter() - t0
    print(f"2000 profiles x {b.altitude_m.size} altitudes: {dt * 1e3:.0f} ms")
    assert b.east_mps.shape == (2000, b.altitude_m.size)


def test_small_scale_is_the_ar1_recursion_written_out():
    """The compiled recursion against the defining formula, evaluated here step by step."""
    from sim_core.atmosphere.stochastic import small_scale

    rng = np.random.default_rng(7)
    eps = rng.standard_normal((3, 4, 60))
    rho = np.exp(-rng.random(59))
    expected = np.empty_like(eps)
    expected[..., 0] = eps[..., 0]
    for i in range(1, 60):
        s = rho[i - 1] * expected[..., i - 1]
        expected[..., i] = s + np.sqrt(1.0 - rho[i - 1] ** 2) * eps[..., i]
    assert np.allclose(small_scale(eps, rho), expected, rtol=1e-14, atol=1e-14)
    assert small_scale(eps[0, 0], rho).shape == (60,)  # a single profile keeps its shape
