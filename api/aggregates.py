"""``/campaigns/{id}/aggregates``: what a dashboard needs without every row — binned histograms
split by outcome, a decimated landing scatter, consumer risk vs runs (one point per stored wave
snapshot, with the sequential test's boundaries), thresholds and failure reasons.

Results are cached per (campaign, finished-run count, parameters): a dashboard refreshing often
costs one cheap count query while nothing changed, so watching never slows the campaign.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from fastapi import APIRouter, Depends, Path, Query
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from api.auth import read_access
from api.errors_http import get_or_404
from api.qualification import snapshot_history
from api.schemas import ID_MAX
from db.models import Campaign, Run, Snapshot
from db.queries import finished_dispersed_runs, finished_run_count
from db.session import session_scope
from sim_core.jsonsafe import json_safe
from worker.snapshot import sequential_plan

router = APIRouter(tags=["campaigns"])

#: Outputs with a histogram besides those with an interval in the snapshot.
MORE_HISTOGRAMS = ("time_to_apogee_s", "burnout_altitude_m")


def histogram_columns() -> tuple[str, ...]:
    """The summary outputs with a histogram: those the snapshot gives an interval
    (``sim_core.qualify.snapshot.INTERVAL_KEYS``, imported with the statistics on first use),
    then :data:`MORE_HISTOGRAMS`."""
    from sim_core.qualify.snapshot import INTERVAL_KEYS

    return INTERVAL_KEYS + MORE_HISTOGRAMS


def _histogram(values: np.ndarray, success: np.ndarray, bins: int) -> dict[str, Any] | None:
    ok = np.isfinite(values)
    if not ok.any():
        return None
    x, s = values[ok], success[ok]
    lo, hi = float(x.min()), float(x.max())
    if lo == hi:
        lo, hi = lo - 0.5 * max(1.0, abs(lo) * 1e-6), hi + 0.5 * max(1.0, abs(hi) * 1e-6)
    edges = np.linspace(lo, hi, bins + 1)
    return {
        "edges": edges.tolist(),
        "success": np.histogram(x[s], edges)[0].tolist(),
        "failure": np.histogram(x[~s], edges)[0].tolist(),
        "n": int(x.size),
        "missing": int((~ok).sum()),
    }


def thresholds(criteria: dict[str, Any] | None) -> dict[str, Any]:
    """The mission's limits on the summary outputs (``{"min"}`` / ``{"max"}`` per output) and its
    landing zone, for reference lines."""
    c = criteria or {}
    out: dict[str, Any] = {}
    if c.get("min_apogee_m") is not None:
        key = "apogee_msl_m" if c.get("apogee_reference", "msl") == "msl" else "apogee_m"
        out[key] = {"min": c["min_apogee_m"]}
    if c.get("max_q_pa") is not None:
        out["max_q_pa"] = {"max": c["max_q_pa"]}
    if c.get("min_stability_cal") is not None:
        out["min_stability_cal"] = {"min": c["min_stability_cal"]}
    if c.get("landing_zone"):
        out["landing_zone"] = c["landing_zone"]
    return out


def _risk_series(s: Session, c: Campaign) -> dict[str, Any]:
    snaps = snapshot_history(s, c.id)
    series = {
        "runs": [r.runs for r in snaps],
        "failures": [r.failures for r in snaps],
        "consumer_risk": [r.consumer_risk for r in snaps],
        "ci_low": [r.ci_low for r in snaps],
        "ci_high": [r.ci_high for r in snaps],
        "verdict": [r.verdict for r in snaps],
        "target": (c.config.get("requirement") or {}).get("consumer_risk"),
    }
    plan = sequential_plan(c.config)
    if plan is not None:
        from sim_core.qualify.sequential import sprt_boundaries

        step = max(1, int(c.config.get("wave_size", 50)))
        series["sequential_boundaries"] = sprt_boundaries(
            plan, np.arange(0, plan.horizon + 1, step)
        )
    return series


@functools.lru_cache(maxsize=64)
def _compute(campaign_id: int, finished: int, snaps: int, bins: int, max_points: int) -> dict:
    with session_scope() as s:
        c = s.get(Campaign, campaign_id)
        columns = histogram_columns()
        rows = finished_dispersed_runs(
            s,
            campaign_id,
            Run.index,
            Run.outcome,
            Run.status,
            *(getattr(Run, k) for k in columns),
        )
        success = np.array([r.outcome == "success" for r in rows], dtype=bool)
        data = {
            k: np.array([math.nan if getattr(r, k) is None else getattr(r, k) for r in rows])
            for k in columns
        }
        histograms = {k: h for k, v in data.items() if (h := _histogram(v, success, bins))}
        step = max(1, math.ceil(len(rows) / max_points))
        pick = list(range(0, len(rows), step))
        scatter = {
            "index": [rows[i].index for i in pick],
            "east_m": [data["landing_east_m"][i] for i in pick],
            "north_m": [data["landing_north_m"][i] for i in pick],
            "outcome": [rows[i].outcome for i in pick],
            "status": [rows[i].status for i in pick],
            "decimation": step,
        }
        snap = c.snapshot or {}
        return json_safe(
            {
                "campaign_id": campaign_id,
                "status": c.status,
                "runs": len(rows),
                "histograms": histograms,
                "landing_scatter": scatter,
                "landing_ellipses": snap.get("landing_ellipses", []),
                "intervals": snap.get("intervals", {}),
                "risk_vs_runs": _risk_series(s, c),
                "thresholds": thresholds(c.config.get("criteria")),
                "failure_reasons": snap.get("failure_reasons", {}),
                "verdict": snap.get("verdict"),
            }
        )


@router.get("/campaigns/{campaign_id}/aggregates", dependencies=[Depends(read_access)])
def aggregates(
    campaign_id: int = Path(ge=1, le=ID_MAX),
    bins: int = Query(30, ge=2, le=200),
    max_points: int = Query(2000, ge=10, le=20_000),
) -> dict[str, Any]:
    """Binned histograms (success/failure), decimated landing scatter, risk vs runs."""
    with session_scope() as s:
        c = get_or_404(s, Campaign, campaign_id, "campaign")
        finished = finished_run_count(s, campaign_id)
        snaps = s.scalar(select(func.count()).where(Snapshot.campaign_id == campaign_id))
        status = c.status
    out = dict(_compute(campaign_id, finished, int(snaps or 0), bins, max_points))
    out["status"] = status
    return out
