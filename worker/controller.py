"""The campaign controller: a task, not a daemon (docs/architecture.md §4.3).

It runs after every chunk, on every beat tick and when a campaign is created, and each time
decides what comes next from the database alone: create and dispatch the next wave of runs, take
the qualification snapshot when a wave completes, apply the stopping rule, finish or cancel.
Calls for one campaign are serialised: on Postgres by a row lock on the campaign
(``SELECT … FOR UPDATE``, blocking: the next call sees what the previous one wrote), on SQLite by
the single write lock its write sessions take at ``BEGIN IMMEDIATE``.

Monte Carlo stopping rules:

* ``fixed``: runs 0..N−1, created ahead of the workers (a chunk of about ``chunk_seconds`` for
  every busy worker plus one queued) so they never wait on the controller; the last ones go out in
  shrinking chunks. The history keeps a point after each wave of ``wave_size`` finished runs,
  filled from the lowest-indexed runs when one step passes several wave boundaries.
* ``sequential``: Wald's SPRT (``sim_core.qualify.sequential``) looked at after every wave of
  ``wave_size`` dispersed runs. A wave is created only once the previous look said "continue", so
  the decision always sees exactly the runs up to its look point, whatever the worker count.
* ``active_learning``: AK-MCS (``worker.active_learning``). The locked step only refreshes the
  counts; once no run is outstanding the estimator is stepped after commit, outside the lock, and
  creates the next batch of chosen points or finishes the campaign.
"""

from __future__ import annotations

import logging
import math
from datetime import timedelta
from functools import cached_property
from typing import Any

from sqlalchemy import case, func, insert, or_, select, update
from sqlalchemy.orm import Session

from db.models import Campaign, Run, Snapshot, utcnow
from db.session import session_scope
from db.settings import get_settings
from worker import active_learning, optimization
from worker.dispatch import chunked, send_chunks, tapered
from worker.snapshot import compute_snapshot, finished_rows, wave_snapshots

log = logging.getLogger("karman.controller")

ACTIVE = ("pending", "running")
RULE_AL = active_learning.RULE
DEFAULT_RUN_SECONDS = 0.05  # chunk sizing before any run of the campaign has finished
SMALLEST_CHUNK_S = 0.15  # the last wave's chunks shrink to about this much flying


def counts(session: Session, campaign_id: int) -> dict[str, int]:
    """Run counts of the campaign's own runs (not re-runs) by status, and success/failure."""
    stmt = (
        select(
            Run.status,
            func.count(),
            func.sum(case((Run.outcome == "success", 1), else_=0)),
        )
        .where(Run.campaign_id == campaign_id, Run.rerun_number == 0)
        .group_by(Run.status)
    )
    out = dict.fromkeys(("queued", "running", "done", "error", "cancelled", "success"), 0)
    for status, n, ok in session.execute(stmt):
        out[status] = int(n)
        if status in ("done", "error"):
            out["success"] += int(ok or 0)
    out["failure"] = out["done"] + out["error"] - out["success"]
    return out


def _store_counts(c: Campaign, n: dict[str, int]) -> None:
    c.n_queued, c.n_running, c.n_done = n["queued"], n["running"], n["done"]
    c.n_error, c.n_cancelled = n["error"], n["cancelled"]
    c.n_success, c.n_failure = n["success"], n["failure"]


def mean_run_seconds(session: Session, c: Campaign) -> float:
    """Mean flight time of the campaign's latest finished runs, else of the latest runs of
    earlier campaigns of the same vehicle, else a default (chunk sizing only)."""
    for where in (Run.campaign_id == c.id, Campaign.vehicle_id == c.vehicle_id):
        recent = (
            select(Run.duration_s)
            .join(Campaign, Campaign.id == Run.campaign_id)
            .where(where, Run.status == "done", Run.duration_s.is_not(None))
            .order_by(Run.id.desc())
            .limit(200)
            .subquery()
        )
        mean = session.scalar(select(func.avg(recent.c.duration_s)))
        if mean:
            return float(mean)
    return DEFAULT_RUN_SECONDS


def chunk_size(session: Session, c: Campaign, per_run: float | None = None) -> int:
    """Runs per message: about ``chunk_seconds`` of flying (messages, claims and controller steps
    cost a few tens of milliseconds each, so a chunk must be long against that). ``per_run``:
    the mean flight time when the caller has it already."""
    if c.kind == "optimization":
        return 1  # one design per message, so every worker gets one
    settings = get_settings()
    if per_run is None:
        per_run = mean_run_seconds(session, c)
    size = min(settings.max_chunk_runs, max(1, round(settings.chunk_seconds / max(per_run, 1e-4))))
    # A sequential campaign has one wave in flight at a time (an active-learning one a batch):
    # split it finer for the workers.
    if (c.config.get("stopping") or {}).get("rule") in ("sequential", RULE_AL):
        wave = int(c.config.get("wave_size", 100))
        size = min(size, max(1, math.ceil(wave / 4)))
    return int(size)


def busy_workers(session: Session, c: Campaign) -> int:
    """Workers that held or finished runs of the campaign in the last minute (at least 2, the
    embedded default, before any has): the worker count the dispatch plans for."""
    since = utcnow() - timedelta(seconds=60)
    n = session.scalar(
        select(func.count(func.distinct(Run.worker))).where(
            Run.campaign_id == c.id,
            Run.worker.is_not(None),
            or_(Run.status == "running", Run.finished_at >= since),
        )
    )
    return max(2, int(n or 0))


class _Dispatch:
    """The chunk-sizing inputs of one controller step, each queried at most once."""

    def __init__(self, session: Session, c: Campaign) -> None:
        self.session, self.c = session, c

    @cached_property
    def per_run(self) -> float:
        return mean_run_seconds(self.session, self.c)

    @cached_property
    def size(self) -> int:
        return chunk_size(self.session, self.c, self.per_run)

    @cached_property
    def workers(self) -> int:
        return busy_workers(self.session, self.c)

    def chunks(self, ids: list[int]) -> list[list[int]]:
        """``ids`` in chunks; the campaign's last runs in shrinking ones, so no worker idles long
        at the very end while another finishes a big one."""
        if self.c.next_index < self.c.planned_runs:
            return chunked(ids, self.size)
        smallest = round(SMALLEST_CHUNK_S / max(self.per_run, 1e-4))
        return tapered(ids, self.size, self.workers, smallest)


def create_runs(session: Session, c: Campaign, count: int) -> list[int]:
    """Insert the next ``count`` run rows (``queued``) and return their ids in index order."""
    if count <= 0:
        return []
    now = utcnow()
    start = c.next_index
    rows = [
        {
            "campaign_id": c.id,
            "index": i,
            "rerun_number": 0,
            "seed": c.seed,
            "status": "queued",
            "attempts": 0,
            "dispatched_at": now,
        }
        for i in range(start, start + count)
    ]
    ids = session.scalars(insert(Run).returning(Run.id, sort_by_parameter_order=True), rows).all()
    c.next_index = start + count
    return list(ids)


def _snapshot(session: Session, c: Campaign) -> dict[str, Any]:
    snap = compute_snapshot(session, c)
    store_snapshot(session, c, snap)
    return snap


def _wave_snapshots(session: Session, c: Campaign, wave: int) -> None:
    """The current snapshot, and a history row for every wave boundary passed since the last step
    (one chunk can span several waves), so the history has a point every ``wave`` runs whatever
    the chunk size."""
    rows = finished_rows(session, c.id)
    first = c.wave + 1  # the first boundary, in waves, this campaign has no row for yet
    for snap in wave_snapshots(rows, c, list(range(first * wave, len(rows), wave))):
        _add_history(session, c, snap, wave=snap["runs"] // wave - 1)
    store_snapshot(session, c, compute_snapshot(session, c, rows))
    # Waves count dispersed runs, as the rows do (not the nominal run 0 or re-runs).
    c.wave = max(c.wave, len(rows) // wave)


def store_snapshot(session: Session, c: Campaign, snap: dict[str, Any]) -> None:
    """Make ``snap`` the campaign's current snapshot and keep one history row per run count."""
    _add_history(session, c, snap)
    c.snapshot = snap
    c.verdict = snap["verdict"]["status"]


def _add_history(
    session: Session, c: Campaign, snap: dict[str, Any], wave: int | None = None
) -> None:
    """Store ``snap`` as the history row for its run count, unless that count has one
    (``wave``: the row's wave number, by default the campaign's current one)."""
    v = snap["verdict"]
    exists = session.scalar(
        select(Snapshot.id).where(Snapshot.campaign_id == c.id, Snapshot.runs == snap["runs"])
    )
    if exists is None:
        session.add(
            Snapshot(
                campaign_id=c.id,
                wave=c.wave if wave is None else wave,
                runs=snap["runs"],
                failures=snap["failures"],
                errors=snap["errors"],
                consumer_risk=v.get("consumer_risk"),
                ci_low=v.get("ci_low"),
                ci_high=v.get("ci_high"),
                verdict=v["status"],
                data=snap,
            )
        )


def _finish(c: Campaign, status: str, message: str | None = None) -> None:
    c.status = status
    c.finished_at = utcnow()
    if message:
        c.message = message


def _cancel_unfinished(session: Session, c: Campaign) -> None:
    """Cancel means stop: queued runs and those a worker is flying become ``cancelled`` now, so
    the counts are final at once (a flying run's result is not written later: results land only
    on unfinished rows, and the worker's chunk stops at its next result batch)."""
    session.execute(
        update(Run)
        .where(Run.campaign_id == c.id, Run.status.in_(("queued", "running")))
        .values(status="cancelled", finished_at=utcnow())
    )


def _monte_carlo(session: Session, c: Campaign, n: dict[str, int], plan: _Dispatch) -> list[int]:
    """One controller step of a Monte Carlo campaign; returns run ids to dispatch."""
    cfg = c.config
    wave = int(cfg.get("wave_size", 100))
    planned = int(c.planned_runs)
    finished = n["done"] + n["error"]
    outstanding = n["queued"] + n["running"]

    if (cfg.get("stopping") or {}).get("rule") == "sequential":
        if outstanding:
            return []
        if c.next_index > 0:
            snap = _snapshot(session, c)
            c.wave += 1
            if snap["sequential"]["status"] != "continue" or c.next_index >= planned:
                _finish(c, "completed")
                return []
        # the first wave holds the nominal run 0 and `wave` dispersed runs
        count = min(wave + (1 if c.next_index == 0 else 0), planned - c.next_index)
        return create_runs(session, c, count)

    # fixed N: snapshots every wave; runs created ahead so every worker has a chunk and one more
    # waits in the queue (prefetch 1: a worker only fetches its next message when it is done).
    if c.next_index >= planned and not outstanding:
        _wave_snapshots(session, c, wave)
        _finish(c, "completed")
        return []
    if finished - 1 >= (c.wave + 1) * wave:  # less the nominal run 0
        _wave_snapshots(session, c, wave)
    left = planned - c.next_index
    ahead = (plan.workers + 1) * plan.size
    if left <= 0 or outstanding >= ahead:
        return []
    count = ahead - outstanding
    if left - count < ahead:
        count = left  # the rest goes out now, all of it in the tapered last dispatch
    return create_runs(session, c, count)


def _sweep(session: Session, c: Campaign, n: dict[str, int]) -> list[int]:
    """One controller step of a sweep: create every grid point's run at once (inputs resolved
    and stored), then finish when none is outstanding."""
    if c.next_index == 0:
        from worker.context import effective_vehicle
        from worker.sweep import grid, run_inputs

        vehicle = effective_vehicle(c.vehicle.data, c.config)
        points = grid(c.config)[: int(c.planned_runs)]
        ids = create_runs(session, c, len(points))
        for run_id, (i, point) in zip(ids, enumerate(points), strict=True):
            session.execute(
                update(Run)
                .where(Run.id == run_id)
                .values(inputs=run_inputs(vehicle, int(c.seed), i, point))
            )
        return ids
    if not n["queued"] + n["running"]:
        c.wave = 1
        _finish(c, "completed")
    return []


def step(session: Session, campaign_id: int) -> list[list[int]]:
    """One serialised controller step inside the caller's write transaction.

    Returns the chunks of run ids to dispatch after commit.
    """
    c = session.get(Campaign, campaign_id, with_for_update=True, populate_existing=True)
    if c is None or c.status not in ACTIVE:
        return []
    n = counts(session, c.id)
    _store_counts(c, n)
    c.updated_at = utcnow()
    if c.cancel_requested:
        _cancel_unfinished(session, c)
        n = counts(session, c.id)
        _store_counts(c, n)
        if n["done"] + n["error"] and not active_learning.is_active_learning(c.config):
            _snapshot(session, c)  # an active-learning campaign keeps its last estimate
        _finish(c, "cancelled", "cancelled on request")
        return []
    if c.status == "pending":
        c.status = "running"
        c.started_at = utcnow()
    if c.kind == "monte_carlo" and active_learning.is_active_learning(c.config):
        return []  # the estimator is stepped after commit, outside the lock (advance)
    plan = _Dispatch(session, c)
    if c.kind == "monte_carlo":
        ids = _monte_carlo(session, c, n, plan)
    elif c.kind == "sweep":
        ids = _sweep(session, c, n)
    elif c.kind == "optimization":
        optimization.step(session, c, n)  # proposals are made after commit, outside the lock
        return []
    else:
        _finish(c, "failed", f"{c.kind} campaigns are not available yet")
        return []
    if not ids:
        return []
    _store_counts(c, counts(session, c.id))
    return plan.chunks(ids)


def advance(campaign_id: int) -> int:
    """Run one controller step and dispatch what it created; return the number of new runs."""
    with session_scope(write=True) as s:
        chunks = step(s, campaign_id)
        kind, config = s.execute(
            select(Campaign.kind, Campaign.config).where(Campaign.id == campaign_id)
        ).one_or_none() or (None, None)
    if chunks:
        send_chunks(chunks)
    if kind == "optimization":
        return optimization.propose_and_dispatch(campaign_id)
    if kind == "monte_carlo" and active_learning.is_active_learning(config):
        return active_learning.propose_and_dispatch(campaign_id)
    return sum(len(chunk) for chunk in chunks)


def active_campaigns() -> list[int]:
    """Ids of campaigns still pending or running."""
    with session_scope() as s:
        return list(s.scalars(select(Campaign.id).where(Campaign.status.in_(ACTIVE))))
