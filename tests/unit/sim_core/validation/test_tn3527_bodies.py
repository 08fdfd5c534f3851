"""The supersonic body model against NACA TN 3527's tables (data set
``wind_tunnel/tn_3527_bodies.json``): cone- and tangent-ogive-cylinders of nose fineness 3, 5 and
7 with 0–10 diameters of cylinder, Mach 3.00–6.28, each with the report's own second-order
shock-expansion value and its wind-tunnel measurement (α = 0 intercepts, so no body lift enters).

Measured (printed by ``make validate-aero``): against the 120 measurements CNα −8.1 … +8.8 %
(rms 3.3 %), 97.5 % of them within the report's estimated measurement error; CP −0.20 … +0.33
caliber except the fineness-3 ogive-cylinders at Mach 5.05, where the model's CP lies up to 0.55
caliber ahead of the tunnel's (and 0.68 ahead of the report's method, which agrees with the
tunnel there). Not explained: in that block alone both of the report's columns put the CP
0.4–0.6 caliber aft of their own Mach 4.24 and 6.28 values, while the CNα is smooth in Mach; the
model is smooth in both. Against the report's method (144 values) CNα −4.2 … +4.7 %, CP
−0.18 … +0.26 caliber outside that block. The bounds are those figures with a small margin."""

import numpy as np
import pytest

from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import compare_tn3527

DATA = data_path("wind_tunnel/tn_3527_bodies.json")


@pytest.fixture(scope="module")
def points():
    return compare_tn3527(DATA)


def _odd_block(p) -> bool:  # noqa: ANN001
    return p.nose == "ogive" and p.fineness == 3 and p.mach == 5.05


def test_data_set_is_the_reports_two_tables(points):
    assert len(points) == 144
    measured = [p for p in points if p.cn_alpha_measured is not None]
    assert len(measured) == 120  # the 8-diameter afterbodies were computed, not tested
    assert all(p.afterbody_calibers == 8 for p in points if p.cn_alpha_measured is None)
    # the transcription carries the six values docs/references.md §1.4 quotes from the same report
    quoted = {
        ("cone", 3, 3.0, 0): (1.83, 2.00),
        ("cone", 3, 3.0, 10): (3.40, 3.48),
        ("ogive", 3, 3.0, 0): (2.19, 1.59),
        ("ogive", 3, 5.05, 0): (1.98, 1.55),
        ("ogive", 5, 3.0, 4): (3.06, 3.55),
        ("ogive", 7, 4.24, 0): (2.40, 3.75),
    }
    for p in points:
        key = (p.nose, p.fineness, p.mach, p.afterbody_calibers)
        if key in quoted:
            assert (p.cn_alpha_published, p.cp_published) == quoted.pop(key)
    assert not quoted


def test_normal_force_within_nine_percent_of_every_measurement(points):
    measured = [p for p in points if p.cn_alpha_measured is not None]
    err = np.array([p.cn_alpha_model / p.cn_alpha_measured - 1 for p in measured])
    assert np.max(np.abs(err)) < 0.095  # measured −8.1 … +8.8 %
    assert np.sqrt(np.mean(err**2)) < 0.04  # measured 3.3 %
    inside = [
        abs(p.cn_alpha_model - p.cn_alpha_measured) <= p.measurement_error[0] for p in measured
    ]
    assert np.mean(inside) > 0.95  # measured 117 of 120 within the report's error estimate


def test_centre_of_pressure_within_a_third_of_a_caliber_of_the_tunnel(points):
    measured = [p for p in points if p.cp_measured is not None]
    cp = np.array([p.cp_model - p.cp_measured for p in measured if not _odd_block(p)])
    assert len(cp) == 115 and np.max(np.abs(cp)) < 0.36  # measured −0.20 … +0.33
    odd = np.array([p.cp_model - p.cp_measured for p in measured if _odd_block(p)])
    assert np.all(odd > -0.6)  # measured +0.07 (nose alone), −0.19 … −0.55 with a cylinder


def test_afterbody_lift_grows_with_cylinder_length_as_measured(points):
    # The cylinder's share: CNα(afterbody) − CNα(nose alone), rising and levelling off.
    for nose in ("cone", "ogive"):
        for fineness in (3.0, 5.0, 7.0):
            for mach in (3.0, 4.24, 5.05, 6.28):
                rows = sorted(
                    (p for p in points if (p.nose, p.fineness, p.mach) == (nose, fineness, mach)),
                    key=lambda p: p.afterbody_calibers,
                )
                cn = np.array([p.cn_alpha_model for p in rows])
                assert np.all(np.diff(cn) > 0), (nose, fineness, mach)
                assert np.diff(cn)[-1] < np.diff(cn)[0]


def test_model_reproduces_the_reports_own_method(points):
    err = np.array([p.cn_alpha_model / p.cn_alpha_published - 1 for p in points])
    assert np.max(np.abs(err)) < 0.05  # measured −4.2 … +4.7 %
    cp = np.array([p.cp_model - p.cp_published for p in points if not _odd_block(p)])
    assert np.max(np.abs(cp)) < 0.28  # measured −0.18 … +0.26
