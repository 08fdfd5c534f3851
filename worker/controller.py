"""The campaign controller: a task, not a daemon (docs/architecture.md §4.3).

It runs after every chunk, on every beat tick and when a campaign is created, and each time
decides what comes next from the database alone: create and dispatch the next wave of runs, take
the qualification snapshot when a wave completes, apply the stopping rule, finish or cancel.
Calls for one campaign are serialised: on Postgres by a row lock on the campaign
(``SELECT … FOR UPDATE``, blocking: the next call sees what the previous one wrote), on SQLite by
the single write lock its write sessions take at ``BEGIN IMMEDIATE``.

The controller keeps what every campaign shares (the lock, counts, cancel, start) and dispatches
the rest to one strategy module per kind of campaign, each with the same locked step
``step(session, campaign, counts, plan) -> run ids`` and, for those that propose after commit,
``propose_and_dispatch(campaign_id) -> new runs``:

* ``worker/monte_carlo.py``: Monte Carlo with the ``fixed`` or ``sequential`` stopping rule;
* ``worker/active_learning.py``: Monte Carlo with ``active_learning`` (AK-MCS). The locked step
  does nothing; once no run is outstanding the estimator is stepped after commit, outside the
  lock, and creates the next batch of chosen points or finishes the campaign;
* ``worker/optimization.py``: the locked step records progress, proposals come after commit;
* ``worker/sweep.py``: every grid point's run at once.

The strategies import the shared helpers from ``worker/runs.py`` and ``worker/snapshot.py``,
never this module.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import NamedTuple

from sqlalchemy import select, update
from sqlalchemy.orm import Session

from db.models import Campaign, Run, utcnow
from db.session import session_scope
from worker import active_learning, monte_carlo, optimization, sweep
from worker.dispatch import send_chunks
from worker.runs import ChunkPlan, counts, finish, store_counts

log = logging.getLogger("karman.controller")

ACTIVE = ("pending", "running")


class Strategy(NamedTuple):
    """What the controller calls for one kind of campaign."""

    #: The locked step: ``(session, campaign, counts, plan) -> run ids to dispatch``.
    step: Callable[[Session, Campaign, dict[str, int], ChunkPlan], list[int]]
    #: After commit, outside the lock: ``campaign_id -> new runs`` (None: nothing to do).
    after_commit: Callable[[int], int] | None = None


#: The strategy of each campaign kind.
STRATEGIES = {
    "monte_carlo": Strategy(monte_carlo.step),
    "optimization": Strategy(optimization.step, optimization.propose_and_dispatch),
    "sweep": Strategy(sweep.step),
}
#: A Monte Carlo campaign with the active-learning stopping rule.
ACTIVE_LEARNING = Strategy(active_learning.step, active_learning.propose_and_dispatch)


def strategy_of(kind: str | None, config: dict | None) -> Strategy | None:
    """The strategy of a campaign kind (an active-learning Monte Carlo campaign has its own), or
    None for a kind that is not available."""
    if kind == "monte_carlo" and active_learning.is_active_learning(config):
        return ACTIVE_LEARNING
    return STRATEGIES.get(kind or "")


def _cancel_unfinished(session: Session, c: Campaign) -> None:
    """Cancel means stop: queued runs and those a worker is flying become ``cancelled`` now, so
    the counts are final at once (a flying run's result is not written later: results land only
    on unfinished rows, and the worker's chunk stops at its next result batch)."""
    session.execute(
        update(Run)
        .where(Run.campaign_id == c.id, Run.status.in_(("queued", "running")))
        .values(status="cancelled", finished_at=utcnow())
    )


def step(session: Session, campaign_id: int) -> list[list[int]]:
    """One serialised controller step inside the caller's write transaction.

    Returns the chunks of run ids to dispatch after commit.
    """
    c = session.get(Campaign, campaign_id, with_for_update=True, populate_existing=True)
    if c is None or c.status not in ACTIVE:
        return []
    n = counts(session, c.id)
    store_counts(c, n)
    c.updated_at = utcnow()
    if c.cancel_requested:
        _cancel_unfinished(session, c)
        n = counts(session, c.id)
        store_counts(c, n)
        if n["done"] + n["error"] and not active_learning.is_active_learning(c.config):
            monte_carlo.take_snapshot(session, c)  # active learning keeps its last estimate
        finish(c, "cancelled", "cancelled on request")
        return []
    if c.status == "pending":
        c.status = "running"
        c.started_at = utcnow()
    strategy = strategy_of(c.kind, c.config)
    if strategy is None:
        finish(c, "failed", f"{c.kind} campaigns are not available yet")
        return []
    plan = ChunkPlan(session, c)
    ids = strategy.step(session, c, n, plan)
    if not ids:
        return []
    store_counts(c, counts(session, c.id))
    return plan.chunks(ids)


def advance(campaign_id: int) -> int:
    """Run one controller step and dispatch what it created; return the number of new runs
    (for a strategy that proposes after commit, the runs it proposed)."""
    with session_scope(write=True) as s:
        chunks = step(s, campaign_id)
        kind, config = s.execute(
            select(Campaign.kind, Campaign.config).where(Campaign.id == campaign_id)
        ).one_or_none() or (None, None)
    if chunks:
        send_chunks(chunks)
    strategy = strategy_of(kind, config)
    if strategy is not None and strategy.after_commit is not None:
        return strategy.after_commit(campaign_id)
    return sum(len(chunk) for chunk in chunks)


def active_campaigns() -> list[int]:
    """Ids of campaigns still pending or running."""
    with session_scope() as s:
        return list(s.scalars(select(Campaign.id).where(Campaign.status.in_(ACTIVE))))
