"""Per-wave qualification snapshot: plain JSON combining the cheap statistics (qualify.snapshot),
the one builder of the command line and the service."""

import json

import numpy as np
import pytest

from sim_core.qualify.risk import Outcome, Requirement, consumer_risk, evaluate_success
from sim_core.qualify.sequential import default_plan
from sim_core.qualify.snapshot import qualification_snapshot, verdict_history


def campaign(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    summaries, outcomes = [], []
    for i in range(n):
        if i % 50 == 7:  # an errored run: no summary
            summaries.append(None)
            outcomes.append(evaluate_success(None, None, error="diverged"))
            continue
        s = {
            "apogee_m": float(rng.normal(112e3, 4e3)) - 1300.0,
            "apogee_msl_m": float(rng.normal(112e3, 4e3)),
            "max_q_pa": float(rng.normal(146e3, 3e3)),
            "steady_of_ratio": float(rng.normal(2.3, 0.025)),
            "landing_east_m": float(rng.normal(2000, 1500)),
            "landing_north_m": float(rng.normal(-500, 800)),
            "engine_fault": None,
            "warnings": [],
        }
        summaries.append(s)
        outcomes.append(evaluate_success(s, None))
    return outcomes, summaries


def test_snapshot_is_plain_json_with_counts_and_statistics():
    outcomes, summaries = campaign(400)
    snap = qualification_snapshot(outcomes, summaries)
    text = json.dumps(snap, allow_nan=False)  # no NaN/inf, no numpy types
    assert json.loads(text) == snap
    failures = sum(not o.success for o in outcomes)
    assert snap["runs"] == 400 and snap["failures"] == failures
    assert snap["successes"] == 400 - failures
    assert snap["errors"] == 8 and snap["failure_reasons"]["sim_error"] == 8
    v = snap["verdict"]
    assert v["consumer_risk"] == pytest.approx(consumer_risk(failures, 400, 0.05))
    assert v["ci_low"] < failures / 400 < v["ci_high"] and v["p_hat"] == failures / 400
    of = snap["intervals"]["steady_of_ratio"]
    assert of["n"] == 392 and of["pi95_low"] < 2.3 < of["pi95_high"]
    assert of["min"] <= of["mean"] <= of["max"]
    assert "max_mach" not in snap["intervals"]  # no run has a value
    ellipses = snap["landing_ellipses"]
    assert len(ellipses) == 6 and all(e["n"] == 392 for e in ellipses)
    assert all(0 <= e["true_coverage"] <= 1 for e in ellipses)
    assert snap["sequential"] is None and snap["planned_dispersed_runs"] == 0


def test_snapshot_reports_the_sequential_decision_when_a_plan_is_given():
    outcomes = [Outcome(True)] * 300
    snap = qualification_snapshot(outcomes, None, Requirement(), plan=default_plan())
    assert snap["sequential"]["status"] == "qualified" and snap["verdict"]["status"] == "qualified"
    assert snap["landing_ellipses"] == [] and snap["intervals"] == {}


def test_snapshot_of_an_empty_campaign_is_undecided():
    snap = qualification_snapshot([], [])
    assert snap["runs"] == 0 and snap["verdict"]["status"] == "undecided"
    assert snap["verdict"]["p_hat"] is None
    json.dumps(snap, allow_nan=False)


def test_snapshot_accepts_outcome_dicts_and_curtails_against_the_plan():
    outcomes = [{"success": True, "reasons": []}] * 20 + [
        {"success": False, "reasons": ["apogee_short"]}
    ]
    summaries = [{"max_q_pa": 1.4e5 + i} for i in range(20)] + [None]
    snap = qualification_snapshot(outcomes, summaries, planned_runs=100)
    assert snap["failure_reasons"] == {"apogee_short": 1} and snap["errors"] == 0
    assert snap["verdict"]["more_runs"] == 79 and snap["intervals"]["max_q_pa"]["n"] == 20
    assert snap["planned_dispersed_runs"] == 100


def test_summaries_must_match_the_outcomes():
    with pytest.raises(ValueError, match="2 outcomes but 1 summaries"):
        qualification_snapshot([Outcome(True)] * 2, [None])


def test_the_history_counts_the_first_runs_of_each_count():
    outcomes = [Outcome(True), Outcome(False, ("sim_error",), "boom"), Outcome(True)]
    history = verdict_history(outcomes, [1, 2, 3], planned_runs=10)
    assert [h["failures"] for h in history] == [0, 1, 1]
    assert [h["errors"] for h in history] == [0, 1, 1]
    assert [h["verdict"]["runs"] for h in history] == [1, 2, 3]
    assert all(h["planned_dispersed_runs"] == 10 for h in history)
