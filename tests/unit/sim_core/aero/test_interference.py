"""Pitts–Nielsen–Kaattari interference factors against NACA Report 1307
(docs/references.md §1.5)."""

import numpy as np
import pytest
from scipy.integrate import quad

from sim_core.aero.interference import (
    k_body_wing,
    k_wing_body,
    radius_ratio,
    roll_damping_factor,
    roll_forcing_factor,
    tip_radius_ratio,
)


def test_factors_at_radius_ratio_0_3_match_published_values():
    assert k_wing_body(0.3) == pytest.approx(1.2528, abs=1e-4)
    assert k_body_wing(0.3) == pytest.approx(0.4372, abs=1e-4)


def test_vanishing_body_leaves_fins_alone():
    assert k_wing_body(0.0) == pytest.approx(1.0, abs=1e-12)
    assert k_body_wing(0.0) == pytest.approx(0.0, abs=1e-12)
    # and the limit is approached continuously
    assert k_wing_body(1e-6) == pytest.approx(1.0, abs=1e-5)
    assert k_body_wing(1e-6) == pytest.approx(0.0, abs=1e-5)


def test_vanishing_span_reaches_slender_body_limit_of_two_each():
    assert k_wing_body(0.9999) == pytest.approx(2.0, abs=1e-3)
    assert k_body_wing(0.9999) == pytest.approx(2.0, abs=1e-3)


def test_factors_sum_to_slender_body_total():
    lam = np.linspace(0.0, 0.95, 39)
    total = np.asarray(k_wing_body(lam)) + np.asarray(k_body_wing(lam))
    np.testing.assert_allclose(total, (1.0 + lam) ** 2, rtol=1e-12)


def test_barrowman_one_plus_lambda_slightly_overestimates_fin_factor():
    lam = np.linspace(0.05, 0.5, 10)
    kwb = np.asarray(k_wing_body(lam))
    assert np.all(1.0 + lam > kwb)
    assert np.all(1.0 + lam - kwb < 0.06)


def test_factors_grow_monotonically_with_radius_ratio():
    lam = np.linspace(0.0, 0.99, 100)
    assert np.all(np.diff(np.asarray(k_wing_body(lam))) > 0)
    assert np.all(np.diff(np.asarray(k_body_wing(lam))) > 0)


def test_radius_ratio_is_body_radius_over_tip_radius():
    assert radius_ratio(0.012, 0.05) == pytest.approx(0.012 / 0.062)


def test_scalar_in_gives_float_out():
    assert isinstance(k_wing_body(0.2), float)
    assert isinstance(k_body_wing(0.2), float)


# --- roll (Barrowman; thesis Eq. 3.152–3.153) ----------------------------------------------------


@pytest.mark.parametrize("tau", [1.2, 2.0, 3.0, 6.0])
def test_rectangular_fin_roll_damping_factor_is_the_printed_closed_form(tau):
    # λ = 1, where the printed Eq. 3.153 and the integral form agree: 1 + 2/(τ(τ + 1))
    assert roll_damping_factor(tau, 1.0) == pytest.approx(1 + 2 / (tau * (tau + 1)), rel=1e-12)


@pytest.mark.parametrize(("tau", "taper"), [(1.5, 0.0), (3.0, 0.0), (3.0, 0.5), (8.0, 0.3)])
def test_tapered_fin_roll_damping_factor_integrates_the_chord(tau, taper):
    chord = lambda eta: 1 - (1 - taper) * (eta - 1) / (tau - 1)  # noqa: E731
    num = quad(lambda e: chord(e) / e**2, 1, tau)[0]
    den = quad(lambda e: chord(e) * e, 1, tau)[0]
    k = roll_damping_factor(tau, taper)
    assert k == pytest.approx(1 + num / den, rel=1e-10)
    assert 1.0 < k < 2.0


def test_roll_factors_vanish_with_the_body_and_stay_finite_for_tiny_fins():
    assert tip_radius_ratio(0.0, 0.1) == float("inf")
    assert roll_forcing_factor(float("inf")) == roll_damping_factor(float("inf"), 0.5) == 1.0
    assert roll_forcing_factor(1e5) == pytest.approx(1.0, abs=1e-4)
    assert roll_damping_factor(1e5, 0.5) == pytest.approx(1.0, abs=1e-4)
    # tiny fins on a big body: forcing → 1, damping → 2 (the body doubles the strip's load)
    assert roll_forcing_factor(1.0) == pytest.approx(1.0, abs=3e-3)
    assert roll_damping_factor(1.0, 0.5) == pytest.approx(2.0, abs=3e-3)


def test_body_reduces_canted_fin_forcing_a_few_percent():
    values = [roll_forcing_factor(t) for t in np.linspace(1.2, 20.0, 40)]
    assert all(0.9 < v < 1.0 for v in values)
    assert roll_forcing_factor(3.0) == pytest.approx(0.935, abs=1e-3)
