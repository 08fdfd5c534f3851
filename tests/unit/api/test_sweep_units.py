"""A sweep's weather values given in another unit are stored with the factor of the project's
one unit table (sim_core/units.py): a knot is 1852/3600 m/s exactly (it was 0.514444 here), a
radian 180/π degrees."""

from __future__ import annotations

import json
import math

from karman_testlib import REPO

from api.schemas import CampaignCreate
from api.sweep_config import sweep_config
from db.models import Vehicle
from db.settings import Settings

HPR = json.loads((REPO / "vehicles" / "hpr-example.json").read_text())
MOTOR = HPR["motor"]["file"]


def _stored(entry: dict) -> list[float]:
    req = CampaignCreate(kind="sweep", vehicle_id=1, sweep={"inputs": [entry]})
    row = Vehicle(data=HPR, files={MOTOR: (REPO / "vehicles" / MOTOR).read_text()})
    config, _, _ = sweep_config(req, row, Settings())
    return config["sweep"]["inputs"][0]["values"]


def test_wind_speeds_in_knots_and_miles_per_hour_are_converted_exactly() -> None:
    knots = _stored({"target": "weather.wind_speed_mps", "values": [0, 10], "units": "kt"})
    assert knots == [0.0, 10 * 1852 / 3600]
    mph = _stored({"target": "weather.wind_speed_mps", "values": [10], "units": "mph"})
    assert mph == [10 * 0.44704]


def test_wind_directions_in_radians_are_stored_in_degrees() -> None:
    (deg,) = _stored({"target": "weather.wind_from_deg", "values": [math.pi / 2], "units": "rad"})
    assert math.isclose(deg, 90.0, rel_tol=1e-15)
    assert _stored({"target": "weather.wind_from_deg", "values": [45]}) == [45.0]
