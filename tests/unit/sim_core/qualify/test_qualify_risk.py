"""Consumer risk, required runs, Clopper–Pearson, verdicts and mission success (qualify.risk)."""

import math
from fractions import Fraction

import pytest
from scipy import stats

from sim_core.qualify.risk import (
    KARMAN_LINE_M,
    MissionCriteria,
    Outcome,
    Requirement,
    clopper_pearson,
    consumer_risk,
    evaluate_success,
    failure_margin,
    required_runs,
    verdict,
)


def exact_binomial_cdf(k: int, n: int, p: Fraction) -> Fraction:
    """Independent reference: Eq. 3.184 summed in exact rational arithmetic."""
    return sum(math.comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k + 1))


def log_space_cdf(k: int, n: int, p: float) -> float:
    """Independent reference for large N: log-sum-exp of lgamma terms."""
    logs = [
        math.lgamma(n + 1)
        - math.lgamma(j + 1)
        - math.lgamma(n - j + 1)
        + j * math.log(p)
        + (n - j) * math.log1p(-p)
        for j in range(k + 1)
    ]
    top = max(logs)
    return math.exp(top) * sum(math.exp(v - top) for v in logs)


# ---------------------------------------------------------------- consumer risk
@pytest.mark.parametrize("k, n", [(0, 10), (3, 100), (7, 250), (20, 300)])
def test_consumer_risk_matches_exact_rational_sum(k, n):
    exact = exact_binomial_cdf(k, n, Fraction(5, 100))
    assert consumer_risk(k, n, 0.05) == pytest.approx(float(exact), rel=1e-12)


def test_consumer_risk_at_zero_failures_is_the_product_of_successes():
    for n in (1, 45, 1705, 10_000):
        assert consumer_risk(0, n, 0.05) == pytest.approx(0.95**n, rel=1e-12)


@pytest.mark.parametrize(
    "k, n, p", [(2400, 50_000, 0.05), (60, 40_000, 0.00135), (0, 80_000, 1e-4)]
)
def test_consumer_risk_is_exact_at_large_n(k, n, p):
    assert consumer_risk(k, n, p) == pytest.approx(log_space_cdf(k, n, p), rel=1e-9)


def test_consumer_risk_reproduces_the_thesis_campaigns():
    # Thesis §4.3.1: 157 failures in 4000 runs -> 0.072 %; 73 in 4000 -> 5.6e-26.
    assert consumer_risk(157, 4000, 0.05) == pytest.approx(0.00072, abs=0.000005)
    assert consumer_risk(73, 4000, 0.05) == pytest.approx(5.6e-26, rel=0.01)


def test_consumer_risk_rejects_impossible_counts():
    with pytest.raises(ValueError):
        consumer_risk(5, 4, 0.05)


# ---------------------------------------------------------------- required runs
@pytest.mark.parametrize("failures, runs", [(0, 1705), (1, 2880), (2, 3941)])
def test_required_runs_match_the_nasa_table(failures, runs):
    # Hanson & Beard, NASA/TP-2010-216447 (docs/references.md §3.1): 99.865 % at 90 %
    # confidence.
    assert required_runs(0.99865, 0.90, failures) == runs
    assert (
        consumer_risk(failures, runs, 0.00135) <= 0.10 < consumer_risk(failures, runs - 1, 0.00135)
    )


def test_required_runs_with_no_failures_has_the_closed_form():
    for reliability, confidence in ((0.95, 0.9), (0.99, 0.95), (0.999, 0.5)):
        closed = math.ceil(math.log(1 - confidence) / math.log(reliability))
        assert required_runs(reliability, confidence, 0) == closed


# ---------------------------------------------------------------- Clopper–Pearson
@pytest.mark.parametrize("k, n", [(1, 10), (157, 4000), (50, 50), (3, 1705)])
def test_clopper_pearson_matches_beta_quantiles(k, n):
    lo, hi = clopper_pearson(k, n, 0.95)
    ref_lo = stats.beta.ppf(0.025, k, n - k + 1) if k > 0 else 0.0
    ref_hi = stats.beta.ppf(0.975, k + 1, n - k) if k < n else 1.0
    assert lo == pytest.approx(ref_lo, rel=1e-9, abs=1e-15)
    assert hi == pytest.approx(ref_hi, rel=1e-9)


def test_clopper_pearson_with_no_failures_is_the_rule_of_three_bound():
    lo, hi = clopper_pearson(0, 1000, 0.95)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / 1000), rel=1e-9)
    assert clopper_pearson(0, 0) == (0.0, 1.0)


# ---------------------------------------------------------------- requirement and verdict
def test_requirement_defaults_to_the_thesis_and_nasa_is_one_option_away():
    assert Requirement().reliability == 0.95 and Requirement().consumer_risk == 0.10
    assert Requirement().p_design == 0.05
    assert Requirement.from_mission({"requirement": "nasa"}) == Requirement.nasa()
    assert Requirement.nasa().p_design == pytest.approx(0.00135)
    assert Requirement.from_mission({"reliability": 0.99}).reliability == 0.99


def test_verdict_qualifies_the_thesis_campaign():
    v = verdict(157, 4000)
    assert v.status == "qualified" and v.consumer_risk < 0.001
    assert v.ci_low < 157 / 4000 < v.ci_high


def test_verdict_rejects_a_clearly_bad_failure_rate():
    assert verdict(30, 200).status == "not_qualified"


def test_verdict_undecided_estimates_the_runs_still_needed():
    v = verdict(3, 100)
    assert v.status == "undecided" and v.more_runs > 0
    # With failures arriving at the observed 3 %, that many more runs just reach β ≤ 10 %.
    n = 100 + v.more_runs
    assert consumer_risk(round(0.03 * n), n, 0.05) <= 0.10 + 0.03  # rounding of k
    assert verdict(0, 10).more_runs == required_runs(0.95, 0.90) - 10
    assert verdict(6, 100).more_runs is None  # observed rate above p_design: unlikely ever


def test_fixed_plan_verdict_decides_early_only_when_the_end_is_certain():
    plan = 200
    assert verdict(0, 150, planned_runs=plan).status == "undecided"
    # At 200 runs up to 5 failures pass (β = 0.062) and 6 do not (β = 0.124).
    assert consumer_risk(5, 200, 0.05) <= 0.10 < consumer_risk(6, 200, 0.05)
    # 1 failure in 196 runs: even 4 more failures leave 5/200, which passes.
    assert verdict(1, 196, planned_runs=plan).status == "qualified"
    assert verdict(1, 195, planned_runs=plan).status == "undecided"
    # 6 failures already: no run left can bring β back below 10 %.
    assert verdict(6, 120, planned_runs=plan).status == "not_qualified"
    assert verdict(5, 200, planned_runs=plan).status == "qualified"
    assert verdict(6, 200, planned_runs=plan).status == "not_qualified"


# ---------------------------------------------------------------- mission success
GOOD = {
    "apogee_m": 104_000.0,
    "apogee_msl_m": 105_300.0,
    "max_q_pa": 140_000.0,
    "min_stability_cal": 2.1,
    "landing_east_m": 3000.0,
    "landing_north_m": -2000.0,
    "engine_fault": None,
}


def test_default_criteria_are_the_karman_line_above_sea_level():
    c = MissionCriteria()
    assert c.min_apogee_m == KARMAN_LINE_M == 100_000 and c.apogee_reference == "msl"
    assert evaluate_success(GOOD, None) == Outcome(True, ())
    assert evaluate_success({**GOOD, "apogee_msl_m": 99_999.0}).reasons == ("apogee_short",)
    ground = {"min_apogee_m": 105_000, "apogee_reference": "ground"}
    assert evaluate_success(GOOD, ground).reasons == ("apogee_short",)


def test_each_failed_criterion_is_recorded():
    mission = {
        "min_apogee_m": "100 km",
        "max_q_pa": "130 kPa",
        "min_stability_cal": 2.5,
        "landing_zone": {"east_m": 0, "north_m": 0, "radius_m": "3 km"},
    }
    out = evaluate_success({**GOOD, "apogee_msl_m": 90_000.0, "engine_fault": "ox valve"}, mission)
    assert not out.success
    assert out.reasons == ("apogee_short", "unstable", "over_q", "outside_zone", "engine")


def test_engine_faults_can_be_allowed_and_missing_values_fail():
    allowed = {"engine_fault_fails": False}
    assert evaluate_success({**GOOD, "engine_fault": "ignition"}, allowed).success
    no_stability = {k: v for k, v in GOOD.items() if k != "min_stability_cal"}
    assert evaluate_success(no_stability, {"min_stability_cal": 1.0}).reasons == ("unstable",)
    assert evaluate_success({**GOOD, "apogee_msl_m": math.nan}).reasons == ("apogee_short",)


def test_simulation_errors_count_as_failures():
    out = evaluate_success(None, None, error="integrator step size underflow")
    assert out == Outcome(False, ("sim_error",), "integrator step size underflow")
    assert evaluate_success(GOOD, None, error="boom").reasons == ("sim_error",)
    assert Outcome.from_dict(out.to_dict()) == out


def test_mission_block_rejects_unknown_keys():
    with pytest.raises(ValueError, match="max_q"):
        MissionCriteria.from_mission({"max_q": 1e5})


def test_failure_margin_sign_agrees_with_the_outcome():
    mission = {
        "max_q_pa": 150_000,
        "min_stability_cal": 1.5,
        "landing_zone": {"east_m": 0, "north_m": 0, "radius_m": 5000},
    }
    cases = [
        GOOD,
        {**GOOD, "apogee_msl_m": 95_000.0},
        {**GOOD, "max_q_pa": 160_000.0},
        {**GOOD, "min_stability_cal": 1.0},
        {**GOOD, "landing_east_m": 6000.0},
        {**GOOD, "engine_fault": "x"},
    ]
    for summary in cases:
        assert (failure_margin(summary, mission) >= 0) == evaluate_success(summary, mission).success
    assert failure_margin(GOOD, mission) == pytest.approx(
        min(0.053, 10 / 150, 0.6, 1 - 3606 / 5000), abs=1e-3
    )
    assert failure_margin(None, mission, error="x") == -1.0
