"""One mission block: the vehicle schema's ``Mission`` is the campaign's success criteria
(``MissionCriteria``), with one landing zone and one default minimum apogee (the Kármán line,
above mean sea level) whichever way the block arrives — in a vehicle, as a dict, stored by the
service and read back, or absent."""

from __future__ import annotations

import pytest
from karman_testlib import REPO

from sim_core import load_vehicle
from sim_core.montecarlo import mission_criteria
from sim_core.qualify import risk
from sim_core.qualify.risk import MissionCriteria, Requirement, evaluate_success
from sim_core.vehicle import schema

GOOD = {"apogee_m": 90_000.0, "apogee_msl_m": 91_000.0, "engine_fault": None}


def test_the_criteria_are_the_schema_model() -> None:
    assert MissionCriteria is schema.Mission
    assert risk.LandingZone is schema.LandingZone
    assert risk.KARMAN_LINE_M == schema.KARMAN_LINE_M == 100_000.0


@pytest.mark.parametrize("mission", [None, {}, {"apogee_reference": "msl"}])
def test_one_default_apogee_with_or_without_a_block(make_vehicle, mission) -> None:
    vehicle = make_vehicle() if mission is None else make_vehicle(mission=mission)
    for criteria in (
        mission_criteria(vehicle),
        MissionCriteria.from_mission(mission),
        MissionCriteria(),
    ):
        assert criteria.min_apogee_m == 100_000.0 and criteria.apogee_reference == "msl"
    assert evaluate_success(GOOD, mission_criteria(vehicle)).reasons == ("apogee_short",)


def test_null_switches_the_apogee_check_off_in_every_path(make_vehicle) -> None:
    vehicle = make_vehicle(mission={"min_apogee_m": None})
    stored = vehicle.mission.model_dump()  # what the service keeps as a campaign's criteria
    for criteria in (mission_criteria(vehicle), MissionCriteria.from_mission(stored)):
        assert criteria.min_apogee_m is None
        assert evaluate_success(GOOD, criteria).success
    assert Requirement.from_mission(stored) == Requirement()


@pytest.mark.parametrize("name", ["hpr-example.json", "osu-karman.json"])
def test_the_shipped_missions_read_back_the_same(name: str) -> None:
    vehicle = load_vehicle(REPO / "vehicles" / name)
    criteria = mission_criteria(vehicle)
    assert MissionCriteria.from_mission(vehicle.mission.model_dump()) == criteria
    assert MissionCriteria.from_mission(vehicle.mission.model_dump(exclude_none=True)) == criteria


def test_the_shipped_missions_keep_their_limits() -> None:
    hpr = mission_criteria(load_vehicle(REPO / "vehicles" / "hpr-example.json"))
    assert hpr.min_apogee_m == pytest.approx(8000 * 0.3048) and hpr.apogee_reference == "ground"
    assert hpr.min_stability_cal == 1.0 and hpr.landing_zone.radius_m == pytest.approx(3218.688)
    osu = mission_criteria(load_vehicle(REPO / "vehicles" / "osu-karman.json"))
    assert osu.min_apogee_m == 100_000.0 and osu.apogee_reference == "msl"
    assert Requirement.from_mission(osu) == Requirement(0.95, 0.10)


def test_a_block_given_as_a_dict_is_checked_by_the_schema() -> None:
    with pytest.raises(ValueError, match="mission.min_apogee_m"):
        MissionCriteria.from_mission({"min_apogee_m": "130 kPa"})  # a pressure, not a length
    with pytest.raises(ValueError, match="mission.requirement"):
        Requirement.from_mission({"requirement": "esa"})
    zone = MissionCriteria.from_mission({"landing_zone": {"radius_m": "2 mi"}}).landing_zone
    assert (zone.east_m, zone.north_m, zone.radius_m) == (0.0, 0.0, pytest.approx(3218.688))
    assert MissionCriteria.from_mission({"max_q": 1.0, "name": "x"}, strict=False) == (
        MissionCriteria()
    )
