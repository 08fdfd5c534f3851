"""The qualification snapshot of a Monte Carlo campaign, computed from the runs table.

Cheap enough to run after every wave (one pass over the finished runs' summary columns): counts,
the verdict (consumer risk, Clopper–Pearson interval; the sequential decision when the campaign
uses the sequential test), 95 % prediction intervals of the summary outputs, the landing ellipses
with their true coverage, and failure reasons. Statistics use the dispersed runs only (index ≥ 1;
run 0 is the nominal flight) and only the campaign's own runs (never re-runs); an ``error`` run is
a failure (conservative, docs/architecture.md §4.1).
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from db.models import Campaign, Run

INTERVAL_COLUMNS = (
    "apogee_m",
    "apogee_msl_m",
    "max_q_pa",
    "max_mach",
    "max_accel_mps2",
    "rail_exit_speed_mps",
    "min_stability_cal",
    "flight_time_s",
    "landing_east_m",
    "landing_north_m",
    "steady_of_ratio",
    "max_chamber_pressure_pa",
)


def requirement_of(config: dict[str, Any]):  # noqa: ANN201
    from sim_core.qualify.risk import Requirement

    r = config.get("requirement") or {}
    return Requirement(**r) if r else Requirement()


def sequential_plan(config: dict[str, Any]):  # noqa: ANN201
    """The campaign's calibrated SPRT plan (stored at creation), or None for a fixed-N campaign."""
    stopping = config.get("stopping") or {}
    if stopping.get("rule") != "sequential":
        return None
    from sim_core.qualify.sequential import SequentialPlan

    fields = {k: v for k, v in stopping["plan"].items() if k != "horizon"}
    return SequentialPlan(**fields)


def finished_rows(session: Session, campaign_id: int) -> list[Any]:
    """(index, status, outcome, reasons, interval columns…) of the counted, finished, dispersed
    runs."""
    cols = [Run.index, Run.status, Run.outcome, Run.reasons]
    cols += [getattr(Run, c) for c in INTERVAL_COLUMNS]
    stmt = (
        select(*cols)
        .where(
            Run.campaign_id == campaign_id,
            Run.rerun_number == 0,
            Run.index >= 1,
            Run.status.in_(("done", "error")),
        )
        .order_by(Run.index)
    )
    return list(session.execute(stmt))


def _clean(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _interval(values: np.ndarray) -> dict[str, Any] | None:
    from sim_core.qualify.dispersion import prediction_interval

    x = values[np.isfinite(values)]
    if x.size == 0:
        return None
    low, high = prediction_interval(x, 0.95) if x.size >= 2 else (math.nan, math.nan)
    return {
        "n": int(x.size),
        "mean": _clean(x.mean()),
        "std": _clean(x.std(ddof=1)) if x.size > 1 else None,
        "min": _clean(x.min()),
        "max": _clean(x.max()),
        "pi95_low": _clean(low),
        "pi95_high": _clean(high),
    }


def _ellipses(east: np.ndarray, north: np.ndarray) -> list[dict[str, Any]]:
    from sim_core.qualify.dispersion import ellipse_coverage, landing_ellipses

    ok = np.isfinite(east) & np.isfinite(north)
    e, n = east[ok], north[ok]
    if e.size < 4 or np.ptp(e) + np.ptp(n) == 0:
        return []
    out = []
    for ell in landing_ellipses(e, n):
        d = {k: (_clean(v) if isinstance(v, float) else v) for k, v in ell.to_dict().items()}
        d["true_coverage"] = ellipse_coverage(ell, e, n)
        out.append(d)
    return out


def wave_snapshots(rows: list[Any], campaign: Campaign, counts: list[int]) -> list[dict[str, Any]]:
    """The verdict after each of ``counts`` dispersed runs, from the first that many of ``rows``
    (finished runs in index order), for the history of a fixed-N campaign.

    A controller step can find several waves finished at once (a worker's chunk spans waves); these
    rows fill the waves it did not see end. Taking the lowest indices, not the first to finish,
    keeps each count a sample chosen before its outcomes were known: a failure that ends its flight
    early cannot finish ahead of the successes and bias the early points.
    """
    from sim_core.qualify.risk import verdict

    req = requirement_of(campaign.config)
    planned = max(0, campaign.planned_runs - 1) or None
    # running totals over the rows in index order: the first n rows' counts are entry n
    failed = np.concatenate([[0], np.cumsum([r.outcome != "success" for r in rows])])
    errored = np.concatenate([[0], np.cumsum([r.status == "error" for r in rows])])
    out = []
    for n in counts:
        failures, errors = int(failed[n]), int(errored[n])
        v = verdict(failures, n, req, planned_runs=planned).to_dict()
        v["p_hat"] = _clean(v["p_hat"])
        out.append(
            {
                "runs": n,
                "failures": failures,
                "errors": errors,
                "successes": n - failures,
                "planned_dispersed_runs": planned or 0,
                "verdict": v,
            }
        )
    return out


def compute_snapshot(
    session: Session, campaign: Campaign, rows: list[Any] | None = None
) -> dict[str, Any]:
    """The snapshot dict (JSON) for the campaign's finished runs so far (``rows``: those runs'
    :func:`finished_rows`, when the caller has already read them)."""
    from sim_core.qualify.risk import verdict
    from sim_core.qualify.sequential import sequential_decision

    if rows is None:
        rows = finished_rows(session, campaign.id)
    n = len(rows)
    failures = sum(1 for r in rows if r.outcome != "success")
    errors = sum(1 for r in rows if r.status == "error")
    req = requirement_of(campaign.config)
    plan = sequential_plan(campaign.config)
    dispersed_planned = max(0, campaign.planned_runs - 1)
    if plan is None:
        v = verdict(failures, n, req, planned_runs=dispersed_planned or None)
        decision = None
        status = v.status
    else:
        v = verdict(failures, n, req)
        decision = sequential_decision(n, failures, plan).to_dict()
        status = "undecided" if decision["status"] == "continue" else decision["status"]
    reasons = Counter(
        reason for r in rows if r.outcome != "success" for reason in (r.reasons or [])
    )
    columns = {
        c: np.array([np.nan if getattr(r, c) is None else getattr(r, c) for r in rows], dtype=float)
        for c in INTERVAL_COLUMNS
    }
    intervals = {c: iv for c, x in columns.items() if (iv := _interval(x)) is not None}
    verdict_dict = v.to_dict()
    verdict_dict["status"] = status
    verdict_dict["p_hat"] = _clean(verdict_dict["p_hat"])
    return {
        "runs": n,
        "failures": failures,
        "errors": errors,
        "successes": n - failures,
        "planned_dispersed_runs": dispersed_planned,
        "verdict": verdict_dict,
        "sequential": decision,
        "failure_reasons": dict(sorted(reasons.items())),
        "intervals": intervals,
        "landing_ellipses": _ellipses(columns["landing_east_m"], columns["landing_north_m"]),
    }
