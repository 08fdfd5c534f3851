"""Dispersed runs: reproducible alone, failures recorded as outcomes."""

from __future__ import annotations

import json

import pytest
from karman_testlib import REPO

from sim_core.montecarlo import default_spec, run_flight
from sim_core.qualify.spec import Dispersion, DispersionSpec

HPR = REPO / "vehicles" / "hpr-example.json"


@pytest.fixture(scope="module")
def hpr_dict():
    return json.loads(HPR.read_text())


def test_a_run_reflown_alone_gives_the_same_result(hpr_dict):
    spec = default_spec(hpr_dict, weather={})
    a = run_flight(hpr_dict, str(HPR.parent), spec, 7, 5)
    b = run_flight(hpr_dict, str(HPR.parent), spec.to_dict(), 7, 5)
    c = run_flight(hpr_dict, str(HPR.parent), spec, 7, 5, inputs=a.inputs)
    assert a.status == "ok"
    assert a.summary == b.summary == c.summary
    assert a.inputs["weather_seed"] is not None


def test_run_zero_is_the_nominal_flight(hpr_dict):
    from sim_core import fly, load_vehicle

    nominal = run_flight(hpr_dict, str(HPR.parent), default_spec(hpr_dict, weather={}), 7, 0)
    assert nominal.summary == fly(load_vehicle(HPR)).summary


def test_different_runs_get_different_inputs(hpr_dict):
    spec = default_spec(hpr_dict)
    a = run_flight(hpr_dict, str(HPR.parent), spec, 7, 1)
    b = run_flight(hpr_dict, str(HPR.parent), spec, 7, 2)
    assert a.inputs["multipliers"] != b.inputs["multipliers"]
    assert a.summary["apogee_m"] != b.summary["apogee_m"]


def test_a_dispersion_that_breaks_the_vehicle_is_a_recorded_failure(hpr_dict):
    # Fin span dispersed so far that it goes negative: the run fails, the campaign does not.
    spec = DispersionSpec(
        (
            Dispersion(
                target="components.fins.span",
                distribution="uniform",
                low=-1.0,
                high=-0.9,
                units="m",
                name="span",
            ),
        )
    )
    out = run_flight(hpr_dict, str(HPR.parent), spec, 1, 1)
    assert not out.outcome and out.reasons == ("sim_error",)
    assert "span" in out.status and out.summary is None


def test_ballistic_scenario_flies_without_parachutes(hpr_dict):
    spec = DispersionSpec(
        (
            Dispersion(
                target="recovery.scenario",
                distribution="categorical",
                categories=(("ballistic", 1.0),),
                name="recovery",
            ),
        )
    )
    out = run_flight(hpr_dict, str(HPR.parent), spec, 1, 1)
    assert out.summary["landing_speed_mps"] > 50.0
