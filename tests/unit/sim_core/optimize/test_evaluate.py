"""Full-simulation design evaluation."""

from __future__ import annotations

import pytest

from sim_core.optimize.evaluate import DESIGN_SPACE, IN, evaluate_design


@pytest.fixture(scope="module")
def initial():
    return evaluate_design(DESIGN_SPACE.initial)


def test_initial_design_scores_propellant_plus_its_apogee_shortfall(initial):
    assert initial.ok
    info = initial.info
    assert info["propellant_kg"] == pytest.approx(112.0)
    short = max(0.0, 120.0 - info["apogee_km"])
    margin_short = max(0.0, 1.0 - info["mass_margin_kg"])
    ar_over = max(0.0, info["aspect_ratio"] - 20.0)
    assert initial.objective == pytest.approx(112.0 + short**2 + margin_short**2 + ar_over**2)
    assert initial.constraints["apogee_km"] == pytest.approx(120.0 - info["apogee_km"])
    # The thesis's Table 4.2 "Initial" column: 119.20 km, AR 18.96, margin 3.58 kg.
    assert info["apogee_km"] == pytest.approx(119.2, rel=0.03)
    assert info["aspect_ratio"] == pytest.approx(18.96, rel=0.02)


def test_an_unflyable_design_is_a_failed_evaluation_not_an_exception():
    e = evaluate_design({"t_burn_s": 35.0, "zeta": 0.6, "od_m": 0.4 * IN})
    assert e.objective is None and "error" in e.info
