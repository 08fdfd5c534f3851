"""The computed coefficients against another code's: RASAero II's export of RocketPy's Calisto
(data set ``rasaero/``). RASAero II implements the Rogers modified Barrowman method, so with the
classical interference factor the two Barrowman implementations must agree where compressibility
is negligible; elsewhere the bounds are the measured differences with a small margin, so a change
that moves the model away from RASAero fails. The reference values are the export's own rows."""

import numpy as np
import pytest

from sim_core import fly
from sim_core.validation import data_path
from sim_core.validation.code_comparison import compare_rasaero, read_reference
from sim_core.vehicle import load_vehicle

EXPORT = data_path("rasaero/calisto-rasaero-ii.csv")
VEHICLE = data_path("rasaero/calisto.json")


@pytest.fixture(scope="module")
def classical():
    return compare_rasaero(VEHICLE, EXPORT, {"interference": "barrowman"})


@pytest.fixture(scope="module")
def default():
    return compare_rasaero(VEHICLE, EXPORT)


def _select(points, low, high):
    return [p for p in points if low <= p.mach <= high]


def test_reference_slope_is_the_potential_normal_force_over_the_angle():
    ref = {r.mach: r for r in read_reference(EXPORT)}
    assert len(ref) == 25  # the Mach numbers with both an α = 0 and an α = 2° row
    # CN Potential 0.2125855177372733 at 2° (every subsonic row), 0.2852101611011424 at Mach 1.2
    assert ref[0.5].cn_alpha == pytest.approx(0.2125855177372733 / np.radians(2.0), rel=1e-12)
    assert ref[1.2].cn_alpha == pytest.approx(0.2852101611011424 / np.radians(2.0), rel=1e-12)
    assert ref[1.2].cp_m == pytest.approx(73.14357262573197 * 0.0254, rel=1e-12)


def test_classical_barrowman_agrees_with_rasaero_at_low_mach(classical):
    for p in _select(classical, 0.0, 0.3):
        assert abs(p.cn_alpha_error) < 0.02, p  # measured ≤ 1.5 %
        assert abs(p.cp_error_calibers) < 0.15, p  # measured ≤ 0.10 cal


def test_classical_supersonic_normal_force_and_cp_stay_near_rasaero(classical):
    # The supersonic fins (Busemann strip theory) and body (shock-expansion, linear theory on the
    # boattail) are Karman's own; RASAero's are Rogers's. Measured, Mach 1.2–2.2: CNα
    # +3…+13 %, CP 0…0.54 cal ahead of RASAero's (the boattail's negative lift, at the tail).
    sup = _select(classical, 1.2, 2.2)
    assert len(sup) == 11
    assert all(0.0 < p.cn_alpha_error < 0.15 for p in sup)
    assert all(-0.6 < p.cp_error_calibers < 0.05 for p in sup)


def test_default_pitts_interference_exceeds_rasaero_by_the_carryover(default, classical):
    # RASAero, like Barrowman, uses 1 + r/(s + r) and no lift carried onto the body: the default's
    # K_W(B) + K_B(W) puts the fins' share up by (1 + λ)²/(1 + λ) = 1 + λ (λ = 0.388 here), the
    # CNα up by a third and the CP 1.3 cal aft at low Mach (measured: +33 %, +1.30 cal at M 0.1).
    low = _select(default, 0.05, 0.15)[0]
    assert 0.30 < low.cn_alpha_error < 0.36 and 1.2 < low.cp_error_calibers < 1.4
    assert max(abs(p.cn_alpha_error) for p in default) < 0.65  # measured 61.5 % (Mach 0.9)
    assert max(abs(p.cp_error_calibers) for p in default) < 2.1  # measured 2.03 cal
    # the whole difference is the interference option: the body and drag are shared
    for p, q in zip(default, classical, strict=True):
        assert p.cd_model == q.cd_model


def test_drag_agrees_with_rasaero_on_a_smooth_surface():
    points = compare_rasaero(VEHICLE, EXPORT, {"surface_roughness": 0.0})
    # Below Mach 0.1 the export's Reynolds number (< 6e6 on 2.5 m) is in the laminar–turbulent
    # transition, where the two codes' transition models differ; compared from Mach 0.1.
    sub = _select(points, 0.1, 0.95)
    assert all(abs(p.cd_error) < 0.08 for p in sub)  # measured −1.6 … +6.9 %
    sup = _select(points, 1.2, 2.2)
    assert all(-0.17 < p.cd_error < 0.02 for p in sup)  # measured +0.1 … −14.5 %: ours lower


def test_calisto_flies_on_the_imported_table_close_to_the_computed_model():
    computed = fly(load_vehicle(VEHICLE))
    imported = fly(load_vehicle(data_path("rasaero/calisto-rasaero-imported.json")))
    assert computed.ok and imported.ok
    a, b = computed.summary["apogee_m"], imported.summary["apogee_m"]
    # measured: 2922 m computed (20 µm roughness) vs 3091 m on RASAero's drag, −5.5 %
    assert -0.08 < a / b - 1 < -0.03
    # the imported CP is the one flown: the static margins differ by the CP difference of the
    # two models at low Mach, (1.847 − 1.683 m)/0.127 m = 1.3 cal
    gap = computed.summary["min_stability_cal"] - imported.summary["min_stability_cal"]
    assert gap == pytest.approx(1.3, abs=0.15)
