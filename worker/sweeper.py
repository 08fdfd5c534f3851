"""The periodic sweep (Celery beat, ``karman.sweep``): find work the broker lost, from the database.

* A claimed run whose heartbeat is older than ``heartbeat_stale_s``: its worker died (kill -9,
  machine lost). It goes back to ``queued`` and is sent again.
* A queued run whose message is gone: sent ``lost_grace_s`` ago while the broker's queue is empty
  (nothing left that could deliver it: the filesystem transport lost the message with its worker,
  or Redis restarted without persistence), or ``lost_after_s`` ago whatever the queue holds.
  Never-sent runs (``dispatched_at`` NULL: released by a worker, or the broker was down when they
  were created) go at once.
* Every active campaign gets a controller step, so a campaign whose last chunk's follow-up was lost
  still advances (stalled campaigns).

Sending a run twice is harmless: the runner skips finished and freshly-claimed runs.

Runs of a campaign that is no longer pending/running or was asked to cancel are never re-queued or
re-sent: they become ``cancelled`` here (the API already does so at cancel; this catches a run a
worker was holding when its campaign ended), so cancel means stop.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from datetime import timedelta

from sqlalchemy import and_, or_, select, update

from db.models import Campaign, Run, utcnow
from db.session import session_scope
from db.settings import get_settings
from worker import controller, runs
from worker.dispatch import broker_backlog, chunked, send_chunks
from worker.runner import may_fly

log = logging.getLogger("karman.sweeper")


def cancel_orphans() -> int:
    """Mark ``cancelled`` the unfinished runs of campaigns that may not fly any more (finished,
    cancelled or asked to cancel); return how many."""
    with session_scope(write=True) as s:
        ids = s.scalars(
            update(Run)
            .where(Run.status.in_(("queued", "running")), ~may_fly())
            .values(status="cancelled", finished_at=utcnow())
            .returning(Run.id)
        ).all()
    if ids:
        log.warning("cancelled %d unfinished runs of campaigns that were stopped", len(ids))
    return len(ids)


def requeue_stale() -> int:
    """Put runs with a stale heartbeat back to ``queued`` (not yet sent); return how many."""
    settings = get_settings()
    cutoff = utcnow() - timedelta(seconds=settings.heartbeat_stale_s)
    with session_scope(write=True) as s:
        ids = s.scalars(
            update(Run)
            .where(
                Run.status == "running",
                Run.heartbeat_at < cutoff,
                may_fly(),
            )
            .values(status="queued", worker=None, dispatched_at=None)
            .returning(Run.id)
        ).all()
    if ids:
        log.warning("re-queued %d runs with a stale heartbeat", len(ids))
    return len(ids)


def resend_lost(backlog: int | None) -> int:
    """Send again the queued runs whose message is presumed lost; return how many."""
    settings = get_settings()
    now = utcnow()
    grace = now - timedelta(seconds=settings.lost_grace_s)
    hard = now - timedelta(seconds=settings.lost_after_s)
    lost = [Run.dispatched_at.is_(None), Run.dispatched_at < hard]
    if backlog == 0:
        lost.append(Run.dispatched_at < grace)
    with session_scope(write=True) as s:
        rows = s.execute(
            update(Run)
            .where(and_(Run.status == "queued", or_(*lost)), may_fly())
            .values(dispatched_at=now)
            .returning(Run.id, Run.campaign_id, Run.index)
        ).all()
    by_campaign: dict[int, list[tuple[int, int]]] = defaultdict(list)
    for run_id, campaign_id, index in rows:
        by_campaign[campaign_id].append((index, run_id))
    for campaign_id, items in by_campaign.items():
        ids = [run_id for _, run_id in sorted(items)]
        with session_scope() as s:
            size = runs.chunk_size(s, _campaign(s, campaign_id))
        send_chunks(chunked(ids, size))
    if rows:
        log.warning("re-sent %d queued runs (broker backlog %s)", len(rows), backlog)
    return len(rows)


def _campaign(s, campaign_id):  # noqa: ANN001, ANN202
    return s.get(Campaign, campaign_id)


def sweep() -> dict[str, int]:
    """One sweep: stopped campaigns' leftovers, stale heartbeats, lost messages, then a
    controller step per active campaign."""
    orphans = cancel_orphans()
    stale = requeue_stale()
    backlog = broker_backlog()
    resent = resend_lost(backlog)
    advanced = 0
    for campaign_id in controller.active_campaigns():
        try:
            advanced += controller.advance(campaign_id)
        except Exception:  # noqa: BLE001 — one bad campaign must not stop the sweep
            log.exception("controller step for campaign %s failed", campaign_id)
    return {
        "cancelled": orphans,
        "stale": stale,
        "resent": resent,
        "new_runs": advanced,
        "backlog": backlog or 0,
    }


def queued_runs(campaign_id: int) -> list[int]:
    """Ids of a campaign's queued runs (diagnostics and tests)."""
    with session_scope() as s:
        return list(
            s.scalars(select(Run.id).where(Run.campaign_id == campaign_id, Run.status == "queued"))
        )
