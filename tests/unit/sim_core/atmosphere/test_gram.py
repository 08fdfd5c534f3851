"""GRAM Suite / Earth-GRAM CSV import, simple profile CSVs, and drawing runs from a database.

The files are written here in GRAM Suite's documented CSV layout (column names of
docs/references.md §2.4), with extra columns GRAM writes that the importer must ignore.
"""

from __future__ import annotations

import csv
from datetime import datetime, timedelta

import numpy as np
import pytest

from sim_core.atmosphere.environment import LNRHO_COL, WE_COL, altitude_grid
from sim_core.atmosphere.gram import (
    GramFormatError,
    ProfileDatabase,
    load_profile_database,
    read_gram_csv,
    read_profile_csv,
)
from sim_core.atmosphere.stochastic import (
    draw_weather,
    environment_for_run,
    environment_from_seed,
    weather_seed_for_run,
)
from sim_core.atmosphere.us1976 import us1976

HEIGHTS_KM = np.array([0.0, 1.5, 3.0, 6.0, 12.0, 20.0, 40.0, 80.0])


def _write(path, header, rows):
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def _realisation(k: int) -> dict[str, np.ndarray]:
    """Synthetic GRAM-like profile k: US76 means with k-dependent perturbations."""
    atm = us1976(HEIGHTS_KM * 1e3)
    z = HEIGHTS_KM
    return {
        "rho": atm.density_kgm3,
        "drho_pct": 2.0 * np.sin(z / 7.0 + k),
        "t": atm.temperature_k,
        "dt_pct": 1.0 * np.cos(z / 5.0 + k),
        "p": atm.pressure_pa,
        "ew": 5.0 + 1.5 * z,
        "dew": 3.0 * np.sin(z / 3.0 + 2 * k),
        "ns": 0.5 * np.ones_like(z),
        "dns": -2.0 * np.cos(z / 4.0 + k),
        "w": 0.01 * z * (k + 1),
    }


FULL_HEADER = [
    "Run", "ElapsedTime_s", "Height_km", "Latitude_deg", "LongitudeE_deg", "Density_kgm3",
    "DensityPerturbation_pct", "PerturbedDensity_kgm3", "Temperature_K", "PerturbedTemperature_K",
    "Pressure_Pa", "PerturbedPressure_Pa", "EWWind_ms", "EWWindPerturbation_ms",
    "PerturbedEWWind_ms", "NSWind_ms", "NSWindPerturbation_ms", "PerturbedNSWind_ms",
    "PerturbedVerticalWind_ms", "PerturbedSpeedOfSound_ms", "SeverityLevel", "Time_UTC",
]  # fmt: skip


def _full_rows(n_real: int = 3):
    rows = []
    for k in range(n_real):
        r = _realisation(k)
        for i, z in enumerate(HEIGHTS_KM):
            rho_p = r["rho"][i] * (1 + r["drho_pct"][i] / 100)
            t_p = r["t"][i] * (1 + r["dt_pct"][i] / 100)
            rows.append([
                k + 1, 3600.0 * k + 10.0 * i, z, 32.99, 253.03, r["rho"][i], r["drho_pct"][i],
                rho_p, r["t"][i], t_p, r["p"][i], r["p"][i] * 1.001, r["ew"][i], r["dew"][i],
                r["ew"][i] + r["dew"][i], r["ns"][i], r["dns"][i], r["ns"][i] + r["dns"][i],
                r["w"][i], 330.0, "n/a", "2021-12-01T15:00:00",
            ])  # fmt: skip
    return rows


def test_gram_suite_file_with_several_runs_round_trips(tmp_path):
    p = tmp_path / "gram_output.csv"
    _write(p, FULL_HEADER, _full_rows(3))
    reals = read_gram_csv(p)
    assert [r.run for r in reals] == ["1", "2", "3"]
    atm = us1976(HEIGHTS_KM * 1e3)
    for k, real in enumerate(reals):
        r = _realisation(k)
        assert np.allclose(real.altitude_m, HEIGHTS_KM * 1e3)
        assert np.allclose(real.east_mps, r["ew"] + r["dew"])
        assert np.allclose(real.north_mps, r["ns"] + r["dns"])
        assert np.allclose(real.up_mps, r["w"])
        assert np.allclose(real.density_factor, 1 + r["drho_pct"] / 100)
        t_gram = r["t"] * (1 + r["dt_pct"] / 100)
        assert np.allclose(real.temperature_factor * atm.temperature_k, t_gram)
        assert real.time_s == pytest.approx(3600.0 * k)
        assert real.latitude_deg == 32.99 and real.longitude_deg == 253.03


def test_mean_plus_pct_columns_and_height_restarts_are_understood(tmp_path):
    header = [
        "Height_km", "LongitudeW_deg", "Density_kgm3", "DensityPerturbation_pct", "Temperature_K",
        "TemperaturePerturbation_pct", "EWWind_ms", "EWWindPerturbation_ms", "NSWind_ms",
        "NSWindPerturbation_ms", "UnknownColumn",
    ]  # fmt: skip
    rows = []
    for k in range(2):  # no Run column: the restart of Height_km separates the realisations
        r = _realisation(k)
        for i, z in enumerate(HEIGHTS_KM):
            rows.append([z, 106.97, r["rho"][i], r["drho_pct"][i], r["t"][i], r["dt_pct"][i],
                         r["ew"][i], r["dew"][i], r["ns"][i], r["dns"][i], "x"])  # fmt: skip
    p = tmp_path / "pct.csv"
    _write(p, header, rows)
    reals = read_gram_csv(p)
    assert len(reals) == 2
    for k, real in enumerate(reals):
        r = _realisation(k)
        assert np.allclose(real.density_factor, 1 + r["drho_pct"] / 100)  # _pct is /100
        assert np.allclose(real.temperature_factor, 1 + r["dt_pct"] / 100)
        assert np.allclose(real.east_mps, r["ew"] + r["dew"])
        assert real.longitude_deg == -106.97
        assert real.up_mps is None and real.time_s is None


def test_temperature_comes_from_pressure_when_not_given(tmp_path):
    atm = us1976(HEIGHTS_KM * 1e3)
    rows = [[z, atm.density_kgm3[i] * 1.02, atm.pressure_pa[i] * 1.02, 1.0, 2.0]
            for i, z in enumerate(HEIGHTS_KM)]  # fmt: skip
    p = tmp_path / "p.csv"
    header = ["Height_km", "PerturbedDensity_kgm3", "PerturbedPressure_Pa"]
    _write(p, header + ["PerturbedEWWind_ms", "PerturbedNSWind_ms"], rows)
    (real,) = read_gram_csv(p)
    assert np.allclose(real.density_factor, 1.02)
    assert np.allclose(real.temperature_factor, 1.0, atol=1e-6)  # p/ρ unchanged: T unchanged


def test_missing_required_gram_columns_are_named(tmp_path):
    p = tmp_path / "bad.csv"
    _write(p, ["Height_km", "PerturbedDensity_kgm3", "EWWind_ms"], [[0.0, 1.2, 3.0]])
    with pytest.raises(GramFormatError) as exc:
        read_gram_csv(p)
    msg = str(exc.value)
    assert "bad.csv" in msg
    assert "PerturbedEWWind_ms (or EWWind_ms + EWWindPerturbation_ms)" in msg
    assert "PerturbedNSWind_ms (or NSWind_ms + NSWindPerturbation_ms)" in msg
    missing = msg.split("column(s):", 1)[1]
    assert "Height_km" not in missing and "Density" not in missing  # present ones not listed
    _write(p, ["PerturbedEWWind_ms", "PerturbedNSWind_ms"], [[1.0, 2.0]])
    with pytest.raises(GramFormatError, match=r"Height_km; PerturbedDensity_kgm3 \(or Density"):
        read_gram_csv(p)


def test_a_file_of_neither_layout_is_rejected(tmp_path):
    p = tmp_path / "other.csv"
    _write(p, ["z", "u", "v"], [[0, 1, 2]])
    with pytest.raises(GramFormatError, match="neither a GRAM CSV"):
        load_profile_database(p)


def test_simple_profile_csv_reads_winds_and_realisations(tmp_path):
    p = tmp_path / "simple.csv"
    rows = [[0, 1401, 1.0, 2.0, 1.01], [0, 5000, 10.0, -2.0, 0.99],
            [1, 1401, 3.0, 0.0, 1.0], [1, 5000, 20.0, 1.0, 1.0]]  # fmt: skip
    _write(p, ["run", "altitude_m", "wind_east_mps", "wind_north_mps", "density_factor"], rows)
    reals = read_profile_csv(p)
    assert [r.run for r in reals] == ["0", "1"]
    assert np.allclose(reals[1].east_mps, [3.0, 20.0])
    assert np.allclose(reals[0].density_factor, [1.01, 0.99])
    assert np.allclose(reals[0].temperature_factor, 1.0)
    q = tmp_path / "nowind.csv"
    _write(q, ["altitude_m", "wind_east_mps"], [[0, 1]])
    with pytest.raises(GramFormatError, match="missing required column.*wind_north_mps"):
        read_profile_csv(q)


@pytest.fixture()
def database(tmp_path) -> ProfileDatabase:
    p = tmp_path / "gram_output.csv"
    _write(p, FULL_HEADER, _full_rows(3))  # realisations at elapsed 0 h, 1 h, 2 h
    return load_profile_database(p, start_time=datetime(2021, 12, 1, 8, 0))


def test_database_draw_is_reproducible_and_uniform_over_realisations(database):
    picks = [draw_weather(database, weather_seed_for_run(5, i)).realisation for i in range(3000)]
    again = [draw_weather(database, weather_seed_for_run(5, i)).realisation for i in range(50)]
    assert again == picks[:50]
    counts = np.bincount(picks, minlength=3)
    # Binomial(3000, 1/3): SE = √(3000·(1/3)·(2/3)) = 25.8; allow 5 SE.
    assert np.all(np.abs(counts - 1000) < 5 * 25.8)


def test_database_draw_picks_the_realisation_nearest_the_launch_time(database):
    from sim_core.atmosphere.climatology import LaunchWindow

    w = LaunchWindow(datetime(2021, 12, 1, 8, 0), datetime(2021, 12, 1, 9, 0))
    picks = []
    for i in range(400):
        d = draw_weather(database, weather_seed_for_run(1, i), w)
        t_real = database.realisation_time(d.realisation)
        others = [database.realisation_time(k) for k in range(3)]
        assert abs(t_real - d.launch_time) == min(abs(t - d.launch_time) for t in others)
        picks.append(d.realisation)
    assert set(picks) == {0, 1}  # 08:00 for the first half hour, 09:00 after; 10:00 never
    assert d.launch_time - w.start <= timedelta(hours=1)


def test_a_campaign_run_flies_the_drawn_realisation(database):
    env = environment_for_run(database, 8, 17)
    k = draw_weather(database, weather_seed_for_run(8, 17)).realisation
    real = database.realisations[k]
    assert np.array_equal(env.wind.east_mps, real.east_mps)
    h = altitude_grid()
    tab = env.table()
    i = int(np.searchsorted(h, 12_000.0))
    assert tab[i, WE_COL] == pytest.approx(np.interp(h[i], real.altitude_m, real.east_mps))
    rho = us1976(h[i]).density_kgm3 * np.interp(h[i], real.altitude_m, real.density_factor)
    assert tab[i, LNRHO_COL] == pytest.approx(np.log(rho), abs=1e-4)


def test_database_nominal_is_the_mean_of_its_realisations(database):
    env = environment_from_seed(database, None)
    mean = np.mean([r.east_mps for r in database.realisations], axis=0)
    assert np.allclose(env.wind.east_mps, mean)


def test_weather_options_with_profiles_resolve_against_the_vehicle_folder(tmp_path):
    from sim_core.atmosphere.weather_source import weather_source

    _write(tmp_path / "gram_output.csv", FULL_HEADER, _full_rows(2))
    opts = {"profiles": "gram_output.csv", "start_time": "2021-12-01T08:00"}
    db, window = weather_source(opts, base_dir=tmp_path)
    assert isinstance(db, ProfileDatabase) and len(db) == 2 and window is None
    assert db.start_time == datetime(2021, 12, 1, 8)
    with pytest.raises(ValueError, match="not found.*nope.csv"):
        weather_source({"profiles": ["nope.csv"]}, base_dir=tmp_path)
