"""A campaign's flight_options are checked with the flight core's own rules: every bad value is a
422 whose detail names ``body.flight_options.<field>``, before any run is queued."""

from __future__ import annotations

import math

import pytest
from fastapi import HTTPException

from api.campaign_config import _flight_options
from sim_core import FlightOptions


def _locs(raw: dict) -> dict[str, str]:
    with pytest.raises(HTTPException) as info:
        _flight_options(raw)
    assert info.value.status_code == 422
    out = {}
    for d in info.value.detail:
        assert d["loc"][:2] == ["body", "flight_options"]
        out[d["loc"][2]] = d["msg"]
    return out


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("max_step_s", 0),
        ("max_step_s", -1),
        ("max_step_s", 0.0),
        ("min_step_s", 10.0),
        ("rtol", 1),
        ("rtol", -1.0),
        ("max_time_s", 1e308),
        ("cd_scale", -1e300),
        ("cd_scale", math.nan),
        ("cd_scale", math.inf),
        ("cd_scale", True),
        ("cd_scale", "1.0"),
        ("cd_scale", None),
        ("max_points", True),
        ("max_points", "10"),
        ("max_points", 5),
        ("max_points", 10.0),
        ("earth_rotation", 1),
        ("gravity", "flat"),
        ("parachutes", "drogue"),
        ("parachutes", [1]),
        ("max_steps", 0),
        ("max_steps", 2.5),
    ],
)
def test_a_bad_value_is_a_422_naming_the_field(name, value):
    assert name in _locs({name: value})


def test_zero_max_step_names_the_rule_and_the_value():
    assert _locs({"max_step_s": 0}) == {"max_step_s": "must be > 0 (got 0)"}


def test_unknown_options_and_bad_values_are_reported_together():
    locs = _locs({"warp": 9, "rtol": 2.0, "max_points": 3})
    assert set(locs) == {"warp", "rtol", "max_points"}
    assert locs["warp"] == "unknown flight option"


def test_a_min_step_above_the_default_max_step_is_refused_naming_min_step():
    assert set(_locs({"min_step_s": 3.0})) == {"min_step_s"}


@pytest.mark.parametrize(
    "raw",
    [
        {"max_step_s": 0.02},
        {"min_step_s": 0.5},
        {"parachutes": ["drogue"], "earth_rotation": False, "gravity": "constant"},
        {"max_points": 500, "max_time_s": 600, "cd_scale": 1},
        {"max_steps": 100_000, "parachutes": None},
    ],
)
def test_good_options_come_back_as_given_and_build_flight_options(raw):
    assert _flight_options(raw) == raw
    opts = dict(raw)
    if opts.get("parachutes") is not None:
        opts["parachutes"] = tuple(opts["parachutes"])
    FlightOptions(**opts)


def test_no_options_are_an_empty_dict():
    assert _flight_options(None) == {} and _flight_options({}) == {}
