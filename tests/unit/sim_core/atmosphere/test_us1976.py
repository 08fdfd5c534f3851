"""U.S. Standard Atmosphere 1976: checks against independent references.

References (none of them is this module's own output):
* the published tables of the standard (NOAA-S/T 76-1562): Table I (T, p, ρ, M by altitude),
  Table VIII (species number densities) and Table 8 of Part 1 (M/M0 from 80 to 86 km),
  plus the sea-level / tropopause figures of docs/references.md §2.1;
* the ``ussa1976`` package (an independent implementation, test-only dependency).

Known differences of ``ussa1976`` from the standard, measured here and allowed for explicitly:
* It takes M0 = 28.96442528 kg/kmol (summed from the sea-level composition) where the standard
  defines 28.9644: pressure and density drift apart by up to 1.1e-5 at 86 km and the speed of
  sound by 4.4e-7.
* It reports the molecular-scale temperature T_M between 80 and 86 km, not the kinetic
  temperature T = T_M·(M/M0) (Table 8).
* Its atomic oxygen is 6.7 % above Table VIII from 95 km up (its value at 100 km is 4.607e17 m⁻³
  against the table's 4.298e17), so above ~100 km its pressure and density are up to 6–7 %
  above the standard's Table I. We therefore check T and the other species against
  ``ussa1976`` tightly, and p, ρ, O and M against the published tables.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from sim_core.atmosphere import Atmosphere, tabulate_us1976, us1976

ussa1976 = pytest.importorskip("ussa1976")
us_mod = importlib.import_module("sim_core.atmosphere.us1976")

R0_M = 6_356_766.0
LAYER_BASES_GEOPOTENTIAL_KM = [0.0, 11.0, 20.0, 32.0, 47.0, 51.0, 71.0, 84.852]
UPPER_CHECK_KM = [86.0, 91.0, 100.0, 110.0, 120.0, 150.0, 200.0, 300.0, 500.0, 700.0, 1000.0]


def geometric_from_geopotential_m(h_m: float) -> float:
    """Z = r0·H/(r0 − H), the standard's inverse of H = r0·Z/(r0 + Z)."""
    return R0_M * h_m / (R0_M - h_m)


def reference(z_m: np.ndarray):
    return ussa1976.compute(z=np.asarray(z_m, dtype=float))


def rel(a, b):
    return np.abs(np.asarray(a) / np.asarray(b) - 1.0)


# --- published values ------------------------------------------------------------------------


def test_sea_level_matches_published_standard_values():
    atm = us1976(0.0)
    assert atm.temperature_k == pytest.approx(288.15, abs=1e-9)
    assert atm.pressure_pa == pytest.approx(101_325.0, abs=1e-6)
    assert atm.density_kgm3 == pytest.approx(1.2250, abs=5e-5)  # printed to 5 digits
    assert atm.speed_of_sound_mps == pytest.approx(340.29, abs=5e-3)
    assert atm.molecular_weight_kg_kmol == pytest.approx(28.9644, abs=1e-9)


def test_tropopause_at_11km_geopotential_matches_published_values():
    z = geometric_from_geopotential_m(11_000.0)
    assert z == pytest.approx(11_019.0, abs=0.1)  # the standard's 11.019 km geometric
    atm = us1976(z)
    assert atm.temperature_k == pytest.approx(216.65, abs=1e-9)
    assert atm.pressure_pa == pytest.approx(22_632.0, abs=0.5)  # printed 2.2632e2 mb


# Table I of the standard: geometric km -> (p in Pa, ρ in kg/m³, M in kg/kmol or None).
TABLE_I_UPPER = {
    86.0: (0.37338, 6.958e-6, 28.95),
    91.0: (0.15381, 2.860e-6, None),
    100.0: (3.2011e-2, 5.604e-7, 28.40),
    110.0: (7.1042e-3, 9.708e-8, 27.27),
    120.0: (2.5382e-3, 2.222e-8, 26.20),
    130.0: (1.2505e-3, 8.152e-9, None),
    150.0: (4.5422e-4, 2.076e-9, 24.10),
    200.0: (8.4736e-5, 2.541e-10, 21.30),
    250.0: (2.4767e-5, 6.073e-11, None),
    300.0: (8.7704e-6, 1.916e-11, 17.73),
    400.0: (1.4518e-6, 2.803e-12, None),
    500.0: (3.0236e-7, 5.215e-13, 14.33),
    600.0: (8.2130e-8, 1.137e-13, None),
    700.0: (3.1908e-8, 3.070e-14, None),
    800.0: (1.7036e-8, 1.136e-14, None),
    900.0: (1.0873e-8, 5.759e-15, None),
    1000.0: (7.5138e-9, 3.561e-15, 3.94),
}


@pytest.mark.parametrize("z_km", sorted(TABLE_I_UPPER))
def test_upper_pressure_density_and_mean_mass_match_the_standards_table(z_km):
    # Table I prints 4–5 digits (≤ 6e-4 rounding at 1.1xx). Measured: ≤ 1.4e-4 up to 500 km,
    # 1e-3 at 1000 km where H and He dominate and the H flux integral is most sensitive to the
    # numerical scheme; 1.5e-3 covers both.
    p_tab, rho_tab, m_tab = TABLE_I_UPPER[z_km]
    atm = us1976(z_km * 1e3)
    assert rel(atm.pressure_pa, p_tab) < 1.5e-3
    assert rel(atm.density_kgm3, rho_tab) < 1.5e-3
    if m_tab is not None:
        assert atm.molecular_weight_kg_kmol == pytest.approx(m_tab, abs=0.006)


def test_density_at_120km_is_the_standards_not_the_fluids_packages_too_low_value():
    # fluids.ATMOSPHERE_1976 keeps 186.9 K above 86 km and is ~24 % low at 120 km
    # (docs/references.md §2.1).
    atm = us1976(120e3)
    assert rel(atm.density_kgm3, 2.222e-8) < 0.01
    fluids_like = 2.222e-8 * (1.0 - 0.24)
    assert atm.density_kgm3 / fluids_like > 1.25
    assert atm.temperature_k == pytest.approx(360.0, abs=1e-9)


# Table VIII: number densities (m⁻³) N2, O, O2, Ar, He, H (None: not tabulated).
TABLE_VIII = {
    90.0: (5.547e19, 2.443e17, 1.479e19, 6.574e17, 3.976e14, None),
    95.0: (2.268e19, 4.365e17, 5.830e18, 2.583e17, 1.973e14, None),
    100.0: (9.210e18, 4.298e17, 2.151e18, 9.501e16, 1.133e14, None),
    110.0: (1.641e18, 2.303e17, 2.621e17, 1.046e16, 5.821e13, None),
    120.0: (3.726e17, 9.275e16, 4.395e16, 1.366e15, 3.888e13, None),
    150.0: (3.124e16, 1.780e16, 2.750e15, 5.000e13, 2.106e13, 3.767e11),
    200.0: (2.925e15, 4.050e15, 1.918e14, 1.938e12, 1.310e13, 1.630e11),
    300.0: (9.593e13, 5.433e14, 3.942e12, 1.568e10, 7.566e12, 1.049e11),
    500.0: (2.592e11, 1.836e13, 4.607e9, 3.445e6, 3.215e12, 8.000e10),
    750.0: (2.741e8, 3.666e11, 1.838e6, 1.967e2, 1.208e12, 6.249e10),
}
# Measured against the table: N2, O, O2 ≤ 3e-4 (the table's rounding); Ar 3.8e-3, He 1.2e-3,
# H 2.6e-3 (the standard's own integration differs slightly; these are minor species).
SPECIES_TOL = (1e-3, 1e-3, 1e-3, 5e-3, 2e-3, 4e-3)


@pytest.mark.parametrize("z_km", sorted(TABLE_VIII))
def test_species_number_densities_match_the_standards_table_viii(z_km):
    z, n = us_mod._species_profiles()
    i = int(np.argmin(np.abs(z - z_km)))
    assert z[i] == pytest.approx(z_km, abs=1e-9)
    for k, expected in enumerate(TABLE_VIII[z_km]):
        if expected is not None:
            assert rel(n[k, i], expected) < SPECIES_TOL[k], us_mod._SPECIES[k]


# --- ussa1976 ----------------------------------------------------------------------------------


@pytest.mark.parametrize("h_km", LAYER_BASES_GEOPOTENTIAL_KM)
def test_lower_atmosphere_matches_ussa1976_at_layer_boundaries(h_km):
    z = geometric_from_geopotential_m(h_km * 1e3)
    ref = reference([z])
    atm = us1976(z)
    # Same closed-form equations; the only difference is ussa1976's M0 (see module docstring).
    assert rel(atm.pressure_pa, ref["p"].values[0]) < 2e-5
    assert rel(atm.density_kgm3, ref["rho"].values[0]) < 2e-5
    assert rel(atm.speed_of_sound_mps, ref["cs"].values[0]) < 1e-6
    if z < 80e3:
        assert rel(atm.temperature_k, ref["t"].values[0]) < 1e-12


def test_lower_atmosphere_matches_ussa1976_on_a_dense_grid():
    z = np.linspace(0.0, 79_999.0, 800)
    ref = reference(z)
    atm = us1976(z)
    assert np.max(rel(atm.temperature_k, ref["t"].values)) < 1e-12
    assert np.max(rel(atm.pressure_pa, ref["p"].values)) < 2e-5
    assert np.max(rel(atm.density_kgm3, ref["rho"].values)) < 2e-5
    assert np.max(rel(atm.speed_of_sound_mps, ref["cs"].values)) < 1e-6


# Table 8 of Part 1: M/M0 at geometric 80.5 … 85.5 km.
TABLE_8 = {
    80.5: 0.999996, 81.0: 0.999989, 81.5: 0.999971, 82.0: 0.999941, 82.5: 0.999909,
    83.0: 0.999870, 83.5: 0.999829, 84.0: 0.999786, 84.5: 0.999741, 85.0: 0.999694,
    85.5: 0.999641,
}  # fmt: skip


@pytest.mark.parametrize("z_km", sorted(TABLE_8))
def test_kinetic_temperature_80_to_86km_applies_the_molecular_weight_ratio(z_km):
    # ussa1976 gives the molecular-scale temperature T_M here; the standard's kinetic
    # temperature is T_M·(M/M0), and M = M0·(M/M0).
    ref = reference([z_km * 1e3])
    atm = us1976(z_km * 1e3)
    assert atm.temperature_k == pytest.approx(ref["t"].values[0] * TABLE_8[z_km], rel=1e-12)
    assert atm.molecular_weight_kg_kmol == pytest.approx(28.9644 * TABLE_8[z_km], rel=1e-12)


def test_upper_temperature_matches_ussa1976():
    z_km = np.array(UPPER_CHECK_KM[1:] + [95.0, 105.0, 115.0, 250.0, 850.0])
    ref = reference(z_km * 1e3)
    atm = us1976(z_km * 1e3)
    # Exact except at 110 km itself: ussa1976 evaluates the ellipse there, whose printed
    # constants give 239.99973 K; the linear segment starts at the defined T9 = 240 K.
    assert np.max(rel(atm.temperature_k, ref["t"].values)) < 2e-6
    assert np.max(rel(atm.temperature_k, ref["t"].values)[z_km != 110.0]) < 1e-9


def test_temperature_at_86km_is_the_standards_kinetic_t7():
    assert us1976(86e3).temperature_k == pytest.approx(186.8673, abs=1e-4)


@pytest.mark.parametrize("species", ["N2", "O2", "Ar", "He", "H"])
def test_upper_species_match_ussa1976_except_its_atomic_oxygen(species):
    # Measured: N2, O2, Ar, He ≤ 1.7e-3. H ≤ 1.7e-2: its diffusion coefficient uses the total
    # number density, which in ussa1976 carries the extra atomic oxygen.
    tol = {"N2": 3e-3, "O2": 3e-3, "Ar": 3e-3, "He": 3e-3, "H": 2.5e-2}[species]
    z, n = us_mod._species_profiles()
    check = np.array([z_km for z_km in UPPER_CHECK_KM if z_km > 86.0])
    idx = [int(np.argmin(np.abs(z - z_km))) for z_km in check]
    ref = reference(check * 1e3)
    ref_n = ref["n"].sel(s=species).values
    mine = n[us_mod._SPECIES.index(species), idx]
    present = ref_n > 0.0  # H only from 150 km
    assert np.max(rel(mine[present], ref_n[present])) < tol


@pytest.mark.parametrize("z_km", UPPER_CHECK_KM)
def test_upper_pressure_and_density_agree_with_ussa1976_within_its_oxygen_offset(z_km):
    # ussa1976's atomic oxygen is 6.7 % high (module docstring), which puts its p and ρ up to
    # 6.1 % and 6.3 % above ours (and above Table I) near 400–500 km; both below 7 %. We are
    # never above it by more than the 2e-5 M0 effect.
    ref = reference([z_km * 1e3])
    atm = us1976(z_km * 1e3)
    for mine, theirs in (
        (atm.pressure_pa, ref["p"].values[0]),
        (atm.density_kgm3, ref["rho"].values[0]),
    ):
        ratio = mine / theirs
        assert 1.0 - 0.07 < ratio < 1.0 + 3e-5


# --- continuity, interface, performance -----------------------------------------------------


def test_lower_and_upper_models_join_at_86km():
    below, above = us1976(85_999.999), us1976(86_000.0)
    assert above.temperature_k == pytest.approx(below.temperature_k, abs=1e-3)
    # The standard's own step at 86 km (its 86 km number densities vs the layer equations).
    assert rel(above.pressure_pa, below.pressure_pa) < 5e-5
    assert rel(above.density_kgm3, below.density_kgm3) < 5e-5
    assert rel(above.speed_of_sound_mps, below.speed_of_sound_mps) < 5e-5
    assert rel(above.molecular_weight_kg_kmol, below.molecular_weight_kg_kmol) < 5e-5


def test_pressure_and_density_fall_monotonically_from_minus_5km_to_1000km():
    atm = us1976(np.linspace(-5e3, 1e6, 200_001))
    assert np.all(np.diff(atm.pressure_pa) < 0.0)
    assert np.all(np.diff(atm.density_kgm3) < 0.0)
    assert np.all(np.isfinite(atm.speed_of_sound_mps))


def test_scalar_and_array_inputs_give_identical_values():
    z = np.array([-5e3, 0.0, 11_019.1, 47_350.0, 80_250.0, 86e3, 91e3, 109.9e3, 150e3, 1e6])
    arr = us1976(z)
    for i, zi in enumerate(z):
        one = us1976(float(zi))
        for field in Atmosphere.__dataclass_fields__:
            value = getattr(one, field)
            assert isinstance(value, float)
            assert value == getattr(arr, field)[i], (zi, field)


def test_array_input_keeps_its_shape():
    z = np.linspace(0.0, 2e5, 12).reshape(3, 4)
    atm = us1976(z)
    assert atm.density_kgm3.shape == (3, 4)
    assert atm.temperature_k[2, 3] == us1976(2e5).temperature_k


def test_result_is_frozen():
    atm = us1976(0.0)
    with pytest.raises(AttributeError):
        atm.temperature_k = 0.0  # type: ignore[misc]


@pytest.mark.parametrize("bad", [-5_000.1, 1_000_000.5, float("nan"), 2e6])
def test_out_of_range_altitude_raises_with_value_and_range(bad):
    with pytest.raises(ValueError, match=r"outside .*\[-5000, 1e\+06\] m") as info:
        us1976(bad)
    assert repr(float(bad)) in str(info.value)


def test_out_of_range_value_inside_an_array_is_named():
    with pytest.raises(ValueError, match=r"1234567\.0 m is outside"):
        us1976(np.array([0.0, 1e5, 1_234_567.0]))


def test_range_ends_are_accepted():
    assert us1976(-5_000.0).temperature_k == pytest.approx(288.15 + 6.5 * 5.00393, abs=1e-3)
    assert us1976(1e6).temperature_k == pytest.approx(1000.0, abs=1e-3)


def test_tabulate_returns_temperature_pressure_density_sound_speed_columns():
    z = np.linspace(0.0, 1e6, 101)
    table = tabulate_us1976(z)
    atm = us1976(z)
    assert table.shape == (101, 4)
    np.testing.assert_array_equal(table[:, 0], atm.temperature_k)
    np.testing.assert_array_equal(table[:, 1], atm.pressure_pa)
    np.testing.assert_array_equal(table[:, 2], atm.density_kgm3)
    np.testing.assert_array_equal(table[:, 3], atm.speed_of_sound_mps)


def test_speed_of_sound_above_86km_uses_mean_molecular_weight():
    # Not defined by the standard above 86 km; documented as √(γ R* T / M) with the mixture's M.
    atm = us1976(300e3)
    expected = np.sqrt(1.4 * 8314.32 * atm.temperature_k / atm.molecular_weight_kg_kmol)
    assert atm.speed_of_sound_mps == pytest.approx(expected, rel=1e-12)


def test_ten_thousand_altitudes_at_once_equal_the_points_one_by_one():
    # The array path (what the flight tables use) against scalar calls, from a cold cache; its
    # cost is printed by bench/setup_costs.py (no test asserts a wall time).
    us_mod._upper_table.cache_clear()
    us_mod._species_profiles.cache_clear()
    z = np.linspace(0.0, 1e6, 10_000)
    atm = us1976(z)
    for i in (0, 1234, 4321, 8600, 9999):
        one = us1976(float(z[i]))
        assert float(one.temperature_k) == pytest.approx(atm.temperature_k[i], rel=1e-12)
        assert float(one.pressure_pa) == pytest.approx(atm.pressure_pa[i], rel=1e-12)
        assert float(one.density_kgm3) == pytest.approx(atm.density_kgm3[i], rel=1e-12)
