"""``/vehicles``: upload (validated, with its data files) and read vehicles."""

from __future__ import annotations

from fastapi import APIRouter, Depends, Path, Query, Response
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from api.auth import read_access, require_token
from api.errors_http import get_or_404
from api.schemas import ID_MAX, VehicleCreate, VehicleOut
from api.validation import validate_vehicle
from db.models import Vehicle
from db.session import session_scope
from db.vehicle_files import content_hash
from worker.version import sim_core_version

router = APIRouter(tags=["vehicles"])


def vehicle_out(row: Vehicle, full: bool = False) -> VehicleOut:
    mission = None
    if full:
        mission = (row.data or {}).get("mission")
    return VehicleOut(
        id=row.id,
        name=row.name,
        content_hash=row.content_hash,
        source=row.source,
        sim_core_version=row.sim_core_version,
        created_at=row.created_at,
        files=sorted(row.files or {}),
        vehicle=row.data if full else None,
        mission=mission,
    )


def store_vehicle(body: VehicleCreate) -> tuple[VehicleOut, bool]:
    """Validate and store (or find) a vehicle; returns (its full view, created).

    The answer is built and rendered inside the transaction, so a row the API could not serve is
    never committed. Identical uploads racing each other all get the one stored row: the loser of
    the insert (the unique content hash) rolls back and reads the winner's."""
    vehicle, files = validate_vehicle(body.vehicle, body.files, body.source)
    digest = content_hash(body.vehicle, files)
    try:
        with session_scope(write=True) as s:
            row = s.scalar(select(Vehicle).where(Vehicle.content_hash == digest))
            if row is not None:
                return vehicle_out(row, full=True), False
            row = Vehicle(
                name=str(vehicle.name)[:200],
                content_hash=digest,
                data=body.vehicle,
                files=files,
                source=body.source,
                sim_core_version=sim_core_version(),
            )
            s.add(row)
            s.flush()
            out = vehicle_out(row, full=True)
            out.model_dump_json()  # raises (and rolls back) if the answer cannot be rendered
            return out, True
    except IntegrityError:
        with session_scope() as s:
            row = s.scalar(select(Vehicle).where(Vehicle.content_hash == digest))
            if row is None:
                raise
            return vehicle_out(row, full=True), False


@router.post(
    "/vehicles",
    status_code=201,
    response_model=VehicleOut,
    dependencies=[Depends(require_token)],
    responses={200: {"model": VehicleOut, "description": "the same vehicle was stored before"}},
)
def create_vehicle(body: VehicleCreate, response: Response) -> VehicleOut:
    """Validate a vehicle file with the flight core (field-level 422 errors) and store it with the
    data files it refers to. Uploading the same content again (even at the same time) returns the
    stored vehicle (200). Every string must be valid Unicode without NUL characters, every number
    finite; nesting and sizes are bounded (422 otherwise)."""
    out, created = store_vehicle(body)
    if not created:
        response.status_code = 200
    return out


@router.get("/vehicles", response_model=list[VehicleOut], dependencies=[Depends(read_access)])
def list_vehicles(
    limit: int = Query(100, ge=1, le=1000), after: int = Query(0, ge=0, le=ID_MAX)
) -> list[VehicleOut]:
    """Stored vehicles, oldest first (``after``: the last id of the previous page)."""
    with session_scope() as s:
        rows = s.scalars(
            select(Vehicle).where(Vehicle.id > after).order_by(Vehicle.id).limit(limit)
        )
        return [vehicle_out(r) for r in rows]


@router.get(
    "/vehicles/{vehicle_id}", response_model=VehicleOut, dependencies=[Depends(read_access)]
)
def get_vehicle(vehicle_id: int = Path(ge=1, le=ID_MAX)) -> VehicleOut:
    """One vehicle with its file content and mission block."""
    with session_scope() as s:
        row = get_or_404(s, Vehicle, vehicle_id, "vehicle")
        return vehicle_out(row, full=True)
