"""The Celery application, configured from the Karman settings.

Reliability settings (docs/architecture.md §5.5, docs/references.md §4.2): late acknowledgement and
reject-on-worker-lost so a chunk whose worker dies is delivered again, prefetch 1 so a worker
holds no messages it is not executing, results ignored (they go to the runs table), soft/hard time
limits, and a Redis visibility timeout above the longest chunk. Whatever the broker still loses
(a whole worker killed on the filesystem transport, queued messages on a Redis restart without
persistence) the sweeper (beat, ``karman.sweep``) finds from the database and sends again.

Start a worker with ``celery -A worker.app worker``, the tick with ``celery -A worker.app beat``.
"""

from __future__ import annotations

import logging

from celery import Celery
from celery.signals import worker_init, worker_process_init

from db.settings import Settings, get_settings
from worker.fs_transport import register as register_filesystem_transport

log = logging.getLogger("karman.worker")


def transport_options(settings: Settings) -> dict:
    """Broker transport options for the configured broker."""
    if settings.is_filesystem_broker:
        folder = settings.broker_dir / "queue"
        processed = settings.broker_dir / "processed"
        control = settings.broker_dir / "control"
        for path in (folder, processed, control):
            path.mkdir(parents=True, exist_ok=True)
        # In and out must be the same folder, or producers and consumers never meet.
        return {
            "data_folder_in": str(folder),
            "data_folder_out": str(folder),
            "processed_folder": str(processed),
            "store_processed": False,
            "control_folder": str(control),
            "polling_interval": 0.02,
        }
    return {
        "visibility_timeout": settings.visibility_timeout_s,
        "socket_connect_timeout": 3,
        "socket_timeout": 10,
        "retry_on_timeout": True,
        "health_check_interval": 10,
    }


def make_celery(settings: Settings) -> Celery:
    """A Celery app for these settings (tasks come from :mod:`worker.tasks`)."""
    register_filesystem_transport()  # atomic message files (see worker.fs_transport)
    app = Celery("karman", include=["worker.tasks"])
    app.conf.update(
        broker_url=settings.broker,
        broker_transport_options=transport_options(settings),
        broker_connection_retry_on_startup=True,
        broker_connection_max_retries=None,
        task_default_queue=settings.queue,
        task_serializer="json",
        accept_content=["json"],
        task_ignore_result=True,
        result_backend=None,
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        worker_prefetch_multiplier=1,
        task_soft_time_limit=settings.task_soft_time_limit_s,
        task_time_limit=settings.task_time_limit_s,
        # Publishing must fail fast when the broker is down: the rows are committed first and the
        # sweeper sends their messages later.
        task_publish_retry=True,
        task_publish_retry_policy={
            "max_retries": 2,
            "interval_start": 0.2,
            "interval_step": 0.5,
            "interval_max": 1.0,
        },
        # The filesystem transport has no broadcast exchange; remote control (flower) needs Redis.
        worker_enable_remote_control=not settings.is_filesystem_broker,
        worker_send_task_events=not settings.is_filesystem_broker,
        worker_cancel_long_running_tasks_on_connection_loss=False,
        worker_proc_alive_timeout=120.0,
        worker_hijack_root_logger=False,
        beat_schedule={
            "karman-sweep": {
                "task": "karman.sweep",
                "schedule": settings.sweep_interval_s,
                "options": {"expires": max(5.0, 2 * settings.sweep_interval_s)},
            }
        },
        beat_schedule_filename=str(settings.home / "celerybeat-schedule"),
        timezone="UTC",
    )
    return app


celery_app = make_celery(get_settings())


@worker_init.connect
def _warm_up(**_kwargs) -> None:
    """Import what the tasks use and fly the default vehicle's Monte Carlo run 1 once in the
    worker's main process, before the pool forks. Every pool process then inherits the
    numba-compiled flight core (compiled, or loaded from the on-disk cache), the modules the
    tasks import lazily (the Monte Carlo path with scipy.stats, ~0.9 s; active learning with
    scikit-learn, ~0.5 s; the optimiser) and the default vehicle's aero and CEA tables, instead of
    paying for them inside the first chunk of its life while its heartbeat ticks."""
    settings = get_settings()
    if not settings.warm_up:
        return
    try:
        import json

        # imported for the fork, not used here
        import sim_core.optimize.evaluate  # noqa: F401
        import sim_core.qualify.active_learning  # noqa: F401
        import worker.snapshot  # noqa: F401
        from db.settings import REPO_ROOT
        from sim_core.montecarlo import run_flight

        path = REPO_ROOT / settings.default_vehicle
        outcome = run_flight(json.loads(path.read_text()), str(path.parent), None, 1, 1)
        if outcome.error:
            raise RuntimeError(outcome.error)
        log.info("flight core warmed up")
    except Exception as exc:  # noqa: BLE001 — a warm-up failure must not stop the worker
        log.warning("warm-up flight failed: %s", exc)


@worker_process_init.connect
def _after_fork(**_kwargs) -> None:
    # Pooled database connections must not be shared across a fork.
    from db.session import dispose_engines

    dispose_engines()
