"""A campaign's flight_options are checked with the flight core's own rules when the request is
read (``api.schemas.FlightOptionsIn``): every bad value is a 422 whose detail names
``body.flight_options.<field>``, before any run is queued."""

from __future__ import annotations

import math

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from pydantic import ValidationError

from api.errors import install
from api.schemas import CampaignCreate
from sim_core import FlightOptions


def _request(raw: dict | None) -> CampaignCreate:
    return CampaignCreate.model_validate({"vehicle_id": 1, "flight_options": raw})


def _flight_options(raw: dict | None) -> dict:
    """The options a campaign config stores for ``raw``."""
    return _request(raw).flight_options_config()


def _locs(raw: dict) -> dict[str, str]:
    with pytest.raises(ValidationError) as info:
        _request(raw)
    out = {}
    for d in info.value.errors():
        assert d["loc"][:1] == ("flight_options",) and d["type"] == "value_error"
        out[d["loc"][1]] = d["msg"]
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


def test_the_answer_is_a_422_at_body_flight_options_field():
    app = FastAPI()
    install(app)

    @app.post("/campaigns")
    def create(req: CampaignCreate) -> dict:
        return req.flight_options_config()

    client = TestClient(app)
    body = {"vehicle_id": 1, "flight_options": {"max_step_s": 0, "warp": 9}}
    r = client.post("/campaigns", json=body)
    assert r.status_code == 422
    detail = {tuple(d["loc"]): d["msg"] for d in r.json()["detail"]}
    assert detail == {
        ("body", "flight_options", "max_step_s"): "must be > 0 (got 0)",
        ("body", "flight_options", "warp"): "unknown flight option",
    }
    good = {"vehicle_id": 1, "flight_options": {"cd_scale": 1, "parachutes": ["drogue"]}}
    assert client.post("/campaigns", json=good).json() == good["flight_options"]
