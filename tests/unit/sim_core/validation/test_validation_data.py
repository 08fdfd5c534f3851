"""The validation data ship inside the package (sim_core/validation/data/): found through
``data_path`` whatever the working folder, and self-contained, so the comparisons run from an
installed package with no repository around it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from karman_testlib import REPO

from sim_core.validation import data_path

PACKAGE_DATA = REPO / "sim_core" / "validation" / "data"


def test_data_path_finds_the_data_sets_inside_the_package_from_any_folder(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    path = data_path("wind_tunnel/arcas_robin.json")
    assert path.is_absolute() and path.is_file()
    assert path.is_relative_to(REPO / "sim_core" / "validation" / "data")
    assert data_path("rasaero").is_dir()


def test_data_path_names_the_data_folder_for_a_missing_data_set():
    with pytest.raises(FileNotFoundError, match="no validation data 'wind_tunnel/nope.json' in"):
        data_path("wind_tunnel/nope.json")


@pytest.mark.parametrize(
    "path",
    sorted(p for p in PACKAGE_DATA.rglob("*.json") if "components" in json.loads(p.read_text())),
    ids=lambda p: p.name,
)
def test_validation_vehicles_name_only_files_of_the_package_data(path):
    """Every file a validation vehicle names (motor, imported tables) lies inside the package
    data, so an installed package has it."""
    raw = json.loads(path.read_text())
    aero = raw.get("aerodynamics") or {}
    tables = [aero[k] for k in ("cd_power_off", "cd_power_on", "rasaero_csv") if aero.get(k)]
    named = [raw["motor"]["file"], *tables]
    for name in named:
        target = (path.parent / name).resolve()
        assert target.is_file() and target.is_relative_to(PACKAGE_DATA.resolve()), name


def test_the_placeholder_motor_is_the_reference_library_s_motor():
    shipped = data_path("motors/Cesaroni_M1670.eng").read_bytes()
    assert shipped == (REPO / "vehicles" / "motors" / "Cesaroni_M1670.eng").read_bytes()


def test_an_aero_only_vehicle_takes_its_placeholder_motor_from_the_package_data():
    from sim_core.validation.wind_tunnel import aero_only_vehicle

    components = [{"type": "nose", "shape": "ogive", "length": 0.5, "diameter": 0.1, "mass": 0}]
    vehicle = aero_only_vehicle("nose", components, 0.5)
    assert vehicle.reference_diameter_m == pytest.approx(0.1)
    assert Path(vehicle.motor.file) == data_path("motors/Cesaroni_M1670.eng")
