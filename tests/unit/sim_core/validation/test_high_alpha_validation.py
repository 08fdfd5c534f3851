"""Normal force at 6–21° incidence (sim_core.validation.high_alpha) against the Arcas Robin
bodies' measured C_N (NASA TN D-4014, fins off, Mach 1.5–4.63; data set
``wind_tunnel/arcas_robin_high_alpha.json``)."""

import numpy as np
import pytest

from sim_core.validation import data_path
from sim_core.validation.high_alpha import compare_high_alpha, high_alpha_rows

DATA = data_path("wind_tunnel/arcas_robin_high_alpha.json")


@pytest.fixture(scope="module")
def points():
    return compare_high_alpha(DATA)


def test_every_measured_point_is_compared(points):
    assert len(points) == 6 * 6 + 2 * 4 + 3 * 6
    assert {p.configuration for p in points} == {"short", "long"}
    # measured C_N grows with incidence at every Mach number (a reading slip would break it)
    for key in {(p.configuration, p.mach) for p in points}:
        cn = [p.cn_measured for p in points if (p.configuration, p.mach) == key]
        assert np.all(np.diff(cn) > 0)


def _band_means(points):
    bands = ((0.0, 10.0), (10.0, 15.0), (15.0, 90.0))
    return [np.mean([p.error for p in points if lo <= p.alpha_deg < hi]) for lo, hi in bands]


def test_the_model_is_right_on_average_in_every_incidence_band(points):
    # 22, 20 and 20 points below 10°, at 10–15° and above 15°, each read to ±0.02–0.03 in C_N
    # of 0.3–6 (under 10 %, mostly 1–3 %, so a band mean's reading error is about 1 %): each
    # band's mean error is within ±10 % (+3 / +4 / +5 %), single Mach numbers −23 … +25 %.
    assert all(abs(m) < 0.10 for m in _band_means(points))


def test_crossflow_mach_dependence_removes_the_large_incidence_shortfall(points):
    # The same bodies with the coefficient frozen at its low-speed value η(l/d)·1.2 (0.89 and
    # 0.92, as a fixed K) read 17 and 24 % low on average above 10°: C_dn's rise with M·sin α
    # (Jorgensen's Figs. 1 and 5) is what the measured normal force shows.
    frozen = compare_high_alpha(DATA, {"crossflow_k": 0.9})
    low_speed = _band_means(frozen)
    assert low_speed[1] < -0.12 and low_speed[2] < -0.18
    now = _band_means(points)
    assert all(abs(m) < abs(f) for m, f in zip(now[1:], low_speed[1:], strict=True))


def test_the_body_lift_term_is_most_of_the_normal_force_at_large_incidence():
    # Linear theory alone (crossflow_k = 0) reads every point 40–85 % low: the measured
    # nonlinearity is the viscous cross-flow lift that Jorgensen's term supplies.
    linear = compare_high_alpha(DATA, {"crossflow_k": 0.0})
    assert all(p.error < -0.40 for p in linear)


def test_high_alpha_table_summarises_each_body_and_band(points):
    rows = high_alpha_rows(points)
    assert len(rows) == 1 + 11 + 3
    assert rows[-1].startswith("α > 15°")
