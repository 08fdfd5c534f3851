"""Loading a vehicle: a JSON file or dict → a validated :class:`Vehicle` with its motor curve.

Bad input raises :class:`VehicleError`, whose message names every offending field with its
value (``components[3].span: must be > 0 (got -0.1)``): first the schema's field checks
(:mod:`sim_core.vehicle.schema`), then the files the vehicle names, then the physical
cross-field checks (:mod:`sim_core.vehicle.checks`).

With ``confine_files`` (the service) the files a vehicle names (motor curve, drag and RASAero
tables) must be files inside its own folder, so a stored or dispersed vehicle cannot make a
worker read anything else on its machine.
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import ValidationError

from ..files import VEHICLE_FILE_MAX_BYTES, FileReadError, confined_file, read_text_bounded
from ..propulsion.motor import MotorFileError, read_thrust_curve
from .checks import check_physical
from .schema import Vehicle, VehicleError, field_errors


def _file_references(vehicle: Vehicle) -> list[tuple[str, str]]:
    """(field path, file name) of every data file the vehicle names."""
    refs = []
    if vehicle.motor is not None:
        refs.append(("motor.file", vehicle.motor.file))
    a = vehicle.aerodynamics
    for name in ("cd_power_off", "cd_power_on", "rasaero_csv"):
        if getattr(a, name) is not None:
            refs.append((f"aerodynamics.{name}", getattr(a, name)))
    return refs


def vehicle_from_dict(
    data: dict,
    base_dir: str | Path = ".",
    source: str | None = None,
    *,
    confine_files: bool = False,
) -> Vehicle:
    """Validate a vehicle dict and read its motor file; raise :class:`VehicleError` on bad input.

    ``confine_files`` (the service: ``base_dir`` is the folder the vehicle's stored files were
    written to): every file the vehicle names must be a relative path to a regular file inside
    ``base_dir`` — absolute paths, ``..`` and links out of it are refused with the same message
    as a missing file, which tells nothing about the machine's other files. Without it (the local
    CLI) relative paths resolve against ``base_dir`` and absolute ones are the user's own."""
    if not isinstance(data, dict):
        raise VehicleError([("(file)", "a vehicle file must be a JSON object")], source)
    payload = {k: v for k, v in data.items() if k not in ("base_dir", "thrust_curve")}
    try:
        vehicle = Vehicle.model_validate(payload)
    except ValidationError as exc:
        raise VehicleError(field_errors(exc, payload), source) from None
    base = Path(base_dir)
    if confine_files:
        outside = [
            (field, f"{name!r} is not a file uploaded with the vehicle")
            for field, name in _file_references(vehicle)
            if confined_file(name, base) is None
        ]
        if outside:
            raise VehicleError(outside, source)
    curve = None
    if vehicle.motor is not None:
        motor_path = Path(vehicle.motor.file)
        if not motor_path.is_absolute():
            motor_path = base / motor_path
        try:
            curve = read_thrust_curve(motor_path)
        except MotorFileError as exc:
            raise VehicleError([("motor.file", str(exc))], source) from None
    vehicle = vehicle.model_copy(update={"base_dir": str(base.resolve()), "thrust_curve": curve})
    check_physical(vehicle, source)
    return vehicle


def load_vehicle(path: str | Path) -> Vehicle:
    """Load and validate a vehicle JSON file. Raises :class:`VehicleError` naming bad fields."""
    path = Path(path)
    try:
        text = read_text_bounded(path, VEHICLE_FILE_MAX_BYTES, "vehicle file")
    except FileReadError as exc:
        raise VehicleError([("(file)", str(exc))]) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VehicleError(
            [("(file)", f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}")],
            str(path),
        ) from None
    return vehicle_from_dict(data, base_dir=path.parent, source=str(path))
