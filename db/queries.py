"""Queries of the runs table that several parts of the service share.

The *finished dispersed runs* of a campaign are the ones every statistic of a Monte Carlo
campaign counts (docs/architecture.md §4.1): the campaign's own runs (``rerun_number`` 0, never a
re-run), index ≥ 1 (run 0 is the nominal flight), finished as ``done`` or ``error`` (an ``error``
run is a failure).
"""

from __future__ import annotations

from typing import Any

from sqlalchemy import ColumnElement, func, select
from sqlalchemy.orm import Session

from db.models import Run

#: Execution statuses of a finished run that counts (``cancelled`` ones never count).
COUNTED_STATUSES = ("done", "error")


def finished_dispersed_runs(
    session: Session,
    campaign_id: int,
    *columns: Any,
    where: tuple[ColumnElement[bool], ...] = (),
) -> list[Any]:
    """``columns`` (attributes of :class:`~db.models.Run`) of the campaign's finished dispersed
    runs in index order, as rows; ``where``: further conditions on the runs."""
    stmt = (
        select(*columns)
        .where(
            Run.campaign_id == campaign_id,
            Run.rerun_number == 0,
            Run.index >= 1,
            Run.status.in_(COUNTED_STATUSES),
            *where,
        )
        .order_by(Run.index)
    )
    return list(session.execute(stmt))


def finished_run_count(session: Session, campaign_id: int) -> int:
    """How many of the campaign's own runs (the nominal run 0 included) have finished as ``done``
    or ``error``: it changes whenever a result lands, so it keys the caches of derived reads."""
    n = session.scalar(
        select(func.count()).where(
            Run.campaign_id == campaign_id,
            Run.rerun_number == 0,
            Run.status.in_(COUNTED_STATUSES),
        )
    )
    return int(n or 0)
