"""Resolving a sweep request (a grid over one or two inputs) into its frozen campaign config.

Request: ``sweep: {"inputs": [{"target": T, "values": [...], "units": U?}, …], "weather": W?}``.
``T`` is a vehicle path (e.g. ``rail.elevation_deg``), a model multiplier (``aero.cd_scale``,
``recovery.scenario``…) or ``weather.wind_speed_mps`` / ``weather.wind_from_deg`` (constant wind,
speed in m/s, direction the wind blows *from*, degrees clockwise from north). Without ``units`` a
vehicle-path value is in the unit the vehicle file writes that field in, a multiplier's in its
name-suffix unit, a wind speed in m/s; ``units`` names another one (``mph``, ``kt``, ``ft``…).
``W`` is the constant wind of the component not swept (default calm / from north).
The stored values are SI (what the flight core applies); the values as given are kept for display.

Every value is checked before the campaign is stored, as the worker will use it: numbers finite,
wind speeds in [0, MAX_WIND_SPEED_MPS] m/s and directions in [-360, 360]°, and each vehicle-path
or multiplier value applied to the vehicle (the others nominal) must give a vehicle the schema
accepts (``rail.elevation_deg`` 1000 is refused at its index, not flown as a failed run) with
flight options the flight core accepts; with two inputs every grid point is checked as well, up
to :data:`MAX_CHECKED_POINTS` of them (about a millisecond each). File references (``motor.file``)
cannot be swept: only the files stored with the vehicle exist for its runs.
"""

from __future__ import annotations

import itertools
import math
import secrets
import tempfile
from pathlib import Path
from typing import Any

from api.schemas import CampaignCreate
from api.validation import field_error, mission_dict, request_vehicle, unprocessable
from db.models import Vehicle
from db.settings import Settings
from db.vehicle_files import is_file_reference, write_files
from worker.context import flight_options as base_options
from worker.sweep import WEATHER_TARGETS, run_inputs, split

MAX_INPUTS = 2
MAX_CHECKED_POINTS = 1000  # grid points of a two-input sweep validated one by one
MAX_POINT_ERRORS = 10  # grid points named in one answer


def _weather_units(target: str) -> dict[str, float]:
    """Factor from each unit a weather input's values may be given in to the unit the sweep
    stores them in (m/s for a wind speed, degrees for a direction), from the project's one unit
    table (``sim_core.units.UNITS``)."""
    from sim_core.units import UNITS

    if target.endswith("_mps"):
        return dict(UNITS["speed"])
    deg = UNITS["angle"]["deg"]
    return {unit: factor / deg for unit, factor in UNITS["angle"].items()}


def _number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def vehicle_unit(vehicle: dict, target: str) -> tuple[str | None, bool]:
    """(unit the file writes ``target`` in (None: SI), whether the field is categorical)."""
    from sim_core.qualify import units as u
    from sim_core.qualify.paths import get_path, last_key

    raw = get_path(vehicle, target)  # PathError (a KeyError/ValueError) when missing
    if isinstance(raw, bool | dict | list) or raw is None:
        raise ValueError(f"{target} is not a scalar field of the vehicle")
    if isinstance(raw, str):
        try:
            return u.parse_quantity(raw)[1], False
        except u.UnitError:
            return None, True
    return u.key_unit(last_key(vehicle, target)), False


def _resolve_input(
    entry: Any, i: int, vehicle: dict
) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
    from sim_core.qualify import units as u
    from sim_core.qualify.spec import MULTIPLIERS, RAIL_TILT_TARGET, RECOVERY_SCENARIOS

    loc = ["body", "sweep", "inputs", i]
    if not isinstance(entry, dict):
        return None, [field_error(loc, 'an object {"target": ..., "values": [...]}')]
    errors = [
        field_error([*loc, k], "unknown key (target, values, units)")
        for k in entry
        if k not in ("target", "values", "units")
    ]
    target, values, units = entry.get("target"), entry.get("values"), entry.get("units")
    if not isinstance(target, str) or not target:
        errors.append(field_error([*loc, "target"], "a vehicle path, multiplier or weather input"))
        return None, errors
    if not isinstance(values, list) or not values:
        errors.append(field_error([*loc, "values"], "a non-empty list of values"))
        return None, errors
    if units is not None and not isinstance(units, str):
        errors.append(field_error([*loc, "units"], "a unit name"))
        return None, errors
    if len(set(map(repr, values))) != len(values):
        errors.append(field_error([*loc, "values"], "values must not repeat"))
    categorical = False
    if target in WEATHER_TARGETS:
        table = _weather_units(target)
        if units is not None and units not in table:
            errors.append(field_error([*loc, "units"], f"one of {sorted(table)}"))
            return None, errors
        factor = table[units] if units else 1.0
        convert = lambda v: float(v) * factor  # noqa: E731
    elif target == RAIL_TILT_TARGET:
        errors.append(
            field_error([*loc, "target"], "sweep rail.elevation_deg or a rail offset multiplier")
        )
        return None, errors
    elif target not in MULTIPLIERS and is_file_reference(vehicle, target):
        errors.append(
            field_error(
                [*loc, "target"],
                f"{target} is a file reference: only the files stored with the vehicle exist "
                "for its runs (upload a vehicle per file instead)",
            )
        )
        return None, errors
    elif target in MULTIPLIERS:
        # multipliers are applied in their name-suffix unit (deg, m; calibers and factors bare)
        categorical = target == "recovery.scenario"
        native = None if categorical else u.key_unit(target.rsplit(".", 1)[1])
        if native == "cal" or target.endswith("_scale"):
            native = None
        if units is not None and native is None:
            errors.append(field_error([*loc, "units"], f"{target} takes no units"))
            return None, errors
        convert = lambda v: u.from_si(u.to_si(v, units or native), native)  # noqa: E731
    else:
        try:
            native, categorical = vehicle_unit(vehicle, target)
        except (KeyError, ValueError, TypeError, IndexError) as exc:
            msg = str(exc.args[0]) if exc.args else "unknown vehicle path"
            errors.append(field_error([*loc, "target"], f"unknown target {target!r}: {msg}"))
            return None, errors
        convert = lambda v: u.to_si(v, units or native)  # noqa: E731  (apply_inputs takes SI)
    if units is not None and target not in WEATHER_TARGETS:
        try:
            if native is not None and u.dimension(units) != u.dimension(native):
                raise u.UnitError(f"{units!r} is not a unit of {native!r}")
            u.to_si(1.0, units)
        except (u.UnitError, KeyError):
            errors.append(field_error([*loc, "units"], f"unknown or mismatched unit {units!r}"))
            return None, errors
    si: list[Any] = []
    for j, v in enumerate(values):
        if categorical:
            ok = isinstance(v, str) and (target != "recovery.scenario" or v in RECOVERY_SCENARIOS)
            if not ok:
                errors.append(field_error([*loc, "values", j], "a category name"))
            si.append(v)
        elif not _number(v):
            errors.append(field_error([*loc, "values", j], "must be a finite number"))
        elif target in WEATHER_TARGETS:
            value = convert(v)
            key = target.split(".", 1)[1]
            msg = _wind_error(key, value)
            if msg:
                errors.append(field_error([*loc, "values", j], msg))
            else:
                si.append(value)
        else:
            try:
                value = convert(v)
            except (OverflowError, ValueError):
                value = math.inf
            if not math.isfinite(value):  # e.g. 1e308 mi: finite as given, not in metres
                errors.append(field_error([*loc, "values", j], "must be finite in SI units"))
            else:
                si.append(value)
    out = {"target": target, "values": si, "given": list(values), "units": units}
    return (None if errors else out), errors


def _wind_error(key: str, value: float) -> str | None:
    """Why a constant-wind value is refused (the ranges of ``check_weather_options``), or None."""
    from sim_core.limits import MAX_WIND_SPEED_MPS

    if key == "wind_speed_mps" and not 0.0 <= value <= MAX_WIND_SPEED_MPS:
        return f"a wind speed must lie in [0, {MAX_WIND_SPEED_MPS:g}] m/s (got {value:g} m/s)"
    if key == "wind_from_deg" and not -360.0 <= value <= 360.0:
        return f"a wind direction must lie in [-360, 360] deg (got {value:g} deg)"
    return None


def _point_problems(vehicle: dict, folder: str, point: dict[str, Any], base: Any) -> list[str]:
    """What the vehicle schema and the flight options refuse at grid ``point`` (the values a
    worker applies there: ``worker.sweep.run_inputs``), as ``"field: message"`` lines."""
    from sim_core import FlightOptionsError, VehicleError, vehicle_from_dict
    from sim_core.montecarlo import flight_options
    from sim_core.qualify.sampling import RunInputs, apply_inputs

    inputs = RunInputs.from_dict(split(run_inputs(vehicle, 0, 0, point))[0])
    try:
        v = vehicle_from_dict(apply_inputs(vehicle, inputs), base_dir=folder, confine_files=True)
        flight_options(inputs, v, base)
    except (VehicleError, FlightOptionsError) as exc:
        return [f"{p}: {m}" for p, m in exc.errors]
    except (ValueError, TypeError, KeyError, ArithmeticError) as exc:
        return [str(exc)]
    return []


def _grid_errors(
    inputs: list[dict[str, Any]], vehicle: dict, files: dict[str, str], options: dict
) -> list[dict[str, Any]]:
    """422 entries for the grid values a worker could not fly (module docstring): each value
    alone at ``inputs[i].values[j]``, then (when every value passes) each point of a two-input
    grid of at most MAX_CHECKED_POINTS points at ``inputs``."""
    base = base_options({"flight_options": options})
    checked = [(i, e) for i, e in enumerate(inputs) if e["target"] not in WEATHER_TARGETS]
    errors: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="karman-sweep-") as tmp:
        write_files(Path(tmp), vehicle, files)
        for i, entry in checked:
            for j, value in enumerate(entry["values"]):
                problems = _point_problems(vehicle, tmp, {entry["target"]: value}, base)
                if problems:
                    loc = ["body", "sweep", "inputs", i, "values", j]
                    errors.append(field_error(loc, "; ".join(problems)))
        size = math.prod(len(e["values"]) for _, e in checked)
        if errors or len(checked) < 2 or size > MAX_CHECKED_POINTS:
            return errors
        targets = [e["target"] for _, e in checked]
        for combo in itertools.product(*(e["values"] for _, e in checked)):
            point = dict(zip(targets, combo, strict=True))
            problems = _point_problems(vehicle, tmp, point, base)
            if problems:
                msg = f"grid point {point}: " + "; ".join(problems)
                errors.append(field_error(["body", "sweep", "inputs"], msg))
                if len(errors) >= MAX_POINT_ERRORS:
                    break
    return errors


def sweep_config(
    req: CampaignCreate, vehicle_row: Vehicle, settings: Settings
) -> tuple[dict[str, Any], int, int]:
    """(config, planned runs = grid size, seed) of a sweep campaign, or a field-level 422."""
    raw = req.sweep
    if not isinstance(raw, dict):
        raise unprocessable([field_error(["body", "sweep"], "required for kind sweep")])
    errors = [
        field_error(["body", "sweep", k], "unknown key (inputs, weather)")
        for k in raw
        if k not in ("inputs", "weather")
    ]
    entries = raw.get("inputs")
    if not isinstance(entries, list) or not 1 <= len(entries) <= MAX_INPUTS:
        errors.append(field_error(["body", "sweep", "inputs"], "a list of one or two inputs"))
        raise unprocessable(errors)
    weather = raw.get("weather")
    base_wind = {"wind_speed_mps": 0.0, "wind_from_deg": 0.0}
    if weather is not None:
        if not isinstance(weather, dict) or set(weather) - set(base_wind):
            errors.append(
                field_error(["body", "sweep", "weather"], "{wind_speed_mps?, wind_from_deg?}")
            )
        else:
            for k, v in weather.items():
                if not _number(v):
                    errors.append(field_error(["body", "sweep", "weather", k], "a finite number"))
                elif _wind_error(k, float(v)):
                    errors.append(field_error(["body", "sweep", "weather", k], _wind_error(k, v)))
                else:
                    base_wind[k] = float(v)
    vehicle_dict, vehicle = request_vehicle(req, vehicle_row)
    inputs = []
    for i, entry in enumerate(entries):
        resolved, errs = _resolve_input(entry, i, vehicle_dict)
        errors += errs
        if resolved:
            inputs.append(resolved)
    targets = [e.get("target") for e in entries if isinstance(e, dict)]
    if len(set(targets)) != len(targets):
        errors.append(field_error(["body", "sweep", "inputs"], "each target at most once"))
    if errors:
        raise unprocessable(errors)
    planned = math.prod(len(i["values"]) for i in inputs)
    cap = settings.max_runs_per_campaign
    if planned > cap:
        raise unprocessable(
            [
                field_error(
                    ["body", "sweep", "inputs"],
                    f"{planned} grid points; at most {cap} runs per campaign",
                )
            ]
        )
    if req.runs is not None and req.runs != planned:
        raise unprocessable(
            [field_error(["body", "runs"], f"a sweep flies its {planned} grid points; omit runs")]
        )
    options = req.flight_options_config()  # checked by the flight core when the request was read
    grid_errors = _grid_errors(inputs, vehicle_dict, vehicle_row.files or {}, options)
    if grid_errors:
        raise unprocessable(grid_errors)
    swept_weather = any(i["target"] in WEATHER_TARGETS for i in inputs)
    spec = {"dispersions": [], "weather": base_wind if (swept_weather or weather) else None}
    seed = req.seed if req.seed is not None else secrets.randbits(63)
    config = {
        "runs": planned,
        "sweep": {"inputs": inputs, "weather": spec["weather"]},
        "wave_size": planned,
        "dispersions": spec,
        "mission": req.mission,
        "criteria": mission_dict(vehicle),
        "flight_options": options,
    }
    return config, planned, int(seed)
