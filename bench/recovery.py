"""Recovery times of the service, measured on a real embedded stack (SQLite + filesystem broker,
2 workers, beat) or on Redis + Postgres (``--backend redis-postgres``). Prints figures; asserts
nothing. The stack runs with short intervals (heartbeat stale after 6 s, sweep every 2 s, lost
messages after 4 s, as the integration tests do) so that one pass takes about a minute; the
defaults (120 s, 10 s, 30 s) scale the first two figures accordingly.

* worker kill -9: from the SIGKILL of one worker (mid-campaign) until every run it held is
  finished by the other worker — the staleness limit plus a sweep, plus the flying;
* API kill -9: from the SIGKILL of the API until a new API process answers ``/health`` 200;
* cancel: the cancel request's own latency (its answer carries the final counts), and the time
  until no worker holds a run of the campaign any more.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import tempfile
import time
import uuid
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from api.stack import Stack, fast_recovery_env, fast_vehicle_payload, free_port  # noqa: E402

TOKEN = "bench-recovery-token"
SLOW = {"max_step_s": 0.02}  # ~20-40 ms flights, so a campaign lasts long enough to interrupt


def _rows(db_url: str, campaign_id: int) -> list[tuple]:
    from sqlalchemy import create_engine, text

    engine = create_engine(db_url)
    try:
        with engine.connect() as conn:
            return list(
                conn.execute(
                    text("SELECT id, status, worker FROM runs WHERE campaign_id = :c"),
                    {"c": campaign_id},
                )
            )
    finally:
        engine.dispose()


def _wait(predicate, timeout: float, step: float = 0.1) -> float:  # noqa: ANN001
    """Seconds until ``predicate()`` holds (raises after ``timeout``)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return time.monotonic() - t0
        time.sleep(step)
    raise TimeoutError("condition not reached")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", choices=("embedded", "redis-postgres"), default="embedded")
    args = ap.parse_args()
    home = Path(tempfile.mkdtemp(prefix="karman-recovery-"))
    env = fast_recovery_env(home, TOKEN, f"bench-{uuid.uuid4().hex[:8]}")
    db_url = f"sqlite:///{home / 'karman.db'}"
    drop = None
    if args.backend == "redis-postgres":
        from sqlalchemy import create_engine, text

        name = f"karman_bench_{uuid.uuid4().hex[:8]}"
        admin = create_engine(
            "postgresql+psycopg://postgres@127.0.0.1:5432/postgres", isolation_level="AUTOCOMMIT"
        )
        with admin.connect() as conn:
            conn.execute(text(f'CREATE DATABASE "{name}"'))
        db_url = f"postgresql+psycopg://postgres@127.0.0.1:5432/{name}"

        def drop() -> None:
            with admin.connect() as conn:
                conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
            admin.dispose()

        env.update(KARMAN_DATABASE_URL=db_url, KARMAN_BROKER_URL="redis://127.0.0.1:6379/14")
    stack = Stack(env, port=free_port())
    stack.start(workers=2, beat=True)
    client = httpx.Client(
        base_url=stack.url, headers={"Authorization": f"Bearer {TOKEN}"}, timeout=60
    )
    try:
        stack.wait_ready(90)
        for name in ("w1", "w2"):
            stack.wait_worker_ready(name)
        vid = client.post("/vehicles", json=fast_vehicle_payload("bench/recovery.py")).json()["id"]
        print(f"Recovery on the {args.backend} backend (heartbeat stale 6 s, sweep every 2 s)")

        # -- worker kill -9 -------------------------------------------------------------
        c = client.post(
            "/campaigns", json={"vehicle_id": vid, "runs": 600, "seed": 1, "flight_options": SLOW}
        ).json()
        _wait(lambda: client.get(f"/campaigns/{c['id']}").json()["counts"]["done"] >= 60, 120)
        held = {r[0] for r in _rows(db_url, c["id"]) if r[1] == "running" and "w1@" in (r[2] or "")}
        t_kill = time.monotonic()
        stack.kill_worker("w1")

        def held_finished() -> bool:
            rows = {r[0]: r[1] for r in _rows(db_url, c["id"])}
            return all(rows[i] in ("done", "error") for i in held)

        _wait(held_finished, 300, 0.2)
        print(
            f"  worker kill -9: the {len(held)} runs it held were finished by the other worker "
            f"{time.monotonic() - t_kill:.1f} s after the kill"
        )
        client.post(f"/campaigns/{c['id']}/cancel")
        stack.start_worker("w1")
        stack.wait_worker_ready("w1")

        # -- API kill -9 ----------------------------------------------------------------
        t_kill = time.monotonic()
        os.killpg(stack.api.pid, signal.SIGKILL)
        stack.api.wait(timeout=30)
        stack.start_api()
        stack.wait_ready(90)
        print(f"  API kill -9: healthy again {time.monotonic() - t_kill:.1f} s after the kill")

        # -- cancel -----------------------------------------------------------------------
        c = client.post(
            "/campaigns", json={"vehicle_id": vid, "runs": 3000, "seed": 2, "flight_options": SLOW}
        ).json()
        _wait(lambda: client.get(f"/campaigns/{c['id']}").json()["counts"]["done"] >= 60, 120)
        t0 = time.monotonic()
        answer = client.post(f"/campaigns/{c['id']}/cancel").json()
        latency = time.monotonic() - t0
        after = _wait(
            lambda: not any(r[1] in ("queued", "running") for r in _rows(db_url, c["id"])), 60
        )
        time.sleep(3)
        final = client.get(f"/campaigns/{c['id']}").json()["counts"]
        same = all(final[k] == answer["counts"][k] for k in ("done", "error", "cancelled"))
        print(
            f"  cancel: answered in {latency * 1000:.0f} ms with final counts "
            f"(done {answer['counts']['done']}, cancelled {answer['counts']['cancelled']}; "
            f"unchanged 3 s later: {same}); no run held {after:.1f} s after the answer"
        )
    finally:
        client.close()
        stack.stop()
        if drop is not None:
            drop()


if __name__ == "__main__":
    main()
