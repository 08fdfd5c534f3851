"""``/campaigns/{id}/sweep``: the table of a sweep campaign, grid values -> summary outputs.

One row per grid point in run-index order (the first input varies slowest), with the values in SI
(as flown) and as given in the request, the run's status, outcome, failure reasons and (for an
``error`` run) the last line of its error, and its summary outputs; a point not flown yet has
``null`` outputs. For one input this is the curve of the thesis's Table 4.1 (apogee and landing
point against wind speed); for two, ``shape`` gives the grid. Each input names the unit of its
``values`` (``unit``) and of its ``given`` values (``given_unit``); ``landing_range_m`` (the
horizontal distance of the landing point from the pad) is derived from the landing coordinates,
and ``thresholds`` are the mission's limits on the outputs, for reference lines. ``format=csv``
answers the same table as CSV (one line per grid point).
"""

from __future__ import annotations

import csv
import functools
import io
import math
from typing import Any, Literal

from fastapi import APIRouter, Depends, Path
from fastapi.responses import Response
from sqlalchemy import select

from api.aggregates import thresholds
from api.auth import read_access
from api.dashboard import guess_si_unit
from api.errors_http import campaign_of_kind
from api.schemas import ID_MAX
from api.sweep_config import vehicle_unit
from db.models import Run
from db.session import session_scope
from sim_core.jsonsafe import json_safe
from worker.sweep import SWEEP_KEY, WEATHER_TARGETS, grid

router = APIRouter(tags=["campaigns"])

#: Outputs computed from the columns: the landing point's horizontal distance from the pad.
DERIVED = ("landing_range_m",)


@functools.cache
def columns() -> tuple[str, ...]:
    """Summary columns of the runs table in the sweep table: those the snapshot gives an interval
    (``sim_core.qualify.snapshot.INTERVAL_KEYS``, imported with the statistics on first use),
    apogee first."""
    from sim_core.qualify.snapshot import INTERVAL_KEYS

    return ("apogee_m", *(c for c in INTERVAL_KEYS if c != "apogee_m"))


@functools.cache
def outputs() -> tuple[str, ...]:
    """The table's outputs in order: the columns up to the landing point, the derived ones, the
    rest of the columns."""
    cols = columns()
    out = (*cols[: cols.index("landing_north_m") + 1], *DERIVED)
    return out + tuple(c for c in cols if c not in out)


#: SI unit of a dimension of ``sim_core.qualify.units`` (what ``values`` of a vehicle path are in).
_SI = {
    "length": "m",
    "mass": "kg",
    "force": "N",
    "pressure": "Pa",
    "volume": "m³",
    "time": "s",
    "angle": "rad",
    "speed": "m/s",
    "temperature": "K",
    "dimensionless": "",
    "caliber": "cal",
}
_ERROR_CHARS = 300


def input_units(inp: dict[str, Any], vehicle: dict[str, Any] | None) -> dict[str, Any]:
    """``{"unit", "given_unit", "categorical"}`` of a resolved sweep input: the unit of its
    ``values`` (SI for a vehicle path, the name-suffix unit of a multiplier, m/s or deg for the
    wind; ``×`` for a factor, ``""`` for categories, ``"SI"`` when the field's SI unit cannot be
    told) and of its ``given`` values (the request's ``units``, else the unit the vehicle file
    writes the field in)."""
    from sim_core.qualify import units as u
    from sim_core.qualify.spec import MULTIPLIERS

    target = str(inp.get("target", ""))
    requested = inp.get("units")
    if any(isinstance(v, str) for v in inp.get("values") or []):
        return {"unit": "", "given_unit": "", "categorical": True}
    if target in WEATHER_TARGETS:
        unit = "m/s" if target.endswith("_mps") else "deg"
        return {"unit": unit, "given_unit": requested or unit, "categorical": False}
    key = target.rsplit(".", 1)[-1]
    if target in MULTIPLIERS:
        unit = "×" if key.endswith("_scale") else (u.key_unit(key) or "×")
        return {"unit": unit, "given_unit": requested or unit, "categorical": False}
    native = None
    try:
        native = vehicle_unit(vehicle or {}, target)[0]
    except (KeyError, ValueError, TypeError, IndexError):
        native = u.key_unit(key)
    try:
        si = _SI.get(u.dimension(native)) if native else None
    except (u.UnitError, KeyError):
        si = None
    if si is None:
        si = guess_si_unit(key) or "SI"
    return {"unit": si, "given_unit": requested or native or si, "categorical": False}


def _range(east: Any, north: Any) -> float | None:
    """Horizontal distance of the landing point from the pad, or None without both coordinates."""
    try:
        d = math.hypot(float(east), float(north))
    except (TypeError, ValueError):
        return None
    return d if math.isfinite(d) else None


def _last_line(error: str | None) -> str | None:
    """The last non-empty line of a run's error (the exception), shortened."""
    lines = [line.strip() for line in (error or "").splitlines() if line.strip()]
    return lines[-1][:_ERROR_CHARS] if lines else None


def _thresholds_of(criteria: dict[str, Any] | None) -> dict[str, Any]:
    """The mission's limits per output (``{"min"}`` / ``{"max"}``); the landing zone's radius is
    a limit on ``landing_range_m`` when the zone is centred on the pad."""
    out = {k: v for k, v in thresholds(criteria).items() if k in outputs()}
    zone = (criteria or {}).get("landing_zone") or {}
    centred = not zone.get("east_m") and not zone.get("north_m")
    if zone.get("radius_m") is not None and centred:
        out["landing_range_m"] = {"max": zone["radius_m"]}
    return out


def _table(campaign_id: int) -> dict[str, Any]:
    """The sweep table of a campaign (404: none; 409: not a sweep)."""
    with session_scope() as s:
        c = campaign_of_kind(s, campaign_id, "sweep")
        inputs = (c.config.get("sweep") or {}).get("inputs") or []
        vehicle = dict(c.vehicle.data) if c.vehicle is not None else None
        cols = [getattr(Run, k) for k in columns()]
        rows = {
            r.index: r
            for r in s.execute(
                select(
                    Run.index,
                    Run.id,
                    Run.status,
                    Run.outcome,
                    Run.reasons,
                    Run.error,
                    Run.inputs,
                    *cols,
                ).where(Run.campaign_id == c.id, Run.rerun_number == 0)
            )
        }
        table = []
        for i, point in enumerate(grid(c.config)):
            r = rows.get(i)
            given = {
                inp["target"]: inp["given"][inp["values"].index(point[inp["target"]])]
                for inp in inputs
            }
            values: dict[str, Any] = {k: getattr(r, k) if r else None for k in columns()}
            values["landing_range_m"] = _range(
                values.get("landing_east_m"), values.get("landing_north_m")
            )
            table.append(
                {
                    "index": i,
                    "run_id": r.id if r else None,
                    "status": r.status if r else "planned",
                    "outcome": r.outcome if r else None,
                    "reasons": r.reasons if r else None,
                    "error": _last_line(r.error) if r else None,
                    "values": ((r.inputs or {}).get(SWEEP_KEY) if r else None) or point,
                    "given": given,
                    "outputs": {k: values[k] for k in outputs()},
                }
            )
        return json_safe(
            {
                "campaign_id": c.id,
                "status": c.status,
                "inputs": [
                    {
                        "target": inp["target"],
                        "units": inp.get("units"),
                        "values": inp["values"],
                        "given": inp["given"],
                        **input_units(inp, vehicle),
                    }
                    for inp in inputs
                ],
                "weather": (c.config.get("sweep") or {}).get("weather"),
                "shape": [len(inp["values"]) for inp in inputs],
                "outputs": list(outputs()),
                "thresholds": _thresholds_of(c.config.get("criteria")),
                "rows": table,
            }
        )


def _cell(v: Any) -> Any:
    """A CSV cell: '' for None, ';'-joined lists."""
    if v is None:
        return ""
    if isinstance(v, list):
        return ";".join(map(str, v))
    return v


def table_csv(table: dict[str, Any]) -> str:
    """The sweep table as CSV: per input its value as given (header ``target [unit]``) and as
    flown (``target.si [unit]``), then status, outcome, reasons, error and every output."""
    buf = io.StringIO()
    writer = csv.writer(buf)
    inputs = table["inputs"]
    head = ["index", "run_id"]
    for inp in inputs:
        given, unit = inp["given_unit"], inp["unit"]
        head.append(f"{inp['target']} [{given}]" if given else inp["target"])
        head.append(f"{inp['target']}.si [{unit}]" if unit else f"{inp['target']}.si")
    head += ["status", "outcome", "reasons", "error", *table["outputs"]]
    writer.writerow(head)
    for row in table["rows"]:
        line = [row["index"], _cell(row["run_id"])]
        for inp in inputs:
            line += [
                _cell(row["given"].get(inp["target"])),
                _cell(row["values"].get(inp["target"])),
            ]
        line += [_cell(row[k]) for k in ("status", "outcome", "reasons", "error")]
        line += [_cell(row["outputs"].get(k)) for k in table["outputs"]]
        writer.writerow(line)
    return buf.getvalue()


@router.get(
    "/campaigns/{campaign_id}/sweep",
    response_model=dict[str, Any],
    dependencies=[Depends(read_access)],
    responses={200: {"content": {"text/csv": {}}}},
)
def sweep_table(
    campaign_id: int = Path(ge=1, le=ID_MAX),
    format: Literal["json", "csv"] = "json",  # noqa: A002 — the public parameter name
) -> dict[str, Any] | Response:
    """``{"inputs": [{target, units, values, given, unit, given_unit, categorical}], "shape",
    "outputs", "thresholds", "rows": [...]}``, or with ``format=csv`` the rows as CSV (409 for
    other campaign kinds)."""
    table = _table(campaign_id)
    if format == "csv":
        name = f"campaign-{campaign_id}-sweep.csv"
        return Response(
            table_csv(table),
            media_type="text/csv",
            headers={"Content-Disposition": f'attachment; filename="{name}"'},
        )
    return table
