"""FlightOptions checks its fields when built: a bad value is a FlightOptionsError naming the field
(VehicleError style), never a flight that hangs or silently flies nonsense."""

from __future__ import annotations

import dataclasses
import math

import pytest

from sim_core import FlightOptions, FlightOptionsError

BAD = [
    ("max_step_s", 0.0),
    ("max_step_s", -1.0),
    ("max_step_s", math.nan),
    ("max_step_s", math.inf),
    ("max_step_s", float("1e309")),  # overflows to inf when parsed
    ("max_step_s", 3600.0),
    ("min_step_s", 0.0),
    ("min_step_s", -1e-10),
    ("min_step_s", 5.0),  # not below max_step_s (2 s)
    ("rtol", -1.0),
    ("rtol", 0.0),
    ("rtol", 1.0),
    ("rtol", math.nan),
    ("atol_pos", 0.0),
    ("atol_vel", -1e-4),
    ("atol_att", math.inf),
    ("atol_rate", math.nan),
    ("atol_engine", 0.0),
    ("event_tol_s", 0.0),
    ("max_time_s", 0.0),
    ("max_time_s", -5.0),
    ("max_time_s", 1e308),
    ("cd_scale", -1e300),
    ("cd_scale", 0.0),
    ("cna_scale", 1e3),
    ("cp_shift_m", math.nan),
    ("cg_shift_m", 1e4),
    ("rail_elevation_offset_deg", 95.0),
    ("rail_heading_offset_deg", -400.0),
    ("descent_cda_m2", -1.0),
    ("descent_cda_m2", 1e5),
    ("max_points", True),
    ("max_points", "10"),
    ("max_points", 5),
    ("max_points", 10.0),
    ("max_points", 200_000),
    ("gravity", "flat"),
    ("parachutes", "drogue"),
    ("parachutes", ("drogue", 3)),
    ("earth_rotation", 1),
    ("max_steps", 0),
    ("max_steps", 1.5),
    ("max_steps", True),
    ("max_rhs_evals", -6),
    ("cd_scale", "1.0"),
    ("rtol", True),
]


@pytest.mark.parametrize(("name", "value"), BAD, ids=[f"{n}={v!r}" for n, v in BAD])
def test_a_bad_value_raises_naming_the_field(name, value):
    with pytest.raises(FlightOptionsError) as info:
        FlightOptions(**{name: value})
    fields = [f for f, _ in info.value.errors]
    assert name in fields
    assert isinstance(info.value, ValueError)
    assert f"{name}: " in str(info.value)


def test_the_message_reads_like_a_vehicle_error():
    with pytest.raises(FlightOptionsError) as info:
        FlightOptions(max_step_s=0)
    assert info.value.errors == [("max_step_s", "must be > 0 (got 0)")]
    assert "max_step_s: must be > 0 (got 0)" in str(info.value)


def test_every_bad_field_is_reported_at_once():
    with pytest.raises(FlightOptionsError) as info:
        FlightOptions(rtol=2.0, cd_scale=-1.0, max_points=3)
    assert {f for f, _ in info.value.errors} == {"rtol", "cd_scale", "max_points"}


def test_replace_checks_too():
    with pytest.raises(FlightOptionsError):
        dataclasses.replace(FlightOptions(), max_step_s=-1.0)


def test_a_min_step_not_below_the_max_step_is_refused_naming_min_step():
    with pytest.raises(FlightOptionsError) as info:
        FlightOptions(max_step_s=0.01, min_step_s=0.01)
    assert [f for f, _ in info.value.errors] == ["min_step_s"]


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"cd_scale": 2.0},
        {"parachutes": ("drogue",)},
        {"parachutes": ()},
        {"parachutes": ["drogue", "main"]},
        {"earth_rotation": False, "gravity": "constant"},
        {"max_step_s": 0.02},  # the integration tests' slow flights
        {"min_step_s": 0.5},  # the integration tests' failing flights
        {"max_time_s": 1e5, "max_points": 100_000},
        {"max_points": 10},
        {"rail_elevation_offset_deg": -3.0, "rail_heading_offset_deg": 179.9},
        {"cp_shift_m": -0.05, "cg_shift_m": 0.0127, "cna_scale": 0.95, "descent_cda_m2": 0.1},
        {"max_steps": 10, "max_rhs_evals": 60},
        {"max_step_s": 1, "max_time_s": 600, "cd_scale": 1},  # JSON integers for floats
    ],
)
def test_defaults_and_the_shipped_combinations_are_accepted(kwargs):
    FlightOptions(**kwargs)


def test_scaled_tolerances_of_the_shipped_factors_are_accepted():
    for factor in (0.01, 1e-3):
        FlightOptions().scaled_tolerance(factor)
    FlightOptions(earth_rotation=False, gravity="inverse_square").scaled_tolerance(1e-3)


def test_the_work_budget_grows_with_the_time_limit_and_an_explicit_one_wins():
    short = FlightOptions(max_time_s=100.0).work_budget()
    long = FlightOptions(max_time_s=10_000.0).work_budget()
    assert short[0] < long[0] and short[1] < long[1]
    assert FlightOptions(max_steps=10, max_rhs_evals=99).work_budget() == (10, 99)
