"""Whole flights of the shipped example: sensible, deterministic, converged."""

from __future__ import annotations

import math

import numpy as np
import pytest
from karman_testlib import REPO

from sim_core import Environment, FlightOptions, fly, load_vehicle
from sim_core.flight.result import SUMMARY_KEYS

HPR = REPO / "vehicles" / "hpr-example.json"


@pytest.fixture(scope="module")
def hpr():
    return load_vehicle(HPR)


@pytest.fixture(scope="module")
def hpr_flight(hpr):
    return fly(hpr)


def test_hpr_flight_lands_stable_with_every_summary_key(hpr_flight):
    s = hpr_flight.summary
    assert hpr_flight.ok
    assert set(SUMMARY_KEYS) <= set(s)
    assert list(hpr_flight.events) == [
        "rail_exit",
        "burnout",
        "apogee",
        "drogue_deploy",
        "main_deploy",
        "impact",
    ]
    assert s["min_stability_cal"] > 1.0
    assert s["warnings"] == []
    # Under the main the descent is slow; the vehicle lands near the pad without wind.
    assert s["landing_speed_mps"] < 10.0
    assert math.hypot(s["landing_east_m"], s["landing_north_m"]) < 2000.0


def test_hpr_apogee_lies_inside_what_the_impulse_allows(hpr, hpr_flight):
    """Upper bound: the same vehicle in vacuum. Lower bound: a flight with twice the drag."""
    vacuum = fly(hpr, Environment.vacuum()).summary["apogee_m"]
    draggy = fly(hpr, options=FlightOptions(cd_scale=2.0)).summary["apogee_m"]
    apogee = hpr_flight.summary["apogee_m"]
    assert draggy < apogee < vacuum
    # A 6 kN·s M motor on a ~14 kg, 5.5 in airframe: about 3–4 km (OpenRocket-class result).
    assert 2500.0 < apogee < 4500.0


def test_flights_are_deterministic(hpr, hpr_flight):
    again = fly(hpr)
    assert again.summary == hpr_flight.summary
    for k, v in hpr_flight.series.items():
        np.testing.assert_array_equal(again.series[k], v)


def test_default_tolerance_apogee_is_converged_to_five_hundredths_of_a_percent(hpr, hpr_flight):
    tight = fly(hpr, options=FlightOptions().scaled_tolerance(0.01))
    rel = (
        abs(hpr_flight.summary["apogee_m"] - tight.summary["apogee_m"]) / tight.summary["apogee_m"]
    )
    assert rel < 5e-4
    assert tight.stats["steps"] > hpr_flight.stats["steps"]


def test_wind_drifts_the_landing_point_downwind(hpr):
    calm = fly(hpr).summary
    west_wind = fly(hpr, Environment.standard(wind_speed_mps=6.0, wind_from_deg=270.0)).summary
    assert west_wind["landing_east_m"] > calm["landing_east_m"] + 300.0


def test_main_failure_lands_faster_under_the_drogue(hpr):
    drogue_only = fly(hpr, options=FlightOptions(parachutes=("drogue",))).summary
    assert drogue_only["landing_speed_mps"] > 15.0
    assert drogue_only["flight_time_s"] < fly(hpr).summary["flight_time_s"]


def test_time_series_cover_the_flight_and_keep_event_rows(hpr_flight):
    s = hpr_flight.series
    t = s["time_s"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(hpr_flight.events["impact"])
    for t_event in hpr_flight.events.values():
        assert np.min(np.abs(t - t_event)) < 1e-9
    apogee_row = int(np.argmin(np.abs(t - hpr_flight.events["apogee"])))
    assert s["altitude_m"][apogee_row] == pytest.approx(hpr_flight.summary["apogee_m"])
    assert np.all(np.isfinite(s["mach"]))
