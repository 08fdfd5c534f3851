"""Validating user input with the flight core, and turning its errors into field-level 422s.

A vehicle is validated in a temporary folder holding exactly the files that would be stored with
it, with the flight core's ``confine_files`` on: what passes here is what a worker, reading only
the campaign's own files folder, can fly. Campaign weather options are checked the same way
(:func:`check_weather`)."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fastapi import HTTPException

from db.settings import REPO_ROOT
from db.vehicle_files import VehicleFileError, collect_files, write_files

if TYPE_CHECKING:  # pragma: no cover
    from api.schemas import CampaignCreate
    from db.models import Vehicle

LIBRARY_DIRS = [REPO_ROOT / "vehicles"]


def field_error(loc: list[Any], msg: str, kind: str = "value_error") -> dict[str, Any]:
    """One entry of a FastAPI-style 422 ``detail`` list."""
    return {"loc": loc, "msg": msg, "type": kind}


def unprocessable(errors: list[dict[str, Any]]) -> HTTPException:
    return HTTPException(status_code=422, detail=errors)


def path_to_loc(path: str) -> list[Any]:
    """``components[3] (fins).span`` -> ``["components", 3, "span"]`` (labels dropped)."""
    path = re.sub(r"\s*\([^)]*\)", "", path)
    loc: list[Any] = []
    for part in re.split(r"\.(?![^\[]*\])", path):
        for name, index in re.findall(r"([^\[\]]+)|\[(\d+)\]", part):
            loc.append(int(index) if index else name)
    return loc


def validate_vehicle(  # noqa: ANN201
    data: dict,
    uploaded: dict[str, str],
    source: str | None = None,
    mission_loc: list[Any] | None = None,
):
    """(validated sim_core Vehicle, files to store) or a 422 naming every bad field.

    ``mission_loc``: where the request gave the vehicle's ``mission`` block when it is not the
    vehicle's own (a campaign's ``["body", "mission"]``), so that its errors name that field."""
    from sim_core import VehicleError, vehicle_from_dict

    try:
        files = collect_files(data, uploaded, LIBRARY_DIRS)
    except VehicleFileError as exc:
        if exc.path == "files":  # an upload's own name: a field of the request
            where = ["body", "files"]
        else:  # a reference: a field of the vehicle
            where = ["body", "vehicle", *path_to_loc(exc.path)]
        raise unprocessable([field_error(where, exc.message, "file_missing")]) from None

    def loc(path: str) -> list[Any]:
        parts = path_to_loc(path)
        if mission_loc is not None and parts[:1] == ["mission"]:
            return [*mission_loc, *parts[1:]]
        return ["body", "vehicle", *parts]

    with tempfile.TemporaryDirectory(prefix="karman-vehicle-") as tmp:
        try:
            write_files(Path(tmp), data, files)
            vehicle = vehicle_from_dict(data, base_dir=tmp, source=source, confine_files=True)
        except VehicleError as exc:
            raise unprocessable(
                [{**field_error(loc(p), m, "vehicle_error"), "field": p} for p, m in exc.errors]
            ) from None
        except (ValueError, TypeError, KeyError, OSError, ArithmeticError) as exc:
            raise unprocessable(
                [field_error(["body", "vehicle"], f"invalid vehicle: {exc}", "vehicle_error")]
            ) from None
    return vehicle, files


def request_vehicle(req: CampaignCreate, vehicle_row: Vehicle) -> tuple[dict[str, Any], Any]:
    """(vehicle dict, validated sim_core Vehicle) of a campaign request: the stored vehicle
    row's data with the request's mission block, if it has one, or a 422."""
    vehicle_dict = dict(vehicle_row.data)
    mission_loc = None
    if req.mission is not None:
        # the request's mission block is validated by the vehicle schema (finite values in
        # range) and its errors name body.mission.<field>
        vehicle_dict["mission"] = req.mission
        mission_loc = ["body", "mission"]
    vehicle, _ = validate_vehicle(vehicle_dict, vehicle_row.files, mission_loc=mission_loc)
    return vehicle_dict, vehicle


def check_weather(
    options: dict[str, Any] | None, vehicle: Any, files: dict[str, str], loc: list[Any]
) -> None:
    """A 422 at ``[*loc, <option>]`` unless the weather ``options`` can be flown from the
    campaign's own files: a ``site`` is a shipped name or one of the vehicle's stored ``files``,
    ``profiles`` are stored files, and each file parses. The files are written to a temporary
    folder and loaded exactly as a worker loads them from its copy (``confine_to``), so the
    answer never depends on — or tells — what else exists on this server."""
    from sim_core.atmosphere.weather_source import (
        CONSTANT_WIND_OPTIONS,
        WeatherOptionError,
        check_weather_files,
    )

    if options is None or any(k in options for k in CONSTANT_WIND_OPTIONS):
        return  # no weather, or a constant wind (checked with the spec)
    site = getattr(vehicle, "site", None)
    with tempfile.TemporaryDirectory(prefix="karman-weather-") as tmp:
        try:
            write_files(Path(tmp), {}, files)
            check_weather_files(
                options,
                tmp,
                getattr(site, "latitude_deg", None),
                getattr(site, "longitude_deg", None),
            )
        except WeatherOptionError as exc:
            where = [*loc, exc.option] if exc.option else list(loc)
            raise unprocessable([field_error(where, str(exc), "weather_error")]) from None


def mission_dict(vehicle: Any) -> dict[str, Any] | None:
    """The validated mission block in SI, every criterion included (what
    ``MissionCriteria.from_mission`` reads back to the same criteria)."""
    mission = getattr(vehicle, "mission", None)
    # Nulls stay: a criterion set to null is switched off, and dropping it would bring its
    # default back (an apogee limit of 100 km) where the stored criteria are read.
    return mission.model_dump() if mission is not None else None
