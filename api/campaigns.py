"""``/campaigns``: create, list, read, cancel."""

from __future__ import annotations

from fastapi import APIRouter, Depends, HTTPException, Path, Query
from sqlalchemy import select

from api.auth import read_access, require_token
from api.campaign_config import build_config
from api.errors_http import get_or_404
from api.progress import campaign_out
from api.schemas import ID_MAX, CampaignCreate, CampaignOut, CampaignPage, ErrorOut
from api.validation import field_error, unprocessable
from db.models import Campaign, Vehicle
from db.session import session_scope
from db.settings import get_settings
from worker import controller
from worker.dispatch import send_advance
from worker.version import sim_core_version

router = APIRouter(tags=["campaigns"])


@router.post(
    "/campaigns",
    status_code=201,
    response_model=CampaignOut,
    dependencies=[Depends(require_token)],
)
def create_campaign(body: CampaignCreate) -> CampaignOut:
    """Create a campaign (its config resolved and frozen) and hand it to the controller.
    The row is committed before the controller is asked to start it."""
    settings = get_settings()
    with session_scope() as s:
        vehicle = s.get(Vehicle, body.vehicle_id)
        if vehicle is None:
            raise unprocessable(
                [field_error(["body", "vehicle_id"], f"vehicle {body.vehicle_id} does not exist")]
            )
        s.expunge(vehicle)
    config, planned, seed = build_config(body, vehicle, settings)
    with session_scope(write=True) as s:
        c = Campaign(
            name=body.name,
            kind=body.kind,
            vehicle_id=vehicle.id,
            config=config,
            seed=seed,
            planned_runs=planned,
            status="pending",
            sim_core_version=sim_core_version(),
        )
        s.add(c)
        s.flush()
        campaign_out(s, c, full=True).model_dump_json()  # an answer that fails rolls back
        campaign_id = c.id
    send_advance(campaign_id)
    with session_scope() as s:
        return campaign_out(s, s.get(Campaign, campaign_id), full=True)


@router.get("/campaigns", response_model=CampaignPage, dependencies=[Depends(read_access)])
def list_campaigns(
    status: str | None = Query(None, max_length=20, pattern="^[a-z_]+$"),
    kind: str | None = Query(None, max_length=20, pattern="^[a-z_]+$"),
    limit: int = Query(50, ge=1, le=500),
    before: int | None = Query(None, ge=1, le=ID_MAX, description="cursor: ids below this"),
) -> CampaignPage:
    """Campaigns, newest first, with the counts the controller stored after its last step."""
    with session_scope() as s:
        stmt = select(Campaign).order_by(Campaign.id.desc()).limit(limit + 1)
        if status:
            stmt = stmt.where(Campaign.status == status)
        if kind:
            stmt = stmt.where(Campaign.kind == kind)
        if before:
            stmt = stmt.where(Campaign.id < before)
        rows = list(s.scalars(stmt))
        items = [campaign_out(s, c, live=False) for c in rows[:limit]]
        cursor = rows[limit - 1].id if len(rows) > limit else None
        return CampaignPage(items=items, next_cursor=cursor)


@router.get(
    "/campaigns/{campaign_id}", response_model=CampaignOut, dependencies=[Depends(read_access)]
)
def get_campaign(campaign_id: int = Path(ge=1, le=ID_MAX)) -> CampaignOut:
    """Status, live counts, runs/s, ETA and the current verdict."""
    with session_scope() as s:
        c = get_or_404(s, Campaign, campaign_id, "campaign")
        return campaign_out(s, c, full=True)


@router.post(
    "/campaigns/{campaign_id}/cancel",
    status_code=202,
    response_model=CampaignOut,
    dependencies=[Depends(require_token)],
    responses={
        404: {"model": ErrorOut, "description": "no such campaign"},
        409: {"model": ErrorOut, "description": "the campaign has already finished"},
    },
)
def cancel_campaign(campaign_id: int = Path(ge=1, le=ID_MAX)) -> CampaignOut:
    """Stop a pending or running campaign now: its queued runs and those being flown become
    ``cancelled`` in this request, finished runs stay, the status is ``cancelled`` and the counts
    in the answer are final (a flight in the air when the request came is not counted; its
    worker stops at its next result batch, within about a second). A campaign that has already
    finished (completed, cancelled, failed) answers 409."""
    with session_scope(write=True) as s:
        c = get_or_404(s, Campaign, campaign_id, "campaign", with_for_update=True)
        if c.status not in controller.ACTIVE:
            raise HTTPException(
                409, f"campaign {campaign_id} has already finished ({c.status}); nothing to cancel"
            )
        c.cancel_requested = True
        controller.step(s, campaign_id)  # the serialised controller step finishes it
    with session_scope() as s:
        return campaign_out(s, s.get(Campaign, campaign_id))
