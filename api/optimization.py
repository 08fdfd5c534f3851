"""``/campaigns/{id}/optimization``: best design and evaluation history of an optimisation campaign.

Optimisation campaigns plug in when ``sim_core.optimize`` lands (the controller then proposes
designs into the ``proposals`` table); this endpoint already serves whatever proposals exist.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, Path
from sqlalchemy import select

from api.auth import read_access
from api.errors_http import campaign_of_kind
from api.schemas import ID_MAX
from db.models import Proposal
from db.session import session_scope
from sim_core.jsonsafe import json_safe
from worker.optimization import space

router = APIRouter(tags=["campaigns"])


@router.get("/campaigns/{campaign_id}/optimization", dependencies=[Depends(read_access)])
def optimization(campaign_id: int = Path(ge=1, le=ID_MAX)) -> dict[str, Any]:
    """``{"best": proposal|null, "history": [proposal…]}`` (409 for other campaign kinds)."""
    with session_scope() as s:
        c = campaign_of_kind(s, campaign_id, "optimization")
        rows = list(
            s.scalars(
                select(Proposal).where(Proposal.campaign_id == c.id).order_by(Proposal.number)
            )
        )
        history = [
            {
                "number": p.number,
                "params": p.params,
                "status": p.status,
                "run_id": p.run_id,
                "objective": p.objective,
                "constraints": p.constraints,
            }
            for p in rows
        ]
        scored = [h for h in history if h["objective"] is not None]
        best = min(scored, key=lambda h: h["objective"]) if scored else None
        snap = c.snapshot or {}
        return json_safe(
            {
                "campaign_id": c.id,
                "status": c.status,
                "method": (c.config.get("optimization") or {}).get("method"),
                "budget": c.planned_runs,
                "variables": _variables(),
                "best": best,
                "best_so_far": snap.get("best_so_far", []),
                "history": history,
            }
        )


def _variables() -> list[dict[str, Any]]:
    return [
        {"name": v.name, "low": v.low, "high": v.high, "unit": v.unit} for v in space().variables
    ]
