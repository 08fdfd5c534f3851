"""``/campaigns/{id}/events``: Server-Sent Events of a campaign's progress.

Each connection polls the campaign row about once a second (one primary-key read) and sends
``progress`` when the counts or status change, ``snapshot`` when a new wave snapshot is stored,
comment keep-alives every 15 s, and ``end`` when the campaign is finished. Clients without SSE can
poll ``GET /campaigns/{id}`` instead.
"""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import AsyncIterator

from fastapi import APIRouter, Depends, Path, Query, Request
from fastapi.responses import StreamingResponse
from starlette.concurrency import run_in_threadpool

from api.auth import read_access
from api.errors_http import get_or_404
from api.progress import campaign_out
from api.schemas import ID_MAX
from db.models import Campaign
from db.session import session_scope

router = APIRouter(tags=["campaigns"])

TERMINAL = ("completed", "cancelled", "failed")


def _state(campaign_id: int) -> dict | None:
    with session_scope() as s:
        c = s.get(Campaign, campaign_id)
        if c is None:
            return None
        return json.loads(campaign_out(s, c, live=False).model_dump_json())


def _event(name: str, data: dict, seq: int) -> str:
    return f"id: {seq}\nevent: {name}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"


async def _stream(request: Request, campaign_id: int, interval: float) -> AsyncIterator[str]:
    seq = 0
    last_progress = None
    last_snapshot = None
    last_sent = time.monotonic()
    yield "retry: 2000\n\n"
    while True:
        if await request.is_disconnected():
            return
        state = await run_in_threadpool(_state, campaign_id)
        if state is None:
            return
        progress = {k: state[k] for k in ("status", "counts", "progress", "cancel_requested")}
        if progress != last_progress:
            seq += 1
            last_progress = progress
            last_sent = time.monotonic()
            yield _event("progress", state, seq)
        runs = (state.get("verdict") or {}).get("runs")
        if state.get("verdict") and runs != last_snapshot:
            seq += 1
            last_snapshot = runs
            yield _event("snapshot", state["verdict"], seq)
        if state["status"] in TERMINAL:
            seq += 1
            yield _event("end", {"status": state["status"]}, seq)
            return
        if time.monotonic() - last_sent > 15:
            last_sent = time.monotonic()
            yield ": keep-alive\n\n"
        await asyncio.sleep(interval)


@router.get(
    "/campaigns/{campaign_id}/events",
    dependencies=[Depends(read_access)],
    responses={200: {"content": {"text/event-stream": {}}}},
)
def events(
    request: Request,
    campaign_id: int = Path(ge=1, le=ID_MAX),
    interval: float = Query(1.0, ge=0.2, le=30.0, description="poll interval, seconds"),
) -> StreamingResponse:
    """SSE stream: ``progress``, ``snapshot`` and ``end`` events."""
    with session_scope() as s:
        get_or_404(s, Campaign, campaign_id, "campaign")
    return StreamingResponse(
        _stream(request, campaign_id, interval),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )
