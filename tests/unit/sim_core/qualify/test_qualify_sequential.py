"""Wald's SPRT: real error rates by simulation and exactly (qualify.sequential)."""

import math

import numpy as np
import pytest

from sim_core.qualify.risk import Requirement, consumer_risk
from sim_core.qualify.sequential import (
    SequentialPlan,
    default_plan,
    fixed_sample_plan,
    operating_characteristic,
    sequential_decision,
    sequential_error_rates,
    simulate_repeated_looks,
    simulate_sequential,
    sprt_boundaries,
)

N_CAMPAIGNS = 20_000


@pytest.fixture(scope="module")
def plan() -> SequentialPlan:
    return default_plan()


@pytest.fixture(scope="module")
def rates(plan):
    return sequential_error_rates(plan, n_campaigns=N_CAMPAIGNS, seed=20_250)


def test_real_consumer_risk_stays_at_or_below_nominal(plan, rates):
    sim = rates["at_p_design"]["simulated"]
    # 20 000 campaigns at p = p_design: SE = sqrt(0.1·0.9/20000) ≈ 0.0021. The test allows the
    # simulated rate 3 SE above the nominal 10 % (false alarm < 0.2 % if the truth were exactly
    # 10 %); the exact computation must be at or below 10 % with no allowance.
    assert sim["n_campaigns"] == N_CAMPAIGNS
    assert sim["p_qualify_se"] == pytest.approx(math.sqrt(0.1 * 0.9 / N_CAMPAIGNS), rel=0.1)
    assert sim["p_qualify"] <= plan.consumer_risk + 3 * sim["p_qualify_se"]
    assert rates["at_p_design"]["exact"]["p_qualify"] <= plan.consumer_risk


def test_power_at_a_clearly_better_design_and_runs_saved(plan, rates):
    good = rates["at_p_good"]
    # P(qualify | p_good) ≥ 1 − α (producer risk 10 %), same 3-SE allowance (SE ≈ 0.002).
    assert (
        good["simulated"]["p_qualify"]
        >= 1 - plan.producer_risk - 3 * good["simulated"]["p_qualify_se"]
    )
    assert good["exact"]["p_not_qualified"] <= plan.producer_risk
    n_fixed, _ = fixed_sample_plan(plan)
    for key in ("at_p_design", "at_p_good"):
        # Expected runs well below the fixed-sample plan with the same α and β (377 runs).
        assert rates[key]["exact"]["expected_runs"] < 0.7 * n_fixed
        assert rates[key]["runs_saved_fraction"] > 0.3


@pytest.mark.parametrize("look_every", [1, 50])
def test_simulation_agrees_with_the_exact_operating_characteristic(plan, look_every):
    for i, p in enumerate((plan.p_design, plan.p_good, 0.01)):
        sim = simulate_sequential(plan, p, N_CAMPAIGNS, seed=7 + i, look_every=look_every)
        exact = operating_characteristic(plan, p, look_every)
        # Binomial SE of the simulated fraction; 4 SE keeps the false-alarm rate < 1e-4.
        se = math.sqrt(max(exact.p_qualify * (1 - exact.p_qualify), 1e-6) / N_CAMPAIGNS)
        assert abs(sim.p_qualify - exact.p_qualify) < 4 * se + 1e-12
        assert abs(sim.expected_runs - exact.expected_runs) < 4 * sim.expected_runs_se


def test_waves_of_runs_keep_the_consumer_risk_below_nominal(plan):
    for wave in (10, 50, 100):
        assert operating_characteristic(plan, plan.p_design, wave).p_qualify <= plan.consumer_risk


def test_uncalibrated_wald_bounds_slightly_exceed_the_nominal_risk():
    # Wald only guarantees β/(1 − α); the exact risk of the raw plan is just above 10 %.
    raw = SequentialPlan()
    beta = operating_characteristic(raw, raw.p_design).p_qualify
    assert 0.10 < beta <= 0.10 / 0.9
    calibrated = raw.calibrated()
    assert calibrated.lower_adjust < 0
    assert operating_characteristic(calibrated, raw.p_design).p_qualify <= 0.10


def test_decision_depends_on_the_counts_alone(plan):
    g1, g2 = plan.steps
    first = math.ceil(-plan.log_lower / g2)  # fewest runs that qualify with no failure
    assert sequential_decision(first, 0, plan).status == "qualified"
    assert sequential_decision(first - 1, 0, plan).status == "continue"
    assert sequential_decision(10, 4, plan).status == "not_qualified"
    d = sequential_decision(150, 4, plan)
    assert d.status in ("continue", "qualified", "not_qualified")
    assert d.llr == pytest.approx(
        4 * math.log(plan.p_design / plan.p_good)
        + 146 * math.log((1 - plan.p_design) / (1 - plan.p_good))
    )
    assert sequential_decision(150, 4, plan) == d  # stateless
    assert sequential_decision(first, 0) == sequential_decision(first, 0, plan)  # default plan


def test_horizon_truncation_is_a_conservative_not_qualified():
    short = SequentialPlan(max_runs=60)
    d = sequential_decision(60, 2, short)
    assert d.status == "not_qualified" and d.truncated
    oc = operating_characteristic(short, short.p_design)
    assert (
        oc.p_truncated > 0
        and oc.p_qualify <= operating_characteristic(SequentialPlan(), 0.05).p_qualify
    )


def test_boundaries_match_the_decisions(plan):
    b = sprt_boundaries(plan, np.arange(0, 400, 7))
    for n, a, r in zip(b["runs"], b["qualify_at_most"], b["reject_at_least"], strict=True):
        if a >= 0:
            assert sequential_decision(n, a, plan).status == "qualified"
        if a + 1 < r:
            assert sequential_decision(n, a + 1, plan).status == "continue"
        if r <= n:
            assert sequential_decision(n, r, plan).status == "not_qualified"
    assert np.all(np.diff(b["qualify_line"]) > 0) and b["horizon"] == plan.horizon


def test_fixed_sample_plan_meets_both_error_rates(plan):
    n, c = fixed_sample_plan(plan)
    assert consumer_risk(c, n, plan.p_design) <= plan.consumer_risk
    assert 1 - consumer_risk(c, n, plan.p_good) <= plan.producer_risk
    smaller_ok = [
        cc
        for cc in range(n)
        if consumer_risk(cc, n - 1, plan.p_design) <= plan.consumer_risk
        and 1 - consumer_risk(cc, n - 1, plan.p_good) <= plan.producer_risk
    ]
    assert not smaller_ok


def test_repeated_fixed_sample_looks_inflate_the_consumer_risk():
    # docs/references.md §3.2: looking every 1000 runs up to 10 000 at 99.865 % / 10 % gives
    # ≈ 23 %.
    # SE ≈ 0.003 with 20 000 campaigns; the band 0.20–0.26 is > 10 SE wide on each side.
    looks = np.arange(1000, 10_001, 1000)
    oc = simulate_repeated_looks(0.00135, 0.10, looks, 0.00135, N_CAMPAIGNS, seed=3)
    assert 0.20 < oc.p_qualify < 0.26


def test_plan_from_requirement_uses_half_the_design_failure_rate():
    p = SequentialPlan.from_requirement(Requirement.nasa())
    assert p.p_design == pytest.approx(0.00135) and p.p_good == pytest.approx(0.000675)
    with pytest.raises(ValueError):
        SequentialPlan(p_design=0.05, p_good=0.06)
