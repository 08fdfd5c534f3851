"""Helpers for the service integration tests: the fast test vehicle, a running service with
its HTTP client, and private Redis / Postgres servers that a test may stop and start.

Imported by the tests and by the ``service_fixtures`` plugin (kept apart so that pytest can
rewrite the plugin's assertions: a module imported before it is registered cannot be).
"""

from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
import tempfile
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

REPO = Path(__file__).resolve().parents[2]


TOKEN = "integration-test-token"


PG_ADMIN = "postgresql+psycopg://postgres@127.0.0.1:5432/postgres"


SHARED_REDIS = "redis://127.0.0.1:6379/13"


def fast_vehicle_payload(**overrides: Any) -> dict[str, Any]:
    """``POST /vehicles`` body: hpr-example with a tabulated drag curve (a few ms per flight)."""
    from api.stack import fast_vehicle_payload as payload

    return payload("integration tests", **overrides)


class Service:
    """A running stack with an authenticated HTTP client and campaign helpers."""

    def __init__(self, stack: Any, database_url: str) -> None:
        self.stack = stack
        self.database_url = database_url
        self.client = httpx.Client(
            base_url=stack.url, headers={"Authorization": f"Bearer {TOKEN}"}, timeout=60
        )
        self.anonymous = httpx.Client(base_url=stack.url, timeout=60)

    @property
    def url(self) -> str:
        return self.stack.url

    def vehicle(self, payload: dict[str, Any] | None = None) -> int:
        r = self.client.post("/vehicles", json=payload or fast_vehicle_payload())
        assert r.status_code in (200, 201), r.text
        return r.json()["id"]

    def campaign(self, **body: Any) -> dict[str, Any]:
        body.setdefault("vehicle_id", self.vehicle())
        r = self.client.post("/campaigns", json=body)
        assert r.status_code == 201, r.text
        return r.json()

    def get(self, campaign_id: int) -> dict[str, Any]:
        r = self.client.get(f"/campaigns/{campaign_id}")
        r.raise_for_status()
        return r.json()

    def wait(self, campaign_id: int, timeout: float = 240.0, until=None) -> dict[str, Any]:  # noqa: ANN001
        """Poll until the campaign is finished (or ``until(state)``); fail on timeout."""
        deadline = time.monotonic() + timeout
        state: dict[str, Any] = {}
        while time.monotonic() < deadline:
            try:
                state = self.get(campaign_id)
            except httpx.HTTPError:
                time.sleep(0.5)
                continue
            if until is not None and until(state):
                return state
            if until is None and state["status"] in ("completed", "cancelled", "failed"):
                return state
            time.sleep(0.3)
        raise AssertionError(f"campaign {campaign_id} did not finish in {timeout} s: {state}")

    def runs(self, campaign_id: int, reruns: bool = False) -> list[dict[str, Any]]:
        """Every run of the campaign via the JSON-lines export."""
        r = self.client.get(
            f"/campaigns/{campaign_id}/runs", params={"format": "jsonl", "reruns": reruns}
        )
        r.raise_for_status()
        return [json.loads(line) for line in r.text.splitlines() if line.strip()]

    def db_rows(self, campaign_id: int) -> list[tuple]:
        """(index, rerun_number, status, attempts) of every row, straight from the database."""
        from sqlalchemy import create_engine, text

        engine = create_engine(self.database_url)
        try:
            with engine.connect() as conn:
                return list(
                    conn.execute(
                        text(
                            'SELECT "index", rerun_number, status, attempts FROM runs '
                            "WHERE campaign_id = :c ORDER BY id"
                        ),
                        {"c": campaign_id},
                    )
                )
        finally:
            engine.dispose()

    def close(self) -> None:
        self.client.close()
        self.anonymous.close()


def stack_env(home: Path, numba_env: dict[str, str], **extra: str) -> dict[str, str]:
    from api.stack import fast_recovery_env

    env = fast_recovery_env(home, TOKEN, f"it-{uuid.uuid4().hex[:8]}")
    env.update(numba_env)
    env.update(extra)
    return env


def start_service(env: dict[str, str], workers: int = 2, beat: bool = True) -> Service:
    from api.stack import Stack, free_port

    stack = Stack(env, port=free_port())
    try:
        stack.start(workers=workers, beat=beat)
        stack.wait_ready(90)
    except BaseException:
        stack.stop()
        raise
    url = env.get("KARMAN_DATABASE_URL") or f"sqlite:///{Path(env['KARMAN_HOME']) / 'karman.db'}"
    return Service(stack, url)


def new_pg_database() -> Iterator[str]:
    """Create a new database on the shared Postgres; yield its URL; drop it afterwards."""
    from sqlalchemy import create_engine, text

    name = f"karman_it_{uuid.uuid4().hex[:10]}"
    admin = create_engine(PG_ADMIN, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'CREATE DATABASE "{name}"'))
    yield f"postgresql+psycopg://postgres@127.0.0.1:5432/{name}"
    with admin.connect() as conn:
        conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
    admin.dispose()


class PrivateRedis:
    """``redis-server --port 6390 --save ''`` in a temporary folder (no persistence)."""

    def __init__(self, port: int = 6390) -> None:
        self.port = port
        self.dir = tempfile.mkdtemp(prefix="karman-redis-")
        self.proc: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        return f"redis://127.0.0.1:{self.port}/0"

    def start(self) -> None:
        self.proc = subprocess.Popen(
            [
                "redis-server",
                "--port",
                str(self.port),
                "--bind",
                "127.0.0.1",
                "--save",
                "",
                "--appendonly",
                "no",
                "--dir",
                self.dir,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(100):
            ok = subprocess.run(["redis-cli", "-p", str(self.port), "ping"], capture_output=True)
            if ok.stdout.strip() == b"PONG":
                return
            time.sleep(0.1)
        raise RuntimeError("private redis did not start")

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=10)
        self.proc = None


class PrivatePostgres:
    """A throw-away Postgres cluster (``initdb`` + ``pg_ctl``) on port 5440, trust auth."""

    def __init__(self, port: int = 5440) -> None:
        bins = sorted(glob.glob("/usr/lib/postgresql/*/bin"))
        if not bins:
            pytest.skip("no PostgreSQL server binaries in /usr/lib/postgresql")
        self.bin = Path(bins[-1])
        self.port = port
        self.root = Path(tempfile.mkdtemp(prefix="karman-pg-"))
        self.data = self.root / "data"
        self.socket_dir = self.root / "sock"
        self.socket_dir.mkdir()
        self.root.chmod(0o755)
        self.as_postgres = os.geteuid() == 0  # initdb refuses to run as root
        if self.as_postgres:
            shutil.chown(self.root, "postgres")
            shutil.chown(self.socket_dir, "postgres")

    @property
    def url(self) -> str:
        return f"postgresql+psycopg://postgres@127.0.0.1:{self.port}/postgres"

    def _run(self, *args: str) -> None:
        cmd = [str(self.bin / args[0]), *args[1:]]
        if self.as_postgres:
            cmd = ["runuser", "-u", "postgres", "--", *cmd]
        subprocess.run(cmd, check=True, capture_output=True, timeout=120)

    def init(self) -> None:
        self._run("initdb", "-D", str(self.data), "-A", "trust", "-U", "postgres", "--no-sync")

    def start(self) -> None:
        opts = f"-p {self.port} -k {self.socket_dir} -c listen_addresses=127.0.0.1 -c fsync=off"
        self._run(
            "pg_ctl", "-D", str(self.data), "-o", opts, "-l", str(self.root / "log"), "-w", "start"
        )

    def stop(self) -> None:
        self._run("pg_ctl", "-D", str(self.data), "-m", "fast", "-w", "stop")
