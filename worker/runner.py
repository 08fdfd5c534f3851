"""Flying a chunk of runs: claim, fly one by one, record each result idempotently.

Idempotency (docs/architecture.md §5.2): a run row is claimed only while it is ``queued`` or
``running`` with a stale heartbeat, and a result is written only while the row is still
unfinished, so a chunk delivered twice (Redis redelivery, a sweeper re-send, a task re-run after
its worker was killed) skips runs another delivery finished and never counts a run twice: counts
are always derived from the one row per (campaign, index).

Heartbeats: a thread refreshes the heartbeat of the runs the chunk still holds every
``heartbeat_stale_s / 4`` seconds *while* a flight is in the air (the compiled flight core releases
the GIL), so a slow run is never mistaken for a lost one and flown twice at once; the result batches
refresh it too. Cancel: runs of a campaign that is no longer pending/running, or was asked to
cancel, are never claimed; the API marks a cancelled campaign's queued and running runs
``cancelled`` at once (a result arriving later is not written, since results only land on
unfinished rows) and the chunk stops at its next result batch, at most ``FLUSH_S`` later.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
from collections.abc import Callable
from datetime import timedelta

from sqlalchemy import and_, bindparam, or_, select, update

from db.models import Campaign, Run, utcnow
from db.session import session_scope
from db.settings import get_settings
from worker.active_learning import AL_KEY
from worker.active_learning import split as split_al
from worker.context import context_for
from worker.optimization import evaluate_values
from worker.records import outcome_values, summary_columns
from worker.sweep import SWEEP_KEY, run_spec, split
from worker.version import sim_core_version

log = logging.getLogger("karman.worker")

FlyFn = Callable[..., object]
FLUSH_S = 1.0  # seconds between result batches (and heartbeats) within a chunk
ACTIVE = ("pending", "running")


def worker_name(hostname: str | None = None) -> str:
    """``<celery hostname or host>:<pid>`` (recorded on each run it claims)."""
    return f"{hostname or socket.gethostname()}:{os.getpid()}"[:200]


def _fly_function() -> FlyFn:
    from sim_core.montecarlo import run_flight

    return run_flight


def claim(run_ids: list[int], worker: str) -> list[Run]:
    """Mark the chunk's runnable runs ``running`` for this worker; return them by index.

    Runs that already gave up (``max_attempts`` claims without a result: they keep killing their
    worker or hitting the time limit) become ``error`` runs instead of being flown again.
    """
    settings = get_settings()
    now = utcnow()
    stale = now - timedelta(seconds=settings.heartbeat_stale_s)
    runnable = and_(
        Run.id.in_(run_ids),
        or_(Run.status == "queued", and_(Run.status == "running", Run.heartbeat_at < stale)),
        may_fly(),
    )
    with session_scope(write=True) as s:
        s.execute(
            update(Run)
            .where(runnable, Run.attempts >= settings.max_attempts)
            .values(
                status="error",
                outcome="failure",
                reasons=["sim_error"],
                error=f"gave up after {settings.max_attempts} attempts "
                "(the worker was lost or the time limit was hit each time)",
                finished_at=now,
            )
        )
        ids = s.scalars(
            update(Run)
            .where(runnable)
            .values(
                status="running",
                worker=worker,
                heartbeat_at=now,
                started_at=now,
                attempts=Run.attempts + 1,
            )
            .returning(Run.id)
        ).all()
        if not ids:
            return []
        rows = s.scalars(select(Run).where(Run.id.in_(ids)).order_by(Run.campaign_id, Run.index))
        return list(rows)


def may_fly():  # noqa: ANN201
    """Where-clause of the runs that may still be flown: those of campaigns that are pending or
    running and not asked to cancel, and re-runs (asked for one by one, after a campaign ended,
    and never counted in it). A cancelled campaign's runs are never claimed, re-queued or
    re-sent."""
    live = select(Campaign.id).where(
        Campaign.status.in_(ACTIVE), Campaign.cancel_requested.is_(False)
    )
    return or_(Run.rerun_number > 0, Run.campaign_id.in_(live))


class Heartbeat:
    """Refreshes ``heartbeat_at`` of the runs this worker holds, from a daemon thread, every
    ``interval`` seconds until stopped: the sweeper re-queues only runs whose worker went silent,
    never one that is still flying a long flight."""

    def __init__(self, ids: list[int], worker: str, interval: float) -> None:
        self.ids, self.worker, self.interval = list(ids), worker, interval
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, name="karman-heartbeat", daemon=True)

    def __enter__(self) -> Heartbeat:
        if self.ids:
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=10)

    def _beat(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                with session_scope(write=True) as s:
                    s.execute(
                        update(Run)
                        .where(
                            Run.id.in_(self.ids),
                            Run.status == "running",
                            Run.worker == self.worker,
                        )
                        .values(heartbeat_at=utcnow())
                    )
            except Exception:  # noqa: BLE001 — a missed beat is retried; the flight goes on
                log.warning("heartbeat of %d runs failed; retrying", len(self.ids), exc_info=True)


def heartbeat_interval() -> float:
    """Seconds between heartbeats: a quarter of the staleness limit, so three may be missed."""
    return max(0.05, get_settings().heartbeat_stale_s / 4.0)


def _result_statement(keys: list[str]):  # noqa: ANN202
    """Executemany UPDATE of finished runs, only where the row is still unfinished."""
    t = Run.__table__
    return (
        update(t)
        .where(t.c.id == bindparam("b_id"), or_(t.c.status == "queued", t.c.status == "running"))
        .values({k: bindparam(k) for k in keys})
    )


def _flush(
    results: list[tuple[int, dict]], remaining: list[int], worker: str, campaign_ids: set[int]
) -> bool:
    """Write a batch of results in one transaction (each only if its row is still unfinished),
    refresh the heartbeat of the runs this worker still holds, and return whether any of the
    chunk's campaigns was asked to cancel. Batching keeps the database cost per run far below the
    cost of a flight (a few milliseconds), and idempotency is per row as before."""
    now = utcnow()
    with session_scope(write=True) as s:
        if results:
            rows = [
                {"b_id": run_id, "finished_at": now, "heartbeat_at": now, **values}
                for run_id, values in results
            ]
            s.execute(_result_statement([k for k in rows[0] if k != "b_id"]), rows)
        if remaining:
            s.execute(
                update(Run)
                .where(Run.id.in_(remaining), Run.status == "running", Run.worker == worker)
                .values(heartbeat_at=now)
            )
        flags = s.scalars(select(Campaign.cancel_requested).where(Campaign.id.in_(campaign_ids)))
        return any(flags)


def _cancel(ids: list[int], worker: str) -> None:
    with session_scope(write=True) as s:
        s.execute(
            update(Run)
            .where(Run.id.in_(ids), Run.status.in_(("queued", "running")))
            .values(status="cancelled", finished_at=utcnow())
        )


def release(ids: list[int], worker: str) -> None:
    """Give runs back (``queued``, never dispatched) so the sweeper sends them again at once."""
    if not ids:
        return
    with session_scope(write=True) as s:
        s.execute(
            update(Run)
            .where(Run.id.in_(ids), Run.status == "running", Run.worker == worker)
            .values(status="queued", worker=None, dispatched_at=None)
        )


def error_values(message: str, version: str) -> dict:
    """Row values of a run that failed outside the flight core (same keys as a flown run)."""
    values = {
        "status": "error",
        "outcome": "failure",
        "reasons": ["sim_error"],
        "error": message[:4000],
        "inputs": None,
        "duration_s": None,
        "sim_core_version": version,
    }
    values.update(summary_columns(None))
    return values


def fly_chunk(run_ids: list[int], worker: str, fly: FlyFn | None = None) -> set[int]:
    """Fly the runnable runs among ``run_ids``; return the campaigns touched (for the controller).

    A flight that raises or produces non-finite values is recorded as an ``error`` run with its
    reason by ``run_flight`` itself; anything escaping it here is recorded the same way, so one bad
    flight never stops the chunk or the campaign. Results are written in batches about every
    ``FLUSH_S`` seconds (and at the end); the heartbeat and the cancel flag go with each batch.
    """
    fly = fly or _fly_function()
    runs = claim(run_ids, worker)
    ids = [r.id for r in runs]
    with Heartbeat(ids, worker, heartbeat_interval()):
        return _fly_claimed(runs, ids, worker, fly)


def _fly_claimed(runs: list[Run], ids: list[int], worker: str, fly: FlyFn) -> set[int]:
    touched = {r.campaign_id for r in runs}
    version = sim_core_version()
    results: list[tuple[int, dict]] = []
    last_flush = time.monotonic()
    for i, run in enumerate(runs):
        try:
            values = _run_values(run, fly, version)
        except Exception as exc:  # noqa: BLE001 — recorded, the chunk goes on
            if _is_time_limit(exc):
                _flush(results, [], worker, touched)
                release(ids[i:], worker)
                raise
            log.exception("run %s failed outside the flight core", run.id)
            values = error_values(f"{type(exc).__name__}: {exc}", version)
        results.append((run.id, values))
        last = i + 1 == len(ids)
        if not last and time.monotonic() - last_flush < FLUSH_S:
            continue
        remaining = ids[i + 1 :]  # built only when a batch is written
        cancelled = _flush(results, remaining, worker, touched)
        results = []
        last_flush = time.monotonic()
        if cancelled and remaining:
            _cancel(remaining, worker)
            break
    return touched


def _run_values(run: Run, fly: FlyFn, version: str) -> dict:
    """Fly one run (a dispersed flight, or an optimisation design) and return its row values."""
    ctx = context_for(run.campaign_id)
    if ctx.kind == "optimization":
        design = (run.inputs or {}).get("design") or {}
        return evaluate_values(design, ctx.vehicle, version)
    spec, inputs, extra = ctx.spec, run.inputs, None
    if ctx.kind == "sweep":
        inputs, point = split(run.inputs)
        spec, extra = run_spec(ctx.spec, point), (SWEEP_KEY, point)
    elif inputs and AL_KEY in inputs:
        inputs, point = split_al(run.inputs)
        extra = (AL_KEY, point)
    t0 = time.perf_counter()
    # confine_files: the run reads only the campaign's own files (ctx.base_dir) and shipped
    # sites, whatever its stored or dispersed vehicle and spec name (defence in depth: the API
    # checked them at creation).
    outcome = fly(
        ctx.vehicle,
        ctx.base_dir,
        spec,
        ctx.seed,
        run.index,
        options=ctx.options,
        inputs=inputs,
        confine_files=True,
    )
    values = outcome_values(outcome, time.perf_counter() - t0, version)
    if extra is not None:  # keep the grid / chosen point with the run (API, dashboard, controller)
        key, point = extra
        values["inputs"] = {**(values["inputs"] or inputs or {}), key: point}
    return values


def _is_time_limit(exc: BaseException) -> bool:
    from billiard.exceptions import SoftTimeLimitExceeded

    return isinstance(exc, SoftTimeLimitExceeded)
