"""The runner and the sweeper on a private SQLite database: a run that flies longer than the
heartbeat's staleness limit keeps its heartbeat and is never re-queued (so never flown twice at
once); cancel means stop: the runs of a cancelled campaign are never claimed, re-queued or re-sent,
the queued and flying ones become ``cancelled`` at the cancel, and a result that arrives after it
is not written, so the counts stored at the cancel are final and true."""

from __future__ import annotations

import threading
import time

import pytest
from sqlalchemy import select

from db.models import Base, Campaign, Run, Vehicle, utcnow
from db.session import get_engine, session_scope
from db.settings import get_settings
from sim_core.montecarlo import RunOutcome
from worker import controller, runner, sweeper

STALE_S = 0.4  # heartbeat staleness limit in these tests


@pytest.fixture
def database(tmp_path, monkeypatch):
    monkeypatch.setenv("KARMAN_HOME", str(tmp_path))
    monkeypatch.setenv("KARMAN_HEARTBEAT_STALE_S", str(STALE_S))
    monkeypatch.delenv("KARMAN_DATABASE_URL", raising=False)
    get_settings.cache_clear()
    Base.metadata.create_all(get_engine())
    yield
    get_engine().dispose()
    get_settings.cache_clear()


def _campaign(runs: int, **values) -> tuple[int, list[int]]:
    """A running Monte Carlo campaign with ``runs`` queued runs; (campaign id, run ids)."""
    with session_scope(write=True) as s:
        v = Vehicle(name="v", content_hash=f"{time.time_ns():064d}", data={}, sim_core_version="t")
        s.add(v)
        s.flush()
        c = Campaign(
            kind="monte_carlo",
            vehicle_id=v.id,
            config={"wave_size": 10, "requirement": {"reliability": 0.9, "consumer_risk": 0.1}},
            seed=1,
            planned_runs=runs,
            next_index=runs,
            status="running",
            sim_core_version="t",
            **values,
        )
        s.add(c)
        s.flush()
        ids = []
        for i in range(runs):
            r = Run(campaign_id=c.id, index=i, rerun_number=0, seed=1, status="queued", attempts=0)
            s.add(r)
            s.flush()
            ids.append(r.id)
        return c.id, ids


def _outcome(index: int) -> RunOutcome:
    return RunOutcome(index, {}, {"apogee_m": 1000.0}, "ok", None, True)


def _statuses(ids: list[int]) -> list[tuple[str, int]]:
    with session_scope() as s:
        rows = s.execute(select(Run.status, Run.attempts).where(Run.id.in_(ids)).order_by(Run.id))
        return [tuple(r) for r in rows]


def test_a_flight_longer_than_the_staleness_limit_keeps_its_heartbeat(database) -> None:
    _, ids = _campaign(1)
    flight_s = 4 * STALE_S
    requeued = []
    stop = threading.Event()

    def sweep_often() -> None:  # the sweeper, far more often than the beat would run it
        while not stop.is_set():
            requeued.append(sweeper.requeue_stale())
            time.sleep(0.05)

    def slow_fly(vehicle, base_dir, spec, seed, index, **kw):  # noqa: ANN001, ANN003
        time.sleep(flight_s)  # releases the GIL, as the compiled flight core does (nogil)
        return _outcome(index)

    t = threading.Thread(target=sweep_often)
    t.start()
    try:
        runner.fly_chunk(ids, "w1", fly=slow_fly)
    finally:
        stop.set()
        t.join()
    assert len(requeued) > flight_s / 0.05 / 2  # the sweeper did look, many times
    assert sum(requeued) == 0
    assert _statuses(ids) == [("done", 1)]


def test_a_silent_worker_s_run_is_still_requeued(database) -> None:
    """The heartbeat thread does not hide a lost worker: a run claimed and then left alone goes
    stale and is re-queued as before."""
    _, ids = _campaign(1)
    assert len(runner.claim(ids, "w1")) == 1
    time.sleep(STALE_S * 1.5)
    assert sweeper.requeue_stale() == 1
    assert _statuses(ids) == [("queued", 1)]


def test_runs_of_a_campaign_asked_to_cancel_are_never_claimed(database) -> None:
    _, ids = _campaign(3, cancel_requested=True)
    assert runner.claim(ids, "w1") == []
    assert [s for s, _ in _statuses(ids)] == ["queued"] * 3
    assert sweeper.resend_lost(0) == 0  # nor re-sent
    assert sweeper.cancel_orphans() == 3  # the sweep cancels them instead
    assert [s for s, _ in _statuses(ids)] == ["cancelled"] * 3


def test_stale_runs_of_a_stopped_campaign_are_cancelled_not_requeued(database) -> None:
    cid, ids = _campaign(2)
    runner.claim(ids, "w1")
    with session_scope(write=True) as s:
        s.get(Campaign, cid).status = "failed"
    time.sleep(STALE_S * 1.5)
    assert sweeper.requeue_stale() == 0
    assert sweeper.cancel_orphans() == 2
    assert [s for s, _ in _statuses(ids)] == ["cancelled"] * 2


def test_cancel_stops_flying_runs_and_its_counts_are_final(database) -> None:
    cid, ids = _campaign(6)
    held = runner.claim(ids[:4], "w1")  # a worker is flying runs 0..3; 4 and 5 are queued
    assert len(held) == 4
    runner._flush([(ids[0], runner.error_values("x", "t") | {"status": "done"})], [], "w1", {cid})
    with session_scope(write=True) as s:
        s.get(Campaign, cid).cancel_requested = True
        controller.step(s, cid)
    with session_scope() as s:
        c = s.get(Campaign, cid)
        stored = (c.status, c.n_done, c.n_running, c.n_queued, c.n_cancelled)
    assert stored == ("cancelled", 1, 0, 0, 5)
    # The worker's next batch arrives after the cancel: its results are not written, and it
    # learns of the cancel from the same batch.
    late = [(i, runner.error_values("late", "t") | {"status": "done"}) for i in ids[1:4]]
    assert runner._flush(late, [], "w1", {cid}) is True
    assert [s for s, _ in _statuses(ids)] == ["done"] + ["cancelled"] * 5
    with session_scope() as s:
        assert controller.counts(s, cid)["cancelled"] == 5


def test_a_rerun_of_a_finished_campaign_may_still_fly(database) -> None:
    cid, ids = _campaign(1)
    with session_scope(write=True) as s:
        s.get(Campaign, cid).status = "completed"
        r = Run(
            campaign_id=cid,
            index=0,
            rerun_number=1,
            seed=1,
            status="queued",
            attempts=0,
            dispatched_at=utcnow(),
        )
        s.add(r)
        s.flush()
        rerun_id = r.id
    assert sweeper.cancel_orphans() == 1  # the campaign's own leftover run, not the re-run
    assert [r.id for r in runner.claim([rerun_id], "w1")] == [rerun_id]
