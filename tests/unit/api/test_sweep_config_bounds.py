"""Sweep requests are checked point by point against the vehicle schema (api/sweep_config.py),
without a database: a grid value the vehicle file would refuse (a rail elevation of 1000°), a
non-finite value or a swept file reference is a 422 naming the value, not a campaign of flights
that fail or mean nothing."""

from __future__ import annotations

import json
import math

import pytest
from fastapi import HTTPException
from karman_testlib import REPO

from api.schemas import CampaignCreate
from api.sweep_config import sweep_config
from db.models import Vehicle
from db.settings import Settings

HPR = json.loads((REPO / "vehicles" / "hpr-example.json").read_text())
MOTOR = HPR["motor"]["file"]


def _row() -> Vehicle:
    return Vehicle(data=HPR, files={MOTOR: (REPO / "vehicles" / MOTOR).read_text()})


def _detail(*inputs: dict, weather: dict | None = None) -> list[dict]:
    sweep: dict = {"inputs": list(inputs)}
    if weather is not None:
        sweep["weather"] = weather
    req = CampaignCreate(kind="sweep", vehicle_id=1, sweep=sweep)
    with pytest.raises(HTTPException) as info:
        sweep_config(req, _row(), Settings())
    assert info.value.status_code == 422
    return info.value.detail


def test_a_grid_value_outside_the_vehicle_schema_is_refused_naming_it() -> None:
    (e,) = _detail({"target": "rail.elevation_deg", "values": [85, 1000]})
    assert e["loc"] == ["body", "sweep", "inputs", 0, "values", 1]
    assert "rail.elevation_deg" in e["msg"] and "<= 90" in e["msg"]


def test_every_bad_point_of_a_two_input_grid_is_named_once() -> None:
    errors = _detail(
        {"target": "rail.elevation_deg", "values": [80, 95]},
        {"target": "components.0.mass", "values": [1.0, 3e6]},  # lb, as the file
    )
    locs = sorted(tuple(e["loc"]) for e in errors)
    assert locs == [
        ("body", "sweep", "inputs", 0, "values", 1),
        ("body", "sweep", "inputs", 1, "values", 1),
    ]


def test_a_value_in_range_in_the_files_unit_passes() -> None:
    req = CampaignCreate(
        kind="sweep",
        vehicle_id=1,
        sweep={"inputs": [{"target": "rail.elevation_deg", "values": [80, 85, 90]}]},
    )
    config, planned, _ = sweep_config(req, _row(), Settings())
    assert planned == 3 and len(config["sweep"]["inputs"][0]["values"]) == 3


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, 1e309])
def test_non_finite_values_are_refused(value: float) -> None:
    (e,) = _detail({"target": "aero.cd_scale", "values": [1.0, value]})
    assert e["loc"] == ["body", "sweep", "inputs", 0, "values", 1]


@pytest.mark.parametrize("value", [1e4, -1.0])
def test_a_constant_wind_outside_its_range_is_refused(value: float) -> None:
    (e,) = _detail({"target": "weather.wind_speed_mps", "values": [1.0, value]})
    assert e["loc"] == ["body", "sweep", "inputs", 0, "values", 1]
    (e,) = _detail({"target": "aero.cd_scale", "values": [1.0]}, weather={"wind_speed_mps": value})
    assert e["loc"] == ["body", "sweep", "weather", "wind_speed_mps"]


def test_a_file_reference_cannot_be_swept() -> None:
    (e,) = _detail({"target": "motor.file", "values": ["/etc/passwd", "x.eng"]})
    assert e["loc"] == ["body", "sweep", "inputs", 0, "target"]
    assert "file" in e["msg"]
