"""Normal force at 6–21° incidence (sim_core.aero.high_alpha_validation) against the Arcas Robin
bodies' measured C_N (NASA TN D-4014, fins off, Mach 1.5–4.63; tests/data/wind_tunnel)."""

from pathlib import Path

import numpy as np
import pytest

from sim_core.aero.high_alpha_validation import compare_high_alpha, high_alpha_rows

DATA = Path(__file__).resolve().parents[3] / "data" / "wind_tunnel" / "arcas_robin_high_alpha.json"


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


def test_below_ten_degrees_the_model_is_right_on_average(points):
    # 22 points at 5.5–8.5°, each read to ±0.02–0.03 in C_N of 0.3–1.3 (2–10 %): the mean error
    # is within ±10 % (it is −2 %), though single Mach numbers range −29 … +23 %.
    low = np.array([p.error for p in points if p.alpha_deg < 10.0])
    assert low.size == 22
    assert abs(low.mean()) < 0.10


def test_the_body_lift_term_is_most_of_the_normal_force_at_large_incidence():
    # Linear theory alone (crossflow_k = 0) reads every point 40–85 % low: the measured
    # nonlinearity is the viscous cross-flow lift that Jorgensen's term supplies.
    linear = compare_high_alpha(DATA, {"crossflow_k": 0.0})
    assert all(p.error < -0.40 for p in linear)


def test_high_alpha_table_summarises_each_body_and_band(points):
    rows = high_alpha_rows(points)
    assert len(rows) == 1 + 11 + 3
    assert rows[-1].startswith("α > 15°")
