# Karman on Redis + Postgres: `docker compose up -d --scale worker=4`.
# Environment (e.g. in a .env file next to this one): KARMAN_API_TOKEN (required),
# POSTGRES_PASSWORD, WORKER_CONCURRENCY (pool processes per worker container, default 2),
# KARMAN_PORT (API port on the host, default 8000), FLOWER_PORT (default 5555),
# FLOWER_BASIC_AUTH (user:password for Flower; Flower is open without it).
# Flower (the Celery monitor, which can also revoke tasks and shut workers down) is published on
# the host's loopback interface only: reach it from elsewhere through an SSH tunnel or a proxy
# with authentication, and set FLOWER_BASIC_AUTH.
# Not run on the development machine (it has no Docker engine); kept correct by review.

x-karman-env: &karman-env
  KARMAN_DATABASE_URL: postgresql+psycopg://karman:${POSTGRES_PASSWORD:-karman}@postgres:5432/karman
  KARMAN_BROKER_URL: redis://redis:6379/0
  KARMAN_API_TOKEN: ${KARMAN_API_TOKEN:?set KARMAN_API_TOKEN to a long random string}
  KARMAN_HOME: /data
  KARMAN_QUEUE: ${KARMAN_QUEUE:-karman}

x-karman-service: &karman-service
  build: .
  image: karman:latest
  environment: *karman-env
  restart: unless-stopped

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_DB: karman
      POSTGRES_USER: karman
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-karman}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U karman -d karman"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  redis:
    image: redis:7
    # Append-only persistence: queued chunks survive a Redis restart (the sweeper re-sends
    # anything lost anyway; the database is the source of truth).
    command: ["redis-server", "--appendonly", "yes"]
    volumes:
      - redisdata:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  migrate:
    <<: *karman-service
    command: ["python", "-m", "db.migrate"]
    restart: "no"
    depends_on:
      postgres:
        condition: service_healthy

  api:
    <<: *karman-service
    command: ["uvicorn", "api.main:app", "--host", "0.0.0.0", "--port", "8000", "--workers", "2"]
    ports:
      - "${KARMAN_PORT:-8000}:8000"
    depends_on:
      migrate:
        condition: service_completed_successfully
      redis:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8000/health"]
      interval: 10s
      timeout: 5s
      retries: 5

  worker:
    # Scalable: no container name, no published port. Each container runs one Celery worker
    # with WORKER_CONCURRENCY pool processes.
    <<: *karman-service
    command:
      - celery
      - -A
      - worker.app
      - worker
      - --loglevel=INFO
      - --concurrency=${WORKER_CONCURRENCY:-2}
      - --without-gossip
      - --without-mingle
      - -Q
      - ${KARMAN_QUEUE:-karman}
    volumes:
      - numba-cache:/data/cache/numba
    depends_on:
      migrate:
        condition: service_completed_successfully
      redis:
        condition: service_healthy
    stop_grace_period: 2m

  beat:
    # Exactly one: the periodic sweep (stale heartbeats, lost messages, stalled campaigns).
    <<: *karman-service
    command: ["celery", "-A", "worker.app", "beat", "--loglevel=INFO", "-s", "/data/celerybeat-schedule"]
    depends_on:
      migrate:
        condition: service_completed_successfully
      redis:
        condition: service_healthy

  flower:
    image: mher/flower:2.0
    environment:
      CELERY_BROKER_URL: redis://redis:6379/0
      FLOWER_PORT: "5555"
      # Passed on only when set (an empty value would lock everyone out).
      FLOWER_BASIC_AUTH:
    ports:
      - "127.0.0.1:${FLOWER_PORT:-5555}:5555"
    depends_on:
      redis:
        condition: service_healthy
    restart: unless-stopped

volumes:
  pgdata:
  redisdata:
  numba-cache:
