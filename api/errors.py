"""Exception handlers and JSON answers that always render.

Bad requests get a 4xx with a message, an unreachable database a 503. Every 422 has the same
``detail``: a list of ``{"loc": [...], "msg": str, "type": str}`` (with ``field``, the flight core's
path, and ``input``, the value given, where known), whether pydantic or a handler found the fault.
Answers are rendered by :class:`SafeJSONResponse`, which never fails on a non-finite float or on
text UTF-8 cannot hold (a lone UTF-16 surrogate): the first become ``null``, the second U+FFFD.
:func:`document_errors` writes the error answers of each route into the OpenAPI document.
"""

from __future__ import annotations

import json
import logging
import math
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from fastapi.routing import APIRoute, APIRouter
from fastapi.utils import is_body_allowed_for_status_code
from sqlalchemy import exc as sa_exc
from starlette.exceptions import HTTPException as StarletteHTTPException

from api.auth import read_access, require_token
from api.schemas import ErrorOut, ValidationErrorOut, scrub

log = logging.getLogger("karman.api")

#: Bounds on what a 422 echoes back of the bad input.
SHOWN_CHARS = 200
SHOWN_ITEMS = 20
SHOWN_DEPTH = 3
MAX_ERRORS = 50


class SafeJSONResponse(JSONResponse):
    """A JSON answer that renders whatever it is given (see the module docstring)."""

    def render(self, content: Any) -> bytes:
        try:
            return super().render(content)
        except ValueError:  # NaN/Infinity (allow_nan=False) or UnicodeEncodeError (a subclass)
            return super().render(scrub(content))


def json_line(data: Any) -> str:
    """One line of JSON (for JSON-lines exports), made safe like :class:`SafeJSONResponse`."""
    try:
        text = json.dumps(data, allow_nan=False, ensure_ascii=False, separators=(",", ":"))
        text.encode("utf-8")
    except ValueError:
        text = json.dumps(scrub(data), allow_nan=False, ensure_ascii=False, separators=(",", ":"))
    return text


def shown(value: Any, depth: int = 0) -> Any:
    """What a 422 echoes of an input value: JSON-safe and short."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int):
        return value if value.bit_length() <= 64 else f"<an integer of {value.bit_length()} bits>"
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        if math.isinf(value):
            return "Infinity" if value > 0 else "-Infinity"
        return value
    if isinstance(value, bytes | bytearray | memoryview):
        value = bytes(value).decode("utf-8", "replace")
    if isinstance(value, str):
        text = value if len(value) <= SHOWN_CHARS else value[:SHOWN_CHARS] + "…"
        return text.encode("utf-8", "backslashreplace").decode("utf-8")
    if isinstance(value, dict):
        if depth >= SHOWN_DEPTH:
            return "{…}"
        out = {}
        for i, (k, v) in enumerate(value.items()):
            if i >= SHOWN_ITEMS:
                out["…"] = f"{len(value) - SHOWN_ITEMS} more"
                break
            out[str(shown(k if isinstance(k, str) else str(k)))] = shown(v, depth + 1)
        return out
    if isinstance(value, list | tuple | set | frozenset):
        items = list(value)
        if depth >= SHOWN_DEPTH:
            return ["…"]
        out_list = [shown(v, depth + 1) for v in items[:SHOWN_ITEMS]]
        if len(items) > SHOWN_ITEMS:
            out_list.append(f"… {len(items) - SHOWN_ITEMS} more")
        return out_list
    return shown(str(value), depth)


def _loc_part(part: Any) -> str | int:
    if isinstance(part, int) and not isinstance(part, bool):
        return part
    return str(shown(str(part)))


def field_entry(error: dict[str, Any]) -> dict[str, Any]:
    """A pydantic/FastAPI validation error as one ``detail`` entry (JSON-safe)."""
    msg = str(error.get("msg", "invalid value"))
    ctx = error.get("ctx") or {}
    if error.get("type") == "json_invalid" and isinstance(ctx, dict) and ctx.get("error"):
        msg = f"{msg}: {ctx['error']}"
    entry: dict[str, Any] = {
        "loc": [_loc_part(p) for p in error.get("loc", ())],
        "msg": msg[:2000].encode("utf-8", "backslashreplace").decode("utf-8"),
        "type": str(error.get("type", "value_error")),
    }
    if "input" in error:
        entry["input"] = shown(error["input"])
    return entry


async def validation_failed(request: Request, error: RequestValidationError) -> JSONResponse:
    errors = list(error.errors())
    detail = [field_entry(e) for e in errors[:MAX_ERRORS]]
    if len(errors) > MAX_ERRORS:
        detail.append(
            {"loc": [], "msg": f"{len(errors) - MAX_ERRORS} more errors", "type": "too_many"}
        )
    return SafeJSONResponse({"detail": detail}, status_code=422)


async def http_error(request: Request, error: StarletteHTTPException) -> Response:
    """HTTPExceptions (FastAPI's handler, rendered safely; a 422's detail always a list)."""
    headers = getattr(error, "headers", None)
    if not is_body_allowed_for_status_code(error.status_code):
        return Response(status_code=error.status_code, headers=headers)
    detail = error.detail
    if error.status_code == 422 and not isinstance(detail, list):
        detail = [{"loc": [], "msg": str(detail), "type": "value_error"}]
    return SafeJSONResponse({"detail": detail}, status_code=error.status_code, headers=headers)


def database_unavailable(request: Request, error: Exception) -> JSONResponse:
    log.warning("database unavailable: %s", str(error).splitlines()[0][:200])
    return SafeJSONResponse(
        {"detail": "the database is unavailable; try again shortly"},
        status_code=503,
        headers={"Retry-After": "5"},
    )


def bad_data(request: Request, error: Exception) -> JSONResponse:
    msg = f"invalid value: {str(error).splitlines()[0][:300]}"
    return SafeJSONResponse({"detail": [{"loc": ["body"], "msg": msg, "type": "data_error"}]}, 422)


def conflict(request: Request, error: Exception) -> JSONResponse:
    return SafeJSONResponse({"detail": "conflicting write; retry the request"}, 409)


def is_connection_error(error: BaseException) -> bool:
    """Whether a database error means the server cannot be reached (vs a bad statement)."""
    if isinstance(error, sa_exc.DBAPIError) and error.connection_invalidated:
        return True
    return isinstance(
        error,
        sa_exc.OperationalError
        | sa_exc.InterfaceError
        | sa_exc.DisconnectionError
        | sa_exc.TimeoutError,
    )


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""

    async def dbapi(request: Request, error: Exception) -> JSONResponse:
        if is_connection_error(error):
            return database_unavailable(request, error)
        if isinstance(error, sa_exc.IntegrityError):
            return conflict(request, error)
        if isinstance(error, sa_exc.DataError):
            return bad_data(request, error)
        log.exception("database error", exc_info=error)
        return SafeJSONResponse({"detail": "internal database error"}, 500)

    app.add_exception_handler(RequestValidationError, validation_failed)
    app.add_exception_handler(StarletteHTTPException, http_error)
    app.add_exception_handler(sa_exc.OperationalError, dbapi)
    app.add_exception_handler(sa_exc.InterfaceError, dbapi)
    app.add_exception_handler(sa_exc.DisconnectionError, dbapi)
    app.add_exception_handler(sa_exc.TimeoutError, dbapi)
    app.add_exception_handler(sa_exc.DBAPIError, dbapi)


# ---- the error answers in the OpenAPI document ---------------------------------------------


def _error(description: str) -> dict[str, Any]:
    return {"model": ErrorOut, "description": description}


def route_errors(route: APIRoute) -> dict[int, dict[str, Any]]:
    """The error answers ``route`` can give, by status code."""
    deps = {d.dependency for d in route.dependencies}
    dependant = route.dependant
    has_params = bool(
        route.body_field
        or dependant.path_params
        or dependant.query_params
        or dependant.header_params
        or dependant.cookie_params
    )
    writes = bool(route.methods & {"POST", "PUT", "PATCH", "DELETE"})
    out: dict[int, dict[str, Any]] = {}
    if route.body_field is not None:
        out[400] = _error("the body could not be read")
    if require_token in deps:
        out[401] = _error("no valid bearer token (Authorization: Bearer <token>)")
    elif read_access in deps:
        out[401] = _error("no valid bearer token, where the deployment sets reads_require_token")
    if "{" in route.path:
        out[404] = _error("no such resource")
    if writes or "{campaign_id}/" in route.path:
        out[409] = _error("a conflicting write, or a request that does not fit the resource")
    if route.body_field is not None:
        out[413] = _error("the request body is larger than the limit")
    if has_params:
        out[422] = {"model": ValidationErrorOut, "description": "invalid fields"}
    out[503] = _error("the database (or the broker) is unavailable; retry after Retry-After")
    return out


def document_errors(router: APIRouter) -> None:
    """Add :func:`route_errors` to the ``responses`` of every route of ``router`` (before it is
    included; what a route declares itself wins)."""
    for route in router.routes:
        if isinstance(route, APIRoute):
            for code, spec in route_errors(route).items():
                if code not in route.responses and str(code) not in route.responses:
                    route.responses[code] = spec
