"""Site climatology files: the shipped Spaceport America December file, validation, windows.

The shipped file's reference facts are docs/references.md §2.2 (December, Spaceport America region:
westerly jet near 11–13 km with a climatological mean of ~30 m/s, day-to-day ~10–70 m/s, mean
meridional wind small; site 32.99 N, 106.97 W, 1401 m) and the thesis's launch window (§3.1.5.2:
eight hours from 08:00 local).
"""

from __future__ import annotations

import copy
import json
from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest

from sim_core.atmosphere.climatology import (
    ClimatologyError,
    LaunchWindow,
    available_sites,
    climatology_from_dict,
    load_climatology,
    local_hour,
)

SITE = "spaceport_america_december"


@pytest.fixture(scope="module")
def site_dict() -> dict:
    from sim_core.atmosphere.climatology import SITES_DIR

    return json.loads((SITES_DIR / f"{SITE}.json").read_text())


def test_shipped_site_is_listed_and_loads_by_name():
    assert SITE in available_sites()
    c = load_climatology(SITE)
    assert c.month == 12
    assert c.window_local_hours == (8.0, 16.0)
    assert (c.latitude_deg, c.longitude_deg, c.elevation_m) == (32.99, -106.97, 1401.0)


def test_shipped_site_spans_the_ground_to_120_km():
    c = load_climatology(SITE)
    assert c.altitude_m[0] == 1401.0
    assert c.altitude_m[-1] >= 120_000.0


def test_shipped_site_says_it_is_an_approximation_to_replace(site_dict):
    text = (site_dict["source"] + " " + site_dict["notes"]).lower()
    assert "approximation" in text
    assert "replace" in text and "measured climatology" in text
    assert "references.md" in text


def test_shipped_site_reproduces_the_public_december_jet_facts():
    c = load_climatology(SITE)
    jet = (c.altitude_m >= 11_000) & (c.altitude_m <= 13_000)
    mean = c.east_mean_mps[jet]
    assert np.all((mean >= 27.0) & (mean <= 33.0))  # ~30 m/s westerly
    assert c.altitude_m[np.argmax(c.east_mean_mps[c.altitude_m < 30_000])] in (
        11_000,
        12_000,
        13_000,
    )
    # Day-to-day 10-70 m/s at the jet: that range lies within about -2.5σ .. +3σ of the mean.
    sig = c.east_sigma_mps[jet]
    assert np.all((mean - 2.5 * sig <= 10.0) & (mean + 3.0 * sig >= 70.0))
    assert np.all(np.abs(c.north_mean_mps) <= 3.0)  # small mean meridional wind


def test_a_file_with_decreasing_altitudes_is_rejected_naming_the_field(site_dict):
    bad = copy.deepcopy(site_dict)
    bad["altitude_m"][3] = bad["altitude_m"][2]
    with pytest.raises(ClimatologyError, match=r"altitude_m\[3\]: altitudes must increase"):
        climatology_from_dict(bad, "x.json")


def test_a_negative_sigma_is_rejected_naming_field_and_index(site_dict):
    bad = copy.deepcopy(site_dict)
    bad["north_sigma_mps"][5] = -1.0
    with pytest.raises(ClimatologyError, match=r"x.json: north_sigma_mps\[5\]: must be >= 0"):
        climatology_from_dict(bad, "x.json")


def test_unequal_lengths_are_rejected_naming_the_field(site_dict):
    bad = copy.deepcopy(site_dict)
    bad["temperature_sigma_fraction"].pop()
    with pytest.raises(ClimatologyError, match="temperature_sigma_fraction: has 43 values"):
        climatology_from_dict(bad, "x.json")


def test_missing_and_unknown_fields_are_named(site_dict):
    bad = copy.deepcopy(site_dict)
    del bad["east_mean_mps"], bad["density_sigma_fraction"]
    with pytest.raises(ClimatologyError, match="east_mean_mps, density_sigma_fraction"):
        climatology_from_dict(bad)
    bad = copy.deepcopy(site_dict)
    bad["wind_speed"] = 3
    with pytest.raises(ClimatologyError, match="unknown field.*wind_speed"):
        climatology_from_dict(bad)


def test_a_percent_given_where_a_fraction_is_expected_is_rejected(site_dict):
    bad = copy.deepcopy(site_dict)
    bad["density_sigma_fraction"] = [2.0] * len(bad["altitude_m"])
    with pytest.raises(ClimatologyError, match="density_sigma_fraction: a fraction"):
        climatology_from_dict(bad)


def test_an_unknown_site_name_lists_the_shipped_ones():
    with pytest.raises(ClimatologyError, match=SITE):
        load_climatology("atlantis_june")


def test_an_invalid_json_file_is_reported(tmp_path):
    p = tmp_path / "broken.json"
    p.write_text("{not json")
    with pytest.raises(ClimatologyError, match="broken.json: not valid JSON"):
        load_climatology(p)


def test_launch_window_draws_uniformly_between_its_ends():
    w = LaunchWindow(datetime(2021, 12, 1, 8), datetime(2021, 12, 1, 16))
    assert w.draw(0.0) == datetime(2021, 12, 1, 8)
    assert w.draw(0.5) == datetime(2021, 12, 1, 12)
    with pytest.raises(ValueError, match="before start"):
        LaunchWindow(datetime(2021, 12, 1, 16), datetime(2021, 12, 1, 8))


def test_an_aware_launch_time_is_converted_to_site_local_hours():
    utc = datetime(2021, 12, 1, 15, 30, tzinfo=UTC)
    assert local_hour(utc, -7.0) == pytest.approx(8.5)
    assert local_hour(datetime(2021, 12, 1, 8, 30), -7.0) == pytest.approx(8.5)
    mst = timezone(timedelta(hours=-7))
    w = LaunchWindow.parse("2021-12-01T15:00+00:00", "2021-12-01T23:00+00:00")
    assert w.draw(0.25).astimezone(mst).hour == 10


def test_hour_factor_scales_mean_wind_near_the_ground_only(site_dict):
    d = copy.deepcopy(site_dict)
    d["hour_wind_factor"] = {"hour": [8, 16], "factor": [0.5, 1.5], "depth_m": 2000}
    c = climatology_from_dict(d)
    h = np.array([1401.0, 2401.0, 3401.0, 20_000.0])
    assert np.allclose(c.mean_wind_factor(8.0, h), [0.5, 0.75, 1.0, 1.0])
    assert np.allclose(c.mean_wind_factor(12.0, h), 1.0)
    assert np.allclose(c.mean_wind_factor(16.0, h), [1.5, 1.25, 1.0, 1.0])


def test_empty_weather_options_use_the_shipped_site_near_the_launch_site():
    from sim_core.atmosphere.weather_source import nearest_site, weather_source

    assert nearest_site(32.99, -106.97) == SITE
    assert nearest_site(28.5, -80.6) is None  # Cape Canaveral: no shipped site
    src, window = weather_source({}, latitude_deg=32.9, longitude_deg=-106.9)
    assert src.name == load_climatology(SITE).name and window is None
    with pytest.raises(ValueError, match="give a 'site' climatology or 'profiles'"):
        weather_source({}, latitude_deg=28.5, longitude_deg=-80.6)


def test_weather_options_are_checked_by_name():
    from sim_core.atmosphere.weather_source import weather_source

    with pytest.raises(ValueError, match="unknown key.*sight"):
        weather_source({"sight": SITE})
    with pytest.raises(ValueError, match="window must be"):
        weather_source({"site": SITE, "window": ["2021-12-01T08:00"]})
    _, w = weather_source(
        {"site": SITE, "window": {"start": "2021-12-01T08:00", "end": "2021-12-01T16:00"}}
    )
    assert w == LaunchWindow(datetime(2021, 12, 1, 8), datetime(2021, 12, 1, 16))


def test_weather_environment_is_the_runs_environment_for_its_vehicle():
    from pathlib import Path

    from sim_core import load_vehicle
    from sim_core.atmosphere.stochastic import environment_for_run
    from sim_core.atmosphere.weather_source import weather_environment

    root = Path(__file__).resolve().parents[4]
    v = load_vehicle(root / "vehicles" / "hpr-example.json")
    env = weather_environment({}, v, 77, 5)
    ref = environment_for_run(load_climatology(SITE), 77, 5)
    assert np.array_equal(env.wind.east_mps, ref.wind.east_mps)
