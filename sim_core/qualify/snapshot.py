"""The qualification snapshot of a Monte Carlo campaign, cheap enough for every wave.

One builder for the local command line (``python -m sim_core mc``) and the service (the worker's
per-wave snapshot, ``worker/snapshot.py``), from plain data: the finished dispersed runs (index ≥ 1;
run 0 is the nominal flight) in index order, each an :class:`Outcome` and its summary values, the
requirement and the stopping plan. Counts, the verdict (consumer risk, Clopper–Pearson interval;
thesis Eq. 3.182–3.184) or Wald's sequential decision, failure reasons, 95 % prediction intervals
of the summary outputs for a future run (thesis §4.3.1) and the landing ellipses with their true
coverage. An errored run (``Outcome.error`` set) is a failure and is also counted under
``errors`` (conservative, docs/architecture.md §4.1). No k-NN, active learning or sensitivity here.

Snapshot keys: ``runs``, ``failures``, ``errors``, ``successes``, ``planned_dispersed_runs``,
``verdict`` (:class:`~sim_core.qualify.risk.Verdict` as a dict, ``status`` the campaign's: the
sequential decision's when a plan is given), ``sequential`` (the decision, or None),
``failure_reasons`` (reason → count, present reasons only), ``intervals`` (output →
``{n, mean, std, min, max, pi95_low, pi95_high}``) and ``landing_ellipses``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sim_core.jsonsafe import json_safe
from sim_core.qualify.dispersion import ellipse_coverage, landing_ellipses, prediction_interval
from sim_core.qualify.risk import Outcome, Requirement, verdict
from sim_core.qualify.sequential import SequentialPlan, indifference_note, sequential_decision

__all__ = ["INTERVAL_KEYS", "LEVEL", "qualification_snapshot", "verdict_history"]

#: Summary outputs that get an interval when the runs have finite values of them.
INTERVAL_KEYS = (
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
#: Probability that a future run falls inside its prediction interval.
LEVEL = 0.95

RunOutcome = Outcome | Mapping[str, Any]


def _clean(x: float | None) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _outcome(o: RunOutcome) -> Outcome:
    return o if isinstance(o, Outcome) else Outcome.from_dict(dict(o))


def _number(v: Any) -> float:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


def _columns(summaries: Sequence[Mapping[str, Any] | None]) -> dict[str, np.ndarray]:
    """Output -> float array over the runs (NaN where a run has no finite value)."""
    return {
        key: np.array([_number((s or {}).get(key)) for s in summaries], dtype=float)
        for key in INTERVAL_KEYS
    }


def _interval(values: np.ndarray) -> dict[str, Any] | None:
    x = values[np.isfinite(values)]
    if x.size == 0:
        return None
    low, high = prediction_interval(x, LEVEL) if x.size >= 2 else (math.nan, math.nan)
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
    """1/2/3σ and 50/95/99 % Hotelling ellipses with the fraction of the landings inside each
    (at least 4 finite landings spread over more than a point; else none)."""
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


def _verdict_dict(failures: int, runs: int, req: Requirement, planned: int | None) -> dict:
    v = verdict(failures, runs, req, planned_runs=planned).to_dict()
    v["p_hat"] = _clean(v["p_hat"])
    return v


def qualification_snapshot(
    outcomes: Sequence[RunOutcome],
    summaries: Sequence[Mapping[str, Any] | None] | None = None,
    requirement: Requirement | None = None,
    *,
    planned_runs: int | None = None,
    plan: SequentialPlan | None = None,
) -> dict[str, Any]:
    """The snapshot (module docstring) of the finished dispersed runs so far, as plain JSON.

    ``outcomes``: one :class:`Outcome` (or its dict) per run, in index order; ``summaries``: the
    runs' summary values (a mapping per run, None for a run without one), used for the intervals
    of :data:`INTERVAL_KEYS` and the landing ellipses (``landing_east_m``/``landing_north_m``).
    ``planned_runs``: the dispersed runs the campaign plans (a fixed-N plan's size, whose verdict
    is then curtailed; reported only when a sequential ``plan`` decides instead).
    """
    outs = [_outcome(o) for o in outcomes]
    if summaries is None:
        summaries = [None] * len(outs)
    if len(summaries) != len(outs):
        raise ValueError(f"{len(outs)} outcomes but {len(summaries)} summaries")
    req = requirement or Requirement()
    n = len(outs)
    failures = sum(not o.success for o in outs)
    errors = sum(o.error is not None for o in outs)
    planned = int(planned_runs or 0)
    decision = None
    if plan is None:
        v = _verdict_dict(failures, n, req, planned or None)
    else:
        v = _verdict_dict(failures, n, req, None)
        decision = sequential_decision(n, failures, plan).to_dict()
        v["status"] = "undecided" if decision["status"] == "continue" else decision["status"]
        note = indifference_note(n, failures, plan)
        decision["indifference"] = note
        if note and decision["status"] != "continue":
            v["reason"] = f"{v.get('reason') or decision['status']}; but {note}"
    reasons = Counter(r for o in outs if not o.success for r in o.reasons)
    columns = _columns(summaries)
    intervals = {k: iv for k, x in columns.items() if (iv := _interval(x)) is not None}
    return json_safe(
        {
            "runs": n,
            "failures": failures,
            "errors": errors,
            "successes": n - failures,
            "planned_dispersed_runs": planned,
            "verdict": v,
            "sequential": decision,
            "failure_reasons": dict(sorted(reasons.items())),
            "intervals": intervals,
            "landing_ellipses": _ellipses(columns["landing_east_m"], columns["landing_north_m"]),
        }
    )


def verdict_history(
    outcomes: Sequence[RunOutcome],
    counts: Sequence[int],
    requirement: Requirement | None = None,
    *,
    planned_runs: int | None = None,
) -> list[dict[str, Any]]:
    """The fixed-N verdict after each of ``counts`` runs, each from the first that many of
    ``outcomes`` (index order): ``runs``, ``failures``, ``errors``, ``successes``,
    ``planned_dispersed_runs`` and ``verdict`` (curtailed against ``planned_runs``), for the
    history of a campaign. Counting the lowest indices, not the first runs to finish, keeps each
    count a sample chosen before its outcomes were known."""
    outs = [_outcome(o) for o in outcomes]
    req = requirement or Requirement()
    planned = int(planned_runs or 0)
    # running totals in index order: the first n runs' counts are entry n
    failed = np.concatenate([[0], np.cumsum([not o.success for o in outs])]).astype(int)
    errored = np.concatenate([[0], np.cumsum([o.error is not None for o in outs])]).astype(int)
    out = []
    for n in counts:
        failures, errors = int(failed[n]), int(errored[n])
        out.append(
            {
                "runs": n,
                "failures": failures,
                "errors": errors,
                "successes": n - failures,
                "planned_dispersed_runs": planned,
                "verdict": _verdict_dict(failures, n, req, planned or None),
            }
        )
    return json_safe(out)
