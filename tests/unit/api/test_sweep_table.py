"""The sweep table's units of the swept inputs and its CSV form (api/sweep.py), without a
database: the units the dashboard labels its axes with, and one CSV line per grid point."""

from __future__ import annotations

import csv
import io
import json

import pytest
from karman_testlib import REPO

from api.sweep import input_units, outputs, table_csv

HPR = json.loads((REPO / "vehicles" / "hpr-example.json").read_text())


@pytest.mark.parametrize(
    ("inp", "unit", "given_unit"),
    [
        ({"target": "weather.wind_speed_mps", "values": [2.2352], "units": "mph"}, "m/s", "mph"),
        ({"target": "weather.wind_speed_mps", "values": [5.0]}, "m/s", "m/s"),
        ({"target": "weather.wind_from_deg", "values": [90.0]}, "deg", "deg"),
        ({"target": "aero.cd_scale", "values": [0.9]}, "×", "×"),
        ({"target": "aero.cp_shift_cal", "values": [0.5]}, "cal", "cal"),
        ({"target": "mass.cg_shift_m", "values": [0.01], "units": "in"}, "m", "in"),
        ({"target": "rail.elevation_deg", "values": [1.48]}, "rad", "deg"),
        ({"target": "components.0.length", "values": [0.5588]}, "m", "in"),
        ({"target": "site.elevation", "values": [1401.0]}, "SI", "SI"),
    ],
)
def test_each_input_names_the_unit_of_its_values_and_of_the_values_as_given(
    inp: dict, unit: str, given_unit: str
) -> None:
    got = input_units(inp, HPR)
    assert (got["unit"], got["given_unit"], got["categorical"]) == (unit, given_unit, False)


def test_categories_have_no_unit_and_unknown_paths_do_not_raise() -> None:
    scenario = {"target": "recovery.scenario", "values": ["normal", "ballistic"]}
    assert input_units(scenario, HPR) == {"unit": "", "given_unit": "", "categorical": True}
    assert input_units({"target": "no.such_m", "values": [1.0]}, HPR)["unit"] == "m"
    assert input_units({"target": "no.such", "values": [1.0]}, None)["unit"] == "SI"


def test_the_csv_has_a_line_per_grid_point_with_values_as_given_and_as_flown() -> None:
    values = {k: None for k in outputs()}
    table = {
        "inputs": [
            {"target": "weather.wind_speed_mps", "unit": "m/s", "given_unit": "mph"},
            {"target": "recovery.scenario", "unit": "", "given_unit": ""},
        ],
        "outputs": list(outputs()),
        "rows": [
            {
                "index": 0,
                "run_id": 7,
                "status": "done",
                "outcome": "failure",
                "reasons": ["apogee_short", "unstable"],
                "error": None,
                "given": {"weather.wind_speed_mps": 10, "recovery.scenario": "normal"},
                "values": {"weather.wind_speed_mps": 4.4704, "recovery.scenario": "normal"},
                "outputs": {**values, "apogee_m": 3384.0},
            },
            {
                "index": 1,
                "run_id": None,
                "status": "planned",
                "outcome": None,
                "reasons": None,
                "error": None,
                "given": {"weather.wind_speed_mps": 10, "recovery.scenario": "ballistic"},
                "values": {"weather.wind_speed_mps": 4.4704, "recovery.scenario": "ballistic"},
                "outputs": values,
            },
        ],
    }
    lines = list(csv.DictReader(io.StringIO(table_csv(table))))
    assert len(lines) == 2
    first = lines[0]
    assert first["weather.wind_speed_mps [mph]"] == "10"
    assert first["weather.wind_speed_mps.si [m/s]"] == "4.4704"
    assert first["recovery.scenario"] == "normal"
    assert first["reasons"] == "apogee_short;unstable"
    assert first["apogee_m"] == "3384.0" and first["landing_range_m"] == ""
    assert lines[1]["run_id"] == "" and lines[1]["status"] == "planned"
