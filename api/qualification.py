"""``/campaigns/{id}/qualification``: the latest snapshot (verdict, consumer risk, Clopper–Pearson
interval, prediction intervals, landing ellipses), its history, and the landing points with the
ellipses as GeoJSON (RFC 7946) or KML 2.2 around the launch site. An active-learning campaign's
snapshot holds its AK-MCS estimate instead (``snapshot.active_learning``: P̂f, coefficient of
variation, flights, population, converged, P̂f vs flights; the verdict from the population's
Monte Carlo bounds, see ``worker.active_learning``)."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from fastapi import APIRouter, Depends, Path
from fastapi.responses import JSONResponse, Response
from sqlalchemy import select
from sqlalchemy.orm import Session

from api.auth import read_access
from api.errors_http import get_or_404
from api.schemas import ID_MAX
from db.models import Campaign, Run, Snapshot
from db.queries import finished_dispersed_runs
from db.session import session_scope
from sim_core.jsonsafe import json_safe
from worker.active_learning import AL_KEY
from worker.context import effective_vehicle

router = APIRouter(tags=["campaigns"])


def _site(vehicle: dict) -> tuple[float, float, float]:
    from sim_core.units import to_si

    site = vehicle.get("site") or {}
    elevation = site.get("elevation", 0.0)
    elevation = to_si(elevation, "length") if isinstance(elevation, str) else float(elevation)
    return float(site.get("latitude_deg", 0.0)), float(site.get("longitude_deg", 0.0)), elevation


def _ellipses(snapshot: dict[str, Any]):  # noqa: ANN202
    from sim_core.qualify.dispersion import Ellipse

    fields = set(Ellipse.__dataclass_fields__)
    return [
        Ellipse(**{k: v for k, v in e.items() if k in fields})
        for e in snapshot.get("landing_ellipses", [])
    ]


def _landings(s, campaign_id: int) -> tuple[np.ndarray, np.ndarray, list[dict]]:  # noqa: ANN001
    rows = finished_dispersed_runs(
        s,
        campaign_id,
        Run.id,
        Run.index,
        Run.outcome,
        Run.landing_east_m,
        Run.landing_north_m,
        where=(Run.landing_east_m.is_not(None), Run.landing_north_m.is_not(None)),
    )
    east = np.array([r.landing_east_m for r in rows], dtype=float)
    north = np.array([r.landing_north_m for r in rows], dtype=float)
    props = [{"run_id": r.id, "run_index": r.index, "outcome": r.outcome} for r in rows]
    return east, north, props


def snapshot_history(s: Session, campaign_id: int, *extra: Any) -> list[Any]:
    """The campaign's stored snapshots by runs: runs, failures, consumer risk, its interval and
    the verdict, then the ``extra`` columns."""
    return list(
        s.execute(
            select(
                Snapshot.runs,
                Snapshot.failures,
                Snapshot.consumer_risk,
                Snapshot.ci_low,
                Snapshot.ci_high,
                Snapshot.verdict,
                *extra,
            )
            .where(Snapshot.campaign_id == campaign_id)
            .order_by(Snapshot.runs)
        )
    )


def _history_entry(row: Any) -> dict[str, Any]:
    """One stored snapshot in the history; an active-learning step adds its P̂f, coefficient of
    variation and population size (``runs`` is then the flights so far)."""
    entry = {k: v for k, v in row._mapping.items() if k != "data"}
    al = (row.data or {}).get(AL_KEY)
    if al:
        entry.update({"pf": al.get("pf"), "cov": al.get("cov"), "population": al.get("population")})
    return entry


@router.get(
    "/campaigns/{campaign_id}/qualification",
    dependencies=[Depends(read_access)],
    responses={
        200: {"content": {"application/geo+json": {}, "application/vnd.google-earth.kml+xml": {}}}
    },
)
def qualification(
    campaign_id: int = Path(ge=1, le=ID_MAX),
    format: Literal["json", "geojson", "kml"] = "json",  # noqa: A002 — the public parameter name
):
    """Verdict and statistics (``json``), or landing points and ellipses (``geojson``/``kml``)."""
    from sim_core.qualify.dispersion import to_geojson, to_kml

    with session_scope() as s:
        c = get_or_404(s, Campaign, campaign_id, "campaign")
        snapshot = c.snapshot or {}
        if format == "json":
            history = snapshot_history(s, campaign_id, Snapshot.data)
            return json_safe(
                {
                    "campaign_id": c.id,
                    "status": c.status,
                    "requirement": c.config.get("requirement"),
                    "criteria": c.config.get("criteria"),
                    "stopping": c.config.get("stopping"),
                    "snapshot": snapshot or None,
                    "history": [_history_entry(r) for r in history],
                }
            )
        vehicle = effective_vehicle(c.vehicle.data, c.config)
        east, north, props = _landings(s, campaign_id)
    lat, lon, alt = _site(vehicle)
    ellipses = _ellipses(snapshot)
    if format == "geojson":
        doc = to_geojson(east, north, ellipses, lat, lon, alt, point_properties=props)
        return JSONResponse(json_safe(doc), media_type="application/geo+json")
    kml = to_kml(east, north, ellipses, lat, lon, alt, name=f"Karman campaign {campaign_id}")
    return Response(kml, media_type="application/vnd.google-earth.kml+xml")
