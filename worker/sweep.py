"""Sweep campaigns: a grid over one or two inputs, each point flown once, nominally.

A sweep's frozen config holds ``sweep.inputs`` (each ``{"target", "values"}`` with the values in
SI) and its ``dispersions`` spec has no dispersions, only the constant wind the non-swept wind
component keeps (``weather: {"wind_speed_mps", "wind_from_deg"}``) or ``None`` (no wind) when no
weather target is swept. Run ``i`` is grid point ``i`` of the Cartesian product (the first input
varies slowest). Its stored inputs are the nominal :class:`RunInputs` with the point's values
applied (vehicle paths in ``values``, multipliers in ``multipliers``, numeric grid values also in
``features``) plus ``"sweep": {target: value}``; weather targets reach the flight through a per-run
spec carrying that constant wind (``sim_core.montecarlo.run_environment`` reads it).

The controller's step for a sweep (:func:`step`) creates every grid point's run at once, its
inputs resolved and stored, and finishes the campaign when none is outstanding.
"""

from __future__ import annotations

import itertools
from typing import Any

from sqlalchemy import update
from sqlalchemy.orm import Session

from db.models import Campaign, Run
from worker.context import effective_vehicle
from worker.runs import ChunkPlan, create_runs, finish

WEATHER_TARGETS = ("weather.wind_speed_mps", "weather.wind_from_deg")
SWEEP_KEY = "sweep"


def grid(config: dict[str, Any]) -> list[dict[str, Any]]:
    """The campaign's grid points in run-index order: ``[{target: value}, …]``."""
    inputs = (config.get("sweep") or {}).get("inputs") or []
    targets = [i["target"] for i in inputs]
    return [
        dict(zip(targets, combo, strict=True))
        for combo in itertools.product(*(i["values"] for i in inputs))
    ]


def run_inputs(vehicle: dict[str, Any], seed: int, index: int, point: dict[str, Any]) -> dict:
    """The stored inputs of run ``index`` (grid point ``point``): nominal RunInputs + the point."""
    from sim_core.montecarlo import spec_from
    from sim_core.qualify.sampling import resolve_run
    from sim_core.qualify.spec import MULTIPLIERS, RECOVERY_SCENARIOS

    nominal = resolve_run(spec_from({"dispersions": []}, vehicle), vehicle, seed, 0)
    out = nominal.to_dict()
    out["index"] = index
    out["seed"] = {"entropy": seed, "spawn_key": [index]}
    out["method"] = "explicit"
    out["weather_seed"] = None
    features: dict[str, float] = {}
    for target, value in point.items():
        if target in MULTIPLIERS:
            out["multipliers"][target] = value
        elif target not in WEATHER_TARGETS:
            out["values"][target] = value
        if isinstance(value, str):
            if value in RECOVERY_SCENARIOS:
                features[target] = float(RECOVERY_SCENARIOS.index(value))
        else:
            features[target] = float(value)
    out["features"] = features
    out[SWEEP_KEY] = dict(point)
    return out


def split(inputs: dict[str, Any] | None) -> tuple[dict[str, Any] | None, dict[str, Any]]:
    """(RunInputs dict for the flight core, grid point) of a sweep run's stored inputs."""
    if not inputs:
        return None, {}
    flight = {k: v for k, v in inputs.items() if k != SWEEP_KEY}
    return flight, dict(inputs.get(SWEEP_KEY) or {})


def run_spec(spec: dict[str, Any] | None, point: dict[str, Any]) -> dict[str, Any]:
    """The run's dispersion spec: the campaign's (no dispersions) with the point's constant wind."""
    out = dict(spec or {"dispersions": [], "weather": None})
    swept = {t.split(".", 1)[1]: float(v) for t, v in point.items() if t in WEATHER_TARGETS}
    if swept:
        weather = dict(out.get("weather") or {"wind_speed_mps": 0.0, "wind_from_deg": 0.0})
        weather.update(swept)
        out["weather"] = weather
    return out


def step(session: Session, c: Campaign, n: dict[str, int], plan: ChunkPlan) -> list[int]:
    """One controller step of a sweep: create every grid point's run at once (inputs resolved
    and stored), then finish when none is outstanding. Returns run ids to dispatch."""
    if c.next_index == 0:
        vehicle = effective_vehicle(c.vehicle.data, c.config)
        points = grid(c.config)[: int(c.planned_runs)]
        ids = create_runs(session, c, len(points))
        for run_id, (i, point) in zip(ids, enumerate(points), strict=True):
            session.execute(
                update(Run)
                .where(Run.id == run_id)
                .values(inputs=run_inputs(vehicle, int(c.seed), i, point))
            )
        return ids
    if not n["queued"] + n["running"]:
        c.wave = 1
        finish(c, "completed")
    return []
