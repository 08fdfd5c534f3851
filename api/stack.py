"""Start and stop a whole Karman deployment on this machine: migrations, the API (uvicorn),
Celery workers and the beat tick, as child processes sharing one environment.

Used by ``make campaign``/``serve``/``worker``, the integration tests and the service benchmark.
Each child runs in its own session (process group), so a test can ``kill -9`` one worker with its
pool children, and ``stop()`` can end everything it started — and only that.
"""

from __future__ import annotations

import contextlib
import copy
import json
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx

from db.settings import REPO_ROOT


def free_port(preferred: int | None = None) -> int:
    """``preferred`` if it can be bound on 127.0.0.1, else any free port."""
    for port in ([preferred] if preferred else []) + [0]:
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return s.getsockname()[1]
    raise RuntimeError("no free port")


def celery_worker_args(queue: str, concurrency: int, *options: str) -> list[str]:
    """Python arguments of a Celery worker of ``queue`` (``options`` go before ``-Q``)."""
    return [
        "-m",
        "celery",
        "-A",
        "worker.app",
        "worker",
        "--loglevel=INFO",
        f"--concurrency={concurrency}",
        *options,
        "-Q",
        queue,
        "--without-gossip",
        "--without-mingle",
    ]


#: Drag curve of :func:`fast_vehicle_payload` (``Mach,Cd`` CSV).
FAST_CD_CSV = "Mach,Cd\n0,0.45\n0.8,0.47\n1.0,0.60\n1.2,0.55\n2,0.45\n5,0.30\n"


def fast_vehicle_payload(source: str, **overrides: Any) -> dict[str, Any]:
    """``POST /vehicles`` body: hpr-example with a tabulated drag curve (a few ms per flight),
    its top-level blocks replaced by (copies of) ``overrides``."""
    data = json.loads((REPO_ROOT / "vehicles" / "hpr-example.json").read_text())
    data["aerodynamics"] = {"model": "tables", "cd_power_off": "cd.csv"}
    data.update(copy.deepcopy(overrides))
    motor = data["motor"]["file"]
    files = {"cd.csv": FAST_CD_CSV, motor: (REPO_ROOT / "vehicles" / motor).read_text()}
    return {"vehicle": data, "files": files, "source": source}


def fast_recovery_env(home: Path, token: str, queue: str) -> dict[str, str]:
    """``KARMAN_*`` settings of a stack in ``home`` with short recovery intervals (a worker is
    stale after 6 s, the sweep runs every 2 s, a message is lost after 4 s), for the integration
    tests and the recovery benchmark."""
    return {
        "KARMAN_HOME": str(home),
        "KARMAN_API_TOKEN": token,
        "KARMAN_HEARTBEAT_STALE_S": "6",
        "KARMAN_SWEEP_INTERVAL_S": "2",
        "KARMAN_LOST_GRACE_S": "4",
        "KARMAN_QUEUE": queue,
    }


@dataclass
class Stack:
    """A set of Karman processes configured by ``env`` (``KARMAN_*`` variables)."""

    env: dict[str, str]
    port: int = 8000
    log_dir: Path | None = None
    python: str = sys.executable
    workers: dict[str, subprocess.Popen] = field(default_factory=dict)
    api: subprocess.Popen | None = None
    beat: subprocess.Popen | None = None
    _logs: list = field(default_factory=list)
    _log_start: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        full = dict(os.environ)
        full.update(self.env)
        full.setdefault("PYTHONUNBUFFERED", "1")
        self.env = full
        home = Path(self.env.get("KARMAN_HOME", REPO_ROOT / "var")).resolve()
        self.env["KARMAN_HOME"] = str(home)
        self.log_dir = Path(self.log_dir or home / "logs")
        self.log_dir.mkdir(parents=True, exist_ok=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    # ---- processes -----------------------------------------------------------------------
    def _spawn(self, name: str, args: list[str]) -> subprocess.Popen:
        path = self.log_dir / f"{name}.log"
        self._log_start[name] = path.stat().st_size if path.exists() else 0
        log = open(path, "ab")  # noqa: SIM115 — closed in stop()
        self._logs.append(log)
        return subprocess.Popen(
            [self.python, *args],
            cwd=REPO_ROOT,
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def migrate(self) -> None:
        """``alembic upgrade head`` on the stack's database (in a child, with its environment)."""
        subprocess.run(
            [self.python, "-m", "db.migrate"],
            cwd=REPO_ROOT,
            env=self.env,
            check=True,
            stdout=subprocess.DEVNULL,
        )

    def start_api(self) -> None:
        self.api = self._spawn(
            "api",
            [
                "-m",
                "uvicorn",
                "api.main:app",
                "--host",
                "127.0.0.1",
                "--port",
                str(self.port),
                "--log-level",
                "warning",
                "--no-access-log",
            ],
        )

    def start_worker(self, name: str, concurrency: int = 1) -> subprocess.Popen:
        """One Celery worker (prefork pool of ``concurrency`` processes) named ``name``."""
        queue = self.env.get("KARMAN_QUEUE", "karman")
        proc = self._spawn(
            f"worker-{name}",
            celery_worker_args(queue, concurrency, "--pool=prefork", "-n", f"{name}@%h"),
        )
        self.workers[name] = proc
        return proc

    def wait_worker_ready(self, name: str, timeout: float = 120.0) -> None:
        """Wait until worker ``name`` has logged Celery's "ready." (after its warm-up) since it
        was last started; fail if it exits first or ``timeout`` s pass."""
        path = self.log_dir / f"worker-{name}.log"
        proc = self.workers[name]
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with open(path, "rb") as f:
                f.seek(self._log_start.get(f"worker-{name}", 0))
                text = f.read().decode(errors="replace")
            if any(f"{name}@" in line and line.endswith(" ready.") for line in text.splitlines()):
                return
            if proc.poll() is not None:
                raise RuntimeError(f"worker {name} exited ({proc.returncode}); see {path}")
            time.sleep(0.2)
        raise TimeoutError(f"worker {name} was not ready in {timeout} s; see {path}")

    def start_beat(self) -> None:
        home = Path(self.env["KARMAN_HOME"])
        self.beat = self._spawn(
            "beat",
            [
                "-m",
                "celery",
                "-A",
                "worker.app",
                "beat",
                "--loglevel=INFO",
                "-s",
                str(home / f"celerybeat-schedule-{self.port}"),
            ],
        )

    def start(self, workers: int = 2, beat: bool = True, api: bool = True) -> Stack:
        """Migrate, then start the API, ``workers`` workers and the beat tick."""
        self.migrate()
        if api:
            self.start_api()
        for i in range(workers):
            self.start_worker(f"w{i + 1}")
        if beat:
            self.start_beat()
        return self

    def wait_ready(self, timeout: float = 60.0) -> None:
        """Wait until ``/health`` answers 200 (and the API process is alive)."""
        deadline = time.monotonic() + timeout
        last = ""
        while time.monotonic() < deadline:
            if self.api is not None and self.api.poll() is not None:
                raise RuntimeError(f"the API exited ({self.api.returncode}); see {self.log_dir}")
            try:
                r = httpx.get(self.url + "/health", timeout=5)
                if r.status_code == 200:
                    return
                last = r.text
            except httpx.HTTPError as exc:
                last = str(exc)
            time.sleep(0.3)
        raise TimeoutError(f"the API did not become healthy in {timeout} s: {last}")

    def kill_worker(self, name: str, sig: int = signal.SIGKILL) -> None:
        """Signal a worker's whole process group (``kill -9`` by default: no clean-up at all)."""
        proc = self.workers[name]
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        proc.wait(timeout=30)

    def _stop(self, proc: subprocess.Popen | None, timeout: float) -> None:
        if proc is None or proc.poll() is not None:
            return
        # SIGTERM to the main process only (Celery's warm shutdown stops its own pool); the
        # whole group is killed only if it does not exit in time.
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)

    def stop(self, timeout: float = 20.0) -> None:
        """Stop everything this stack started: beat, workers (warm shutdown), then the API."""
        self._stop(self.beat, timeout)
        for proc in self.workers.values():
            with contextlib.suppress(ProcessLookupError):
                if proc.poll() is None:
                    os.kill(proc.pid, signal.SIGTERM)
        for proc in self.workers.values():
            self._stop(proc, timeout)
        self._stop(self.api, timeout)
        for log in self._logs:
            log.close()
        self._logs.clear()

    def __enter__(self) -> Stack:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
