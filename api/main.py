"""The FastAPI application (``uvicorn api.main:app``; OpenAPI at ``/docs``)."""

from __future__ import annotations

import logging
from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import RedirectResponse
from fastapi.staticfiles import StaticFiles

from api import (
    aggregates,
    campaigns,
    dashboard,
    events,
    health,
    optimization,
    qualification,
    runs,
    sweep,
    vehicles,
)
from api.auth import resolve_token
from api.errors import SafeJSONResponse, document_errors
from api.errors import install as install_errors
from api.limits import BodySizeLimit
from db.settings import get_settings

STATIC = Path(__file__).resolve().parent / "static"
log = logging.getLogger("karman.api")


def create_app() -> FastAPI:
    """Build the app from the current settings."""
    settings = get_settings()
    app = FastAPI(
        title="Karman",
        version="0.1.0",
        description="Monte Carlo qualification and optimisation of sounding rockets, as a service. "
        "Writes need `Authorization: Bearer <token>`. Every error answer is JSON with a "
        "`detail`; a 422's `detail` lists the invalid fields (`loc`, `msg`, `type`).",
        default_response_class=SafeJSONResponse,
    )
    install_errors(app)
    for module in (
        vehicles,
        campaigns,
        runs,
        aggregates,
        qualification,
        optimization,
        sweep,
        events,
        health,
        dashboard,
    ):
        document_errors(module.router)
        app.include_router(module.router)
    app.mount("/dashboard", StaticFiles(directory=STATIC, html=True), name="dashboard")

    @app.get("/", include_in_schema=False)
    def root() -> RedirectResponse:
        return RedirectResponse("/dashboard/")

    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    resolve_token(settings)  # create the token file now, so `make serve` can print it
    return app


app = create_app()
