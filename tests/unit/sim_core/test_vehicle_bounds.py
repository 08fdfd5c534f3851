"""Vehicle files: every number is finite and within a physical range, so a typing slip or a
probe (a point mass of 1e308 kg, a parachute lag of Infinity, ``"inf m"``) is refused naming the
field instead of flying a meaningless vehicle; in the service's confined mode the files a vehicle
names must be files inside its own folder."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
from karman_testlib import BASE_VEHICLE, REPO

from sim_core import VehicleError, load_vehicle, vehicle_from_dict
from sim_core.units import UnitError, to_si
from sim_core.validation import data_path


def _errors(data: dict, base: Path) -> dict[str, str]:
    with pytest.raises(VehicleError) as info:
        vehicle_from_dict(data, base_dir=base)
    return dict(info.value.errors)


def _with(**blocks) -> dict:
    data = copy.deepcopy(BASE_VEHICLE)
    data.update(copy.deepcopy(blocks))
    return data


CHUTE = {"name": "main", "cd_area": 1.0}


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        (_with(point_masses=[{"name": "lead", "mass": 1e308, "position": 0.5}]),
         "point_masses[0].mass", "<= 1000000"),
        (_with(parachutes=[{**CHUTE, "lag": math.inf}]), "parachutes[0].lag", "finite"),
        (_with(parachutes=[{**CHUTE, "lag": 61}]), "parachutes[0].lag", "<= 60"),
        (_with(parachutes=[{**CHUTE, "cd_area": 1e5}]), "parachutes[0].cd_area", "<= 10000"),
        (_with(parachutes=[{**CHUTE, "cd_area": math.nan}]), "parachutes[0].cd_area", "finite"),
        (_with(rail={"length": "inf m"}), "rail.length", "cannot read"),
        (_with(rail={"length": "1e309 m"}), "rail.length", "finite"),
        (_with(rail={"length": 1e4}), "rail.length", "<= 1000"),
        (_with(rail={"length": 5, "friction": math.nan}), "rail.friction", "finite"),
        (_with(site={"elevation": math.inf}), "site.elevation", "finite"),
        (_with(mission={"min_apogee_m": math.inf}), "mission.min_apogee_m", "finite"),
        (_with(mission={"min_apogee_m": 1e8}), "mission.min_apogee_m", "<= 10000000"),
        (_with(mission={"max_q_pa": 1e10}), "mission.max_q_pa", "<= 1000000000"),
        (_with(mission={"min_stability_cal": -math.inf}), "mission.min_stability_cal", "finite"),
        (_with(mission={"reliability": 1e-320}), "mission.reliability", ">= 0.5"),
        (_with(mission={"consumer_risk": 0.9}), "mission.consumer_risk", "<= 0.5"),
        (_with(mission={"landing_zone": {"radius_m": math.inf}}),
         "mission.landing_zone.radius_m", "finite"),
        (_with(mass_override={"mass": 8.0, "cg": 1.0, "ixx": 1e300, "iyy": 2.5}),
         "mass_override.ixx", "<= 1000000000000"),
        (_with(aerodynamics={"cd_scale": math.inf}), "aerodynamics.cd_scale", "finite"),
    ],
)  # fmt: skip
def test_non_finite_and_huge_values_are_refused_naming_the_field(
    data: dict, field: str, words: str, vehicle_dir: Path
) -> None:
    errors = _errors(data, vehicle_dir)
    assert field in errors, errors
    assert words in errors[field], errors[field]


def test_component_masses_and_lengths_have_upper_bounds(vehicle_dir: Path) -> None:
    data = copy.deepcopy(BASE_VEHICLE)
    data["components"][1]["mass"] = 2e6
    data["components"][1]["length"] = "2 km"
    errors = _errors(data, vehicle_dir)
    assert "<= 1000000" in errors["components[1] (body).mass"]
    assert "<= 1000" in errors["components[1] (body).length"]


def test_unit_strings_must_convert_to_finite_numbers() -> None:
    with pytest.raises(UnitError, match="finite"):
        to_si("1e309 m", "length")
    with pytest.raises(UnitError, match="finite"):
        to_si("1e308 mi", "length")  # finite number, infinite in metres
    with pytest.raises(UnitError):
        to_si("nan m", "length")
    assert to_si("12 in", "length") == pytest.approx(0.3048)


def test_liquid_engine_values_are_finite_and_bounded() -> None:
    data = json.loads((REPO / "vehicles" / "osu-karman.json").read_text())
    bad = copy.deepcopy(data)
    bad["engine"]["regulator"]["pressure"] = 1e12
    bad["engine"]["pressurant"]["temperature"] = math.inf
    bad["engine"]["oxidizer"]["viscosity"] = math.nan
    errors = _errors(bad, REPO / "vehicles")
    assert "<= 1000000000" in errors["engine.regulator.pressure"]
    assert "finite" in errors["engine.pressurant.temperature"]
    assert "finite" in errors["engine.oxidizer.viscosity"]


@pytest.mark.parametrize("name", ["hpr-example.json", "osu-karman.json"])
def test_shipped_vehicles_are_within_the_ranges(name: str) -> None:
    load_vehicle(REPO / "vehicles" / name)


@pytest.mark.parametrize(
    "path",
    sorted(
        p
        for folder in ("wind_tunnel", "rasaero")
        for p in data_path(folder).glob("*.json")
        if "components" in json.loads(p.read_text())
    ),
    ids=lambda p: p.name,
)
def test_validation_vehicles_are_within_the_ranges(path: Path) -> None:
    load_vehicle(path)


def test_confined_vehicles_read_only_files_inside_their_folder(tmp_path: Path) -> None:
    """The service's mode (``confine_files=True``): a motor or drag table named by an absolute
    path, ``..`` or a link out of the folder is refused like a missing file."""
    folder = tmp_path / "campaign"
    folder.mkdir()
    (folder / "constant.csv").write_text("time,thrust\n0,600\n3,600\n")
    (tmp_path / "outside.csv").write_text("time,thrust\n0,600\n3,600\n")
    (folder / "link.csv").symlink_to(tmp_path / "outside.csv")
    ok = vehicle_from_dict(copy.deepcopy(BASE_VEHICLE), base_dir=folder, confine_files=True)
    assert ok.thrust_curve is not None
    for name in (str(tmp_path / "outside.csv"), "../outside.csv", "link.csv", "missing.csv"):
        data = copy.deepcopy(BASE_VEHICLE)
        data["motor"]["file"] = name
        with pytest.raises(VehicleError) as info:
            vehicle_from_dict(data, base_dir=folder, confine_files=True)
        assert dict(info.value.errors)["motor.file"] == (
            f"{name!r} is not a file uploaded with the vehicle"
        )
        # unconfined (the local CLI), a user's own absolute path is read
    data = copy.deepcopy(BASE_VEHICLE)
    data["motor"]["file"] = str(tmp_path / "outside.csv")
    assert vehicle_from_dict(data, base_dir=folder).thrust_curve is not None
    data = copy.deepcopy(BASE_VEHICLE)
    data["aerodynamics"] = {"model": "tables", "cd_power_off": "/etc/passwd"}
    with pytest.raises(VehicleError) as info:
        vehicle_from_dict(data, base_dir=folder, confine_files=True)
    assert "not a file uploaded" in dict(info.value.errors)["aerodynamics.cd_power_off"]
