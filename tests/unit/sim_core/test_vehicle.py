"""Vehicle files: bad input is rejected with a message naming the field and value."""

from __future__ import annotations

import copy
import json

import pytest
from karman_testlib import BASE_VEHICLE, REPO

from sim_core import VehicleError, load_vehicle, vehicle_from_dict
from sim_core.flight.mass import liftoff_mass_properties


def _with(path: str, value):
    """BASE_VEHICLE with the dotted ``path`` set to ``value`` (DELETE removes it)."""
    data = copy.deepcopy(BASE_VEHICLE)
    node = data
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    if value is DELETE:
        del node[int(last) if last.isdigit() else last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return data


DELETE = object()

BAD_INPUTS = [
    # (what is wrong, change, field named in the message, words in the message)
    ("missing rail", ("rail", DELETE), "rail", "required"),
    ("missing fin span", ("components.2.span", DELETE), "components[2] (fins).span", "required"),
    ("wrong type", ("components.1.length", [1, 2]), "components[1] (body).length", "number"),
    (
        "text that is not a number",
        ("components.1.length", "long"),
        "components[1] (body).length",
        "cannot read",
    ),
    ("negative length", ("components.1.length", -0.3), "components[1] (body).length", "> 0"),
    ("negative mass", ("components.0.mass", -1.0), "components[0] (nose).mass", ">= 0"),
    ("zero-span fins", ("components.2.span", 0), "components[2] (fins).span", "> 0"),
    (
        "wrong unit dimension",
        ("components.1.diameter", "4 psi"),
        "components[1] (body).diameter",
        "is a pressure",
    ),
    (
        "unknown unit",
        ("components.1.diameter", "4 furlongs"),
        "components[1] (body).diameter",
        "unknown unit",
    ),
    (
        "unknown field",
        ("components.1.colour", "red"),
        "components[1] (body).colour",
        "unknown field",
    ),
    (
        "unknown nose shape",
        ("components.0.shape", "pointy"),
        "components[0] (nose).shape",
        "pointy",
    ),
    ("five fins", ("components.2.count", 5), "components[2] (fins).count", "3"),
    ("rail above vertical", ("rail.elevation_deg", 95), "rail.elevation_deg", "<= 90"),
    ("CG behind the tail", ("mass_override.cg", 2.5), "mass_override.cg", "outside the airframe"),
    (
        "fins behind the tail",
        ("components.2.position", 1.9),
        "components[2] (fins).position",
        "behind the aft end",
    ),
    ("motor file missing", ("motor.file", "nope.eng"), "motor.file", "cannot read"),
    ("motor file of unknown type", ("motor.file", "motor.txt"), "motor.file", "unknown motor file"),
    (
        "a step in diameter between tubes",
        ("components.1.diameter", 0.12),
        "components[1] (body).diameter",
        "insert one",
    ),
    (
        "nose not first",
        ("components.0", {"type": "body", "length": 0.5, "diameter": 0.1, "mass": 0.5}),
        "(file)",
        "first component must be the nose",
    ),
]


@pytest.mark.parametrize("case", BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_is_rejected_with_field_and_reason(case, vehicle_dir):
    _, (path, value), field, words = case
    data = _with(path, value)
    with pytest.raises(VehicleError) as info:
        vehicle_from_dict(data, base_dir=vehicle_dir)
    message = str(info.value)
    assert field in message, message
    assert words in message, message


def test_bad_value_is_echoed_in_the_message(vehicle_dir):
    with pytest.raises(VehicleError, match=r"span: must be > 0 \(got -0\.1\)"):
        vehicle_from_dict(_with("components.2.span", -0.1), base_dir=vehicle_dir)


def test_every_error_of_a_file_is_listed_at_once(vehicle_dir):
    data = _with("components.2.span", -0.1)
    data["components"][1]["length"] = -1
    with pytest.raises(VehicleError) as info:
        vehicle_from_dict(data, base_dir=vehicle_dir)
    assert len(info.value.errors) == 2


def test_motor_file_that_does_not_parse_names_the_line(vehicle_dir):
    (vehicle_dir / "broken.eng").write_text("M1 75 757 0 3.1 5.2 X\n0.1 100\n0.2 abc\n")
    with pytest.raises(VehicleError, match=r"motor\.file: broken\.eng line 3"):
        vehicle_from_dict(_with("motor.file", "broken.eng"), base_dir=vehicle_dir)


def test_motor_file_with_decreasing_time_is_rejected(vehicle_dir):
    (vehicle_dir / "back.csv").write_text("0,10\n1,20\n0.5,10\n")
    with pytest.raises(VehicleError, match="times must increase"):
        vehicle_from_dict(_with("motor.file", "back.csv"), base_dir=vehicle_dir)


def test_invalid_json_names_line_and_column(tmp_path):
    p = tmp_path / "v.json"
    p.write_text('{"name": "x",\n "rail": }')
    with pytest.raises(VehicleError, match="not valid JSON.*line 2"):
        load_vehicle(p)


@pytest.mark.parametrize(
    ("text", "si"),
    [("12 in", 0.3048), ("1 ft", 0.3048), ("250 mm", 0.25), ("3 m", 3.0)],
)
def test_length_suffixes_convert_to_metres(text, si, vehicle_dir):
    v = vehicle_from_dict(_with("rail.length", text), base_dir=vehicle_dir)
    assert v.rail.length == pytest.approx(si, rel=1e-12)


def test_mass_and_area_suffixes_convert_to_si(vehicle_dir):
    data = _with("components.0.mass", "2 lb")
    data["parachutes"] = [{"name": "main", "cd_area": "10 ft2", "trigger": "apogee"}]
    v = vehicle_from_dict(data, base_dir=vehicle_dir)
    assert v.components[0].mass == pytest.approx(2 * 0.45359237, rel=1e-12)
    assert v.parachutes[0].cd_area == pytest.approx(10 * 0.3048**2, rel=1e-12)


def test_pressure_and_force_units_are_exact():
    from sim_core.units import to_si

    assert to_si("350 psi", "pressure") == pytest.approx(350 * 6894.757293168361, rel=1e-12)
    assert to_si("1500 lbf", "force") == pytest.approx(1500 * 4.4482216152605, rel=1e-12)
    assert to_si("2.5 MPa", "pressure") == 2.5e6


def test_reference_example_vehicle_loads_with_sensible_mass_properties():
    v = load_vehicle(REPO / "vehicles" / "hpr-example.json")
    props = liftoff_mass_properties(v)
    assert 8.0 < props.mass_kg < 25.0
    assert 0.3 * v.length_m < props.cg_m < 0.9 * v.length_m
    assert v.thrust_curve.total_impulse_ns == pytest.approx(6000, rel=0.1)  # M1670: ~6 kN·s


def test_vehicle_file_round_trips_through_json(vehicle_dir):
    v = vehicle_from_dict(copy.deepcopy(BASE_VEHICLE), base_dir=vehicle_dir)
    again = vehicle_from_dict(
        json.loads(v.model_dump_json(exclude={"base_dir"})), base_dir=vehicle_dir
    )
    assert again.model_dump(exclude={"base_dir"}) == v.model_dump(exclude={"base_dir"})


def test_adjacent_diameters_within_one_percent_count_as_continuous(vehicle_dir):
    # A tube that is a fit tolerance larger than the nose's base is accepted as it is.
    nose_d = BASE_VEHICLE["components"][0]["diameter"]
    v = vehicle_from_dict(_with("components.1.diameter", nose_d * 1.005), base_dir=vehicle_dir)
    assert v.reference_diameter_m == pytest.approx(nose_d * 1.005)
