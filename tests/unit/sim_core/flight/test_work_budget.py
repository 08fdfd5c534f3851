"""The compiled flight always ends: a work budget (steps, right-hand-side evaluations) and a
minimum step stop flights that make no progress, with an error outcome naming the time — even
when the integrator is handed numbers FlightOptions would refuse."""

from __future__ import annotations

import json
import math
import re

import pytest
from karman_testlib import REPO

from sim_core import FlightOptions, FlightOptionsError, fly, load_vehicle
from sim_core.flight import layout as L
from sim_core.flight.simulate import prepare, run
from sim_core.flight.summary import build_result
from sim_core.montecarlo import default_spec, run_flight

HPR = REPO / "vehicles" / "hpr-example.json"
TIME = r"at t = -?\d+\.\d{3} s"


@pytest.fixture(scope="module")
def hpr():
    return load_vehicle(HPR)


def _fly_prepared(vehicle, options=None, **par):
    """Fly with parameter-vector entries overwritten (bypassing FlightOptions' checks)."""
    opt = options or FlightOptions()
    prep = prepare(vehicle, None, opt)
    for name, value in par.items():
        prep.par[getattr(L, name)] = value
    raw = run(prep)
    return raw, build_result(vehicle, prep, raw, opt.max_points)


@pytest.mark.parametrize("value", [0.0, -1.0])
def test_a_max_step_of_zero_or_less_is_refused_by_the_options(value):
    with pytest.raises(FlightOptionsError) as info:
        FlightOptions(max_step_s=value)
    assert [f for f, _ in info.value.errors] == ["max_step_s"]


@pytest.mark.parametrize("value", [0.0, -1.0, -1e-9])
def test_the_compiled_loop_ends_a_flight_with_a_max_step_of_zero_or_less(hpr, value):
    raw, result = _fly_prepared(hpr, P_HMAX=value)
    assert raw["status"] == L.ERR_STEP
    assert result.status == "step size underflow"
    assert re.fullmatch(f"step size underflow {TIME}", result.error)
    assert raw["steps"] == 0


def test_a_zero_max_step_is_an_underflow_even_with_a_zero_min_step(hpr):
    raw, result = _fly_prepared(hpr, P_HMAX=0.0, P_HMIN=0.0)
    assert result.status == "step size underflow" and raw["steps"] == 0


def test_the_compiled_loop_keeps_to_the_budget_in_par(hpr):
    raw, result = _fly_prepared(hpr, P_MAX_STEPS=50.0)
    assert result.status == "work budget exhausted"
    assert raw["steps"] + raw["rejected"] == 50
    assert result.error.startswith("work budget exhausted at t = ")
    # A budget that is not a positive finite number falls back to the hard ceiling; the other
    # budget still holds.
    raw, result = _fly_prepared(hpr, P_MAX_STEPS=math.nan, P_MAX_RHS=120.0)
    assert result.status == "work budget exhausted" and raw["rhs_evals"] <= 120
    raw, result = _fly_prepared(hpr, P_MAX_STEPS=50.0, P_MAX_RHS=-1.0)
    assert result.status == "work budget exhausted" and raw["steps"] + raw["rejected"] == 50


def test_a_tiny_step_budget_ends_the_flight_early_with_the_time(hpr):
    result = fly(hpr, options=FlightOptions(max_steps=10))
    assert not result.ok and result.status == "work budget exhausted"
    assert result.stats["steps"] + result.stats["rejected_steps"] <= 10
    assert re.match(f"work budget exhausted {TIME} after 10 steps", result.error)
    assert f"integration stopped: {result.error}" in result.summary["warnings"]
    # The records end at the stop time.
    t_stop = float(re.search(r"t = (\S+) s", result.error).group(1))
    assert math.isclose(result.series["time_s"][-1], t_stop, abs_tol=5e-4)
    assert 0.0 < t_stop < 5.0


def test_a_tiny_rhs_budget_ends_the_flight_too(hpr):
    result = fly(hpr, options=FlightOptions(max_rhs_evals=60))
    assert result.status == "work budget exhausted"
    assert result.stats["rhs_evaluations"] <= 60


def test_a_descent_that_outlasts_the_budget_ends_as_an_error(make_vehicle):
    # A 500 m² parachute at apogee: the descent takes hours, the 100 000 s time limit never
    # comes into it, the step budget does.
    v = make_vehicle(parachutes=[{"name": "huge", "cd_area": 500.0, "trigger": "apogee"}])
    budget = 400
    result = fly(v, options=FlightOptions(max_time_s=1e5, max_steps=budget))
    assert result.status == "work budget exhausted"
    assert "apogee" in result.events and "impact" not in result.events
    assert result.stats["steps"] + result.stats["rejected_steps"] <= budget


def test_a_nan_time_limit_still_ends_on_the_budget(make_vehicle):
    # A NaN time limit never compares true; the budget ends the slow descent instead.
    v = make_vehicle(parachutes=[{"name": "huge", "cd_area": 500.0, "trigger": "apogee"}])
    raw, result = _fly_prepared(v, FlightOptions(max_steps=400), P_TMAX=math.nan)
    assert result.status == "work budget exhausted"
    assert raw["steps"] + raw["rejected"] <= 400


def test_an_accepted_step_shorter_than_the_min_step_is_an_underflow(hpr):
    # The first step (1 ms) meets the tolerance easily but is shorter than min_step_s.
    result = fly(hpr, options=FlightOptions(min_step_s=0.5))
    assert result.status == "step size underflow"
    assert result.stats["steps"] == 0 and result.stats["rejected_steps"] == 0
    assert result.error == "step size underflow at t = 0.000 s"
    # Handed directly to the compiled loop: the same.
    raw, result = _fly_prepared(hpr, P_HMIN=0.01)
    assert raw["status"] == L.ERR_STEP and raw["steps"] == 0


def test_a_max_step_below_the_min_step_is_an_underflow_in_the_compiled_loop(hpr):
    raw, result = _fly_prepared(hpr, P_HMAX=1e-4, P_HMIN=1e-3)
    assert result.status == "step size underflow" and raw["steps"] == 0


def test_normal_flights_are_far_inside_the_default_budget(hpr):
    opt = FlightOptions()
    steps, rhs = opt.work_budget()
    result = fly(hpr, options=opt)
    assert result.ok and result.error is None
    assert 20 * (result.stats["steps"] + result.stats["rejected_steps"]) < steps
    assert 20 * result.stats["rhs_evaluations"] < rhs


@pytest.mark.parametrize(
    ("options", "pattern"),
    [
        (FlightOptions(max_steps=10), f"work budget exhausted {TIME} after 10 steps"),
        (FlightOptions(min_step_s=0.5), f"step size underflow {TIME}"),
    ],
)
def test_a_campaign_run_that_stops_is_an_error_outcome_with_the_reason(options, pattern):
    hpr_dict = json.loads(HPR.read_text())
    spec = default_spec(hpr_dict, weather=None)
    out = run_flight(hpr_dict, str(HPR.parent), spec, 3, 1, options=options)
    assert not out.outcome and out.reasons == ("sim_error",)
    assert re.match(pattern, out.error) and out.status == out.error
    assert out.summary is not None
    assert out.to_dict()["error"] == out.error


def test_a_dispersed_multiplier_outside_the_option_bounds_is_an_error_outcome():
    hpr_dict = json.loads(HPR.read_text())
    out = run_flight(
        hpr_dict,
        str(HPR.parent),
        default_spec(hpr_dict, weather=None),
        3,
        1,
        inputs={
            "index": 1,
            "seed": {},
            "values": {},
            "multipliers": {"aero.cd_scale": -0.5},
            "weather_seed": None,
        },
    )
    assert not out.outcome and out.reasons == ("sim_error",)
    assert "cd_scale: must be > 0 (got -0.5)" in out.error


def test_the_compiled_flight_releases_the_gil():
    # A worker's heartbeat thread must keep running while a (long) flight is in the loop.
    from sim_core.flight.integrate import fly_compiled

    assert fly_compiled.targetoptions.get("nogil") is True
