"""Re-flying a stored run to produce its trajectory (never stored; docs/architecture.md §4.1).

The run is rebuilt exactly as the worker flew it: the campaign's vehicle and frozen spec, the run's
stored resolved inputs (or its seed and index when it has none yet), the campaign's flight options.
Re-flights share the API process's cores with the request handlers, so at most two run at once.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from fastapi import HTTPException

from api.schemas import RunOut
from db.session import session_scope
from sim_core.jsonsafe import json_safe
from worker.active_learning import split as split_al
from worker.context import load_context
from worker.optimization import scaling_base
from worker.sweep import run_spec, split

_SLOTS = threading.BoundedSemaphore(2)


def _decimate(series: dict[str, np.ndarray], max_points: int) -> dict[str, list]:
    n = len(next(iter(series.values()))) if series else 0
    idx = np.unique(np.linspace(0, n - 1, min(n, max_points)).astype(int)) if n else np.arange(0)
    out = {}
    for key, values in series.items():
        arr = np.asarray(values)[idx]
        out[key] = json_safe(arr.tolist())
    return out


def refly(run: RunOut, max_points: int) -> dict[str, Any]:
    """``{"status", "events", "summary", "series": {column: [...]}, "reproduced"}`` for a run."""
    from sim_core import fly, vehicle_from_dict
    from sim_core.montecarlo import flight_options, run_environment, spec_from
    from sim_core.qualify.sampling import RunInputs, apply_inputs, resolve_run

    if not _SLOTS.acquire(timeout=30):
        raise HTTPException(503, "too many trajectories being re-flown; try again shortly")
    try:
        with session_scope() as s:
            ctx = load_context(s, run.campaign_id)
        if ctx.kind == "optimization":
            result = _fly_design((run.inputs or {}).get("design") or {}, ctx.vehicle)
            return _answer(run, result, max_points)
        stored, spec_dict = run.inputs, ctx.spec
        if ctx.kind == "sweep":
            stored, point = split(run.inputs)
            spec_dict = run_spec(ctx.spec, point)
        else:
            stored, _ = split_al(run.inputs)  # a chosen point's record is not a flight input
        spec = spec_from(spec_dict, ctx.vehicle)
        if stored:
            inputs = RunInputs.from_dict(stored)
        else:
            inputs = resolve_run(spec, ctx.vehicle, ctx.seed, run.index)
        vehicle = vehicle_from_dict(
            apply_inputs(ctx.vehicle, inputs), base_dir=ctx.base_dir, confine_files=True
        )  # the campaign's own files only, as the worker flew it
        env = run_environment(spec, vehicle, inputs, ctx.seed, confine_files=True)
        result = fly(vehicle, env, flight_options(inputs, vehicle, ctx.options))
    except HTTPException:
        raise
    except Exception as exc:  # noqa: BLE001 — a failing flight is an answer, not a 500
        return {"status": f"{type(exc).__name__}: {exc}", "events": {}, "series": {}}
    finally:
        _SLOTS.release()
    return _answer(run, result, max_points)


def _fly_design(design: dict[str, float], vehicle: dict[str, Any]):  # noqa: ANN202
    """The flight of one optimisation design, as ``sim_core.optimize.evaluate`` flies it."""
    from sim_core import Environment, fly, vehicle_from_dict
    from sim_core.optimize.scaling import scaled_vehicle

    d = {k: float(v) for k, v in design.items()}
    vehicle_dict, _ = scaled_vehicle(d["t_burn_s"], d["zeta"], d["od_m"], scaling_base(vehicle))
    return fly(vehicle_from_dict(vehicle_dict, base_dir="."), Environment())


def _answer(run: RunOut, result: Any, max_points: int) -> dict[str, Any]:
    stored = (run.summary or {}).get("apogee_m")
    again = result.summary.get("apogee_m")
    reproduced = None
    if stored is not None and again is not None:
        reproduced = bool(abs(float(stored) - float(again)) <= 1e-9 * max(1.0, abs(float(stored))))
    return {
        "status": result.status,
        "events": json_safe(result.events),
        "summary": json_safe(result.summary),
        "series": _decimate(result.series, max_points),
        "reproduced": reproduced,
    }
