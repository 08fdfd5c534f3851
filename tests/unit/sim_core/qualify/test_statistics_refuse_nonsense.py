"""The qualification statistics refuse nonsense with a message naming the argument, instead of
answering NaN (scipy's binomial CDF for p outside [0, 1]) or silently flooring a fractional count
(2.5 failures read as 2), which would put a confidently wrong number into a verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim_core.qualify.dispersion import prediction_interval
from sim_core.qualify.risk import clopper_pearson, consumer_risk, required_runs
from sim_core.qualify.sequential import SequentialPlan, indifference_note


@pytest.mark.parametrize("p", [-0.1, 1.5, math.nan, math.inf, "0.05", True])
def test_consumer_risk_refuses_a_design_failure_rate_that_is_no_probability(p) -> None:
    with pytest.raises(ValueError, match="p_design"):
        consumer_risk(1, 100, p)


@pytest.mark.parametrize(("failures", "runs"), [(2.5, 100), (1, 99.5), (-1, 100), (math.nan, 10)])
def test_consumer_risk_refuses_counts_that_are_not_whole_numbers(failures, runs) -> None:
    with pytest.raises(ValueError, match="failures|runs"):
        consumer_risk(failures, runs, 0.05)


def test_consumer_risk_takes_numpy_and_integral_float_counts() -> None:
    # β = P(K ≤ 2 | 100, 0.05) = Σ C(100,k) 0.05^k 0.95^(100−k), k = 0..2, summed here exactly.
    exact = sum(math.comb(100, k) * 0.05**k * 0.95 ** (100 - k) for k in range(3))
    assert consumer_risk(np.int64(2), np.int64(100), 0.05) == pytest.approx(exact, rel=1e-12)
    assert consumer_risk(2.0, 100.0, 0.05) == pytest.approx(exact, rel=1e-12)


@pytest.mark.parametrize("allowed", [1.5, -1, math.nan])
def test_required_runs_refuses_a_fractional_number_of_allowed_failures(allowed) -> None:
    with pytest.raises(ValueError, match="failures_allowed"):
        required_runs(0.99865, 0.9, allowed)


@pytest.mark.parametrize(("reliability", "confidence"), [(1.0, 0.9), (0.9, 0.0), (math.nan, 0.9)])
def test_required_runs_refuses_reliabilities_and_confidences_outside_0_1(
    reliability, confidence
) -> None:
    with pytest.raises(ValueError, match="reliability|confidence"):
        required_runs(reliability, confidence)


def test_required_runs_still_gives_hanson_and_beards_counts() -> None:
    # NASA/TP-2010-216447: 99.865 % at 90 % confidence needs 1705 / 2880 runs for 0 / 1 failures.
    assert required_runs(0.99865, 0.9, 0) == 1705
    assert required_runs(0.99865, 0.9, 1.0) == 2880


@pytest.mark.parametrize("level", [1.5, 0.0, 1.0, -0.5, math.nan])
def test_prediction_interval_refuses_a_level_outside_0_1(level) -> None:
    with pytest.raises(ValueError, match="level"):
        prediction_interval([1.0, 2.0, 3.0], level=level)


def test_clopper_pearson_refuses_more_failures_than_runs_and_fractional_counts() -> None:
    with pytest.raises(ValueError, match="exceed"):
        clopper_pearson(5, 4)
    with pytest.raises(ValueError, match="failures"):
        clopper_pearson(0.5, 4)


def test_a_sequential_verdict_says_when_the_rate_may_lie_in_the_indifference_region() -> None:
    """The thesis design fails about 3.9 % of the time, inside the default plan's indifference
    region (2.5 %, 5 %): 16 failures in 400 runs (4 %, Clopper–Pearson 2.3–6.4 %) overlaps it,
    so the verdict says so; 0 in 400 (upper bound 0.92 %) and 60 in 400 (lower bound 11.6 %) do
    not."""
    plan = SequentialPlan()
    note = indifference_note(400, 16, plan)
    assert note is not None and "indifference region (2.50 %, 5.00 %)" in note
    assert indifference_note(400, 0, plan) is None
    assert indifference_note(400, 60, plan) is None
    assert indifference_note(0, 0, plan) is None
