"""Qualification inputs are finite and meaningful: a requirement of reliability 1e-320 or a
mission apogee of Infinity would give a verdict that means nothing, a dispersion of sigma NaN a
campaign of NaN flights. Each is refused where it is parsed, naming the field."""

from __future__ import annotations

import math

import pytest

from sim_core.qualify.risk import (
    CONSUMER_RISK_RANGE,
    RELIABILITY_RANGE,
    MissionCriteria,
    Requirement,
)
from sim_core.qualify.spec import Dispersion, DispersionSpec


def test_the_ranges_are_named_constants() -> None:
    assert RELIABILITY_RANGE == (0.5, 0.99999)
    assert CONSUMER_RISK_RANGE == (1e-4, 0.5)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"reliability": 1e-320}, "reliability"),
        ({"reliability": 0.4}, "reliability"),
        ({"reliability": 0.999999}, "reliability"),
        ({"reliability": math.nan}, "reliability"),
        ({"consumer_risk": 0.6}, "consumer_risk"),
        ({"consumer_risk": 1e-5}, "consumer_risk"),
        ({"consumer_risk": math.inf}, "consumer_risk"),
    ],
)
def test_requirement_outside_its_range_is_refused(kwargs: dict, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        Requirement(**kwargs)
    with pytest.raises(ValueError, match=words):
        Requirement.from_mission(kwargs)


def test_requirement_at_the_ends_of_its_range_is_accepted() -> None:
    Requirement(RELIABILITY_RANGE[0], CONSUMER_RISK_RANGE[1])
    Requirement(RELIABILITY_RANGE[1], CONSUMER_RISK_RANGE[0])
    Requirement.nasa()


@pytest.mark.parametrize(
    ("mission", "field"),
    [
        ({"min_apogee_m": math.inf}, "min_apogee_m"),
        ({"min_apogee_m": "1e309 m"}, "min_apogee_m"),
        ({"min_apogee_m": 1e8}, "min_apogee_m"),
        ({"min_apogee_m": -5.0}, "min_apogee_m"),
        ({"max_q_pa": math.nan}, "max_q_pa"),
        ({"max_q_pa": 0.0}, "max_q_pa"),
        ({"min_stability_cal": -math.inf}, "min_stability_cal"),
        ({"landing_zone": {"east_m": 0, "north_m": 0, "radius_m": math.inf}}, "landing_zone"),
        ({"landing_zone": {"east_m": math.nan, "north_m": 0, "radius_m": 10}}, "landing_zone"),
        ({"landing_zone": {"east_m": 0, "north_m": 0, "radius_m": 0}}, "landing_zone"),
    ],
)
def test_mission_criteria_outside_their_range_are_refused(mission: dict, field: str) -> None:
    for strict in (True, False):
        with pytest.raises(ValueError, match=f"mission.{field}"):
            MissionCriteria.from_mission(mission, strict=strict)


def test_mission_criteria_in_range_parse_as_before() -> None:
    c = MissionCriteria.from_mission({"min_apogee_m": "30 km", "max_q_pa": 1.5e5})
    assert c.min_apogee_m == 30_000.0 and c.max_q_pa == 1.5e5
    assert MissionCriteria.from_mission({"min_apogee_m": None}).min_apogee_m is None


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ({"target": "aero.cd_scale", "sigma": math.nan}, "sigma"),
        ({"target": "aero.cd_scale", "sigma": math.inf}, "sigma"),
        ({"target": "aero.cd_scale", "sigma": 1e309}, "sigma"),
        ({"target": "aero.cd_scale", "sigma": 0.1, "mean": math.nan}, "mean"),
        ({"target": "aero.cd_scale", "sigma": 0.1, "mean": -math.inf}, "mean"),
        ({"target": "aero.cd_scale", "distribution": "uniform", "low": -math.inf, "high": 1},
         "low"),
        ({"target": "aero.cd_scale", "distribution": "uniform", "low": 0, "high": math.nan},
         "high"),
        ({"target": "aero.cd_scale", "distribution": "triangular", "low": 0, "high": 1,
          "peak": math.nan}, "peak"),
        ({"target": "aero.cd_scale", "distribution": "truncnorm", "sigma": 1, "low": math.nan},
         "low"),
        ({"target": "aero.cd_scale", "sigma": "0.1"}, "sigma"),
        ({"target": "aero.cd_scale", "sigma": True}, "sigma"),
        ({"target": "recovery.scenario", "distribution": "categorical",
          "categories": {"ballistic": math.nan}}, "categorical"),
        ({"target": "recovery.scenario", "distribution": "categorical",
          "categories": {"ballistic": 0.7, "drogue_only": 0.7}}, "categorical"),
        ({"target": "x" * 300, "sigma": 1}, "target"),
        ({"target": "aero.cd_scale", "sigma": 1, "name": "n" * 300}, "name"),
        ({"target": "aero.cd_scale", "sigma": 1, "name": 5}, "name"),
        ({"target": "aero.cd_scale", "sigma": 1, "units": 5}, "units"),
        ({"target": "rail.tilt", "distribution": "rail_tilt", "sigma": 1,
          "nominal_elevation_deg": math.inf}, "nominal_elevation_deg"),
        ({"target": "aero.cd_scale", "sigma": 1, "extra": 1}, "unknown key"),
    ],
)  # fmt: skip
def test_dispersion_parameters_must_be_finite_and_meaningful(entry: dict, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        Dispersion.from_dict(entry)


@pytest.mark.parametrize(
    ("weather", "words"),
    [
        ({"sight": "x"}, "unknown"),
        ({"wind_speed_mps": math.inf}, "wind_speed_mps"),
        ({"wind_speed_mps": -1}, "wind_speed_mps"),
        ({"wind_speed_mps": 1e4}, "wind_speed_mps"),
        ({"wind_speed_mps": 5, "wind_from_deg": math.nan}, "wind_from_deg"),
        ({"wind_from_deg": 90}, "wind_speed_mps"),
        ({"wind_speed_mps": 5, "site": "spaceport_america_december"}, "constant wind"),
        ({"site": "a", "profiles": ["b.csv"]}, "site or profiles"),
        ({"site": 5}, "site"),
        ({"profiles": [5]}, "profiles"),
        ({"start_time": "not a time", "profiles": ["b.csv"]}, "start_time"),
        ({"window": {"start": "2021-12-01T08:00"}}, "window"),
        ({"window": {"start": "2021-12-01T16:00", "end": "2021-12-01T08:00"}}, "window"),
    ],
)
def test_weather_options_are_checked_when_the_spec_is_read(weather: dict, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        DispersionSpec.from_dict({"dispersions": [], "weather": weather})


def test_valid_weather_options_still_read() -> None:
    for weather in (
        {},
        {"site": "spaceport_america_december"},
        {"profiles": ["a.csv"], "start_time": "2021-12-01T08:00"},
        {"wind_speed_mps": 5.0, "wind_from_deg": 270.0},
        {"site": "x.json", "window": {"start": "2021-12-01T08:00", "end": "2021-12-01T16:00"}},
    ):
        assert DispersionSpec.from_dict({"weather": weather}).weather == weather
