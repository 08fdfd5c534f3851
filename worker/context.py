"""What a worker needs to fly a campaign's runs, loaded once per process and campaign: the
effective vehicle dict (campaign mission override applied), the folder its data files were
written to, the frozen dispersion spec and the flight options."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from db.models import Campaign
from db.session import session_scope
from db.vehicle_files import materialize


@dataclass(frozen=True)
class CampaignContext:
    """Inputs shared by every run of one campaign."""

    campaign_id: int
    kind: str
    seed: int
    vehicle: dict[str, Any]
    base_dir: str
    spec: dict[str, Any] | None
    options: Any  # sim_core FlightOptions


def effective_vehicle(vehicle: dict[str, Any], config: dict[str, Any]) -> dict[str, Any]:
    """The vehicle dict the campaign flies: its own, with the campaign mission block if given."""
    out = dict(vehicle)
    if config.get("mission") is not None:
        out["mission"] = config["mission"]
    return out


def flight_options(config: dict[str, Any]):  # noqa: ANN201 — sim_core type, imported lazily
    """``FlightOptions`` with the campaign flight_options overrides (validated at creation)."""
    from sim_core import FlightOptions

    # FlightOptions checks the values and turns a parachutes list into a tuple itself.
    return FlightOptions(**(config.get("flight_options") or {}))


_CACHE: dict[int, CampaignContext] = {}


def load_context(session: Session, campaign_id: int) -> CampaignContext:
    """The campaign's context (cached per process: a campaign's inputs never change)."""
    if campaign_id in _CACHE:
        return _CACHE[campaign_id]
    campaign = session.get(Campaign, campaign_id)
    if campaign is None:
        raise LookupError(f"campaign {campaign_id} does not exist")
    vehicle = campaign.vehicle
    folder = materialize(vehicle.content_hash, vehicle.data, vehicle.files)
    cfg = campaign.config
    ctx = CampaignContext(
        campaign_id=campaign.id,
        kind=campaign.kind,
        seed=int(campaign.seed),
        vehicle=effective_vehicle(vehicle.data, cfg),
        base_dir=str(folder),
        spec=cfg.get("dispersions"),
        options=flight_options(cfg),
    )
    if len(_CACHE) > 64:
        _CACHE.clear()
    _CACHE[campaign_id] = ctx
    return ctx


def context_for(campaign_id: int) -> CampaignContext:
    """The campaign's context, opening a database session only when it is not cached yet (this
    is called once per run: a session per run was a measurable share of the service overhead)."""
    ctx = _CACHE.get(campaign_id)
    if ctx is not None:
        return ctx
    with session_scope() as s:
        return load_context(s, campaign_id)
