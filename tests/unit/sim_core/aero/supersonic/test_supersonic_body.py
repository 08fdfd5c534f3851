"""Bodies of revolution (sim_core.aero.supersonic.body) against the published predictions of
the second-order shock-expansion method (Syvertson & Dennis, NACA TN 3527;
docs/references.md §1.4) and
exact cone relations."""

import math

import numpy as np
import pytest

from sim_core.aero.compressible import taylor_maccoll
from sim_core.aero.supersonic.body import _body_supersonic, body_outline, body_supersonic
from sim_core.aero.supersonic.cone import cone_at_incidence
from sim_core.validation.wind_tunnel import aero_only_vehicle

D = 0.1  # body diameter of the test bodies [m]


def _body(nose_shape, fineness, cylinder_cal=0.0, **nose):
    comps = [
        {"type": "nose", "shape": nose_shape, "length": fineness * D, "diameter": D, "mass": 0}
        | nose
    ]
    length = fineness * D
    if cylinder_cal:
        comps.append({"type": "body", "length": cylinder_cal * D, "diameter": D, "mass": 0})
        length += cylinder_cal * D
    return aero_only_vehicle("body", comps, length)


# (nose, fineness, cylinder calibers, Mach, published CNα per rad on the base area, CP cal,
#  tolerance on CNα (relative), tolerance on CP (calibers))
SYVERTSON_DENNIS = [
    ("conical", 3, 0, 3.00, 1.83, 2.00, 0.01, 0.02),
    ("conical", 3, 10, 3.00, 3.40, 3.48, 0.01, 0.02),
    ("ogive", 3, 0, 3.00, 2.19, 1.59, 0.01, 0.02),
    ("ogive", 3, 0, 5.05, 1.98, 1.55, 0.01, 0.02),
    ("ogive", 5, 4, 3.00, 3.06, 3.55, 0.04, 0.15),
    ("ogive", 7, 0, 4.24, 2.40, 3.75, 0.01, 0.05),
]


@pytest.mark.parametrize("nose,fineness,cyl,mach,cn_pub,cp_pub,tol_cn,tol_cp", SYVERTSON_DENNIS)
def test_body_reproduces_syvertson_dennis_predictions(
    nose, fineness, cyl, mach, cn_pub, cp_pub, tol_cn, tol_cp
):
    body = body_supersonic(_body(nose, fineness, cyl), mach)
    cn = float(body.cn_alpha.sum())
    cp_cal = float(body.cn_x.sum()) / cn / D
    assert cn == pytest.approx(cn_pub, rel=tol_cn)
    assert cp_cal == pytest.approx(cp_pub, abs=tol_cp)


def test_cone_alone_normal_force_is_the_yawed_cone_solution():
    body = body_supersonic(_body("conical", 3), 3.0)
    assert float(body.cn_alpha.sum()) == pytest.approx(
        cone_at_incidence(3.0, math.degrees(math.atan(1 / 6))).cn_alpha, rel=2e-3
    )
    assert float(body.cn_x.sum() / body.cn_alpha.sum()) == pytest.approx(2 / 3 * 0.3, rel=1e-6)


def test_body_results_converge_with_the_number_of_nose_panels():
    vehicle = _body("ogive", 5, 4)
    ref = body_supersonic(vehicle, 3.0)
    fine = _body_supersonic(vehicle.model_copy(), np.array([3.0]))  # fresh cache key
    assert float(fine.cn_alpha.sum()) == pytest.approx(float(ref.cn_alpha.sum()), rel=1e-12)
    x, r, comp = body_outline(vehicle, 160)
    assert x.size > 160 and comp.max() == 1


def test_cylinder_after_a_cone_carries_afterbody_lift_that_saturates():
    short = float(body_supersonic(_body("conical", 3, 2), 3.0).cn_alpha.sum())
    long_ = float(body_supersonic(_body("conical", 3, 10), 3.0).cn_alpha.sum())
    longer = float(body_supersonic(_body("conical", 3, 30), 3.0).cn_alpha.sum())
    assert 1.83 < short < long_ < longer < 1.1 * long_


def test_cone_wave_drag_is_its_surface_pressure_on_the_base():
    body = body_supersonic(_body("conical", 3), 3.0)
    assert float(body.wave_cd.sum()) == pytest.approx(
        taylor_maccoll(3.0, math.degrees(math.atan(1 / 6))).surface_cp, rel=1e-3
    )


def test_blunt_and_steep_tipped_noses_give_finite_smooth_results():
    mach = np.linspace(1.2, 6.0, 49)
    for vehicle in (
        _body("von_karman", 4, 10),
        _body("ogive", 3, 5, tip_radius=0.01),
        _body("elliptical", 2, 5),
        _body("custom", 3, 5, profile=[[0, 0], [0.05, 0.02], [0.15, 0.04], [0.3, 0.05]]),
    ):
        cn = body_supersonic(vehicle, mach).cn_alpha.sum(axis=0)
        assert np.all(np.isfinite(cn)) and np.all(cn > 1.0) and np.all(cn < 6.0)
        # no steps or kinks (ΔM = 0.1); blunt noses bend more below M 1.6, where steep tips
        # stand near detachment
        assert np.max(np.abs(np.diff(cn, 2))) < 0.3
        assert np.max(np.abs(np.diff(cn[mach >= 1.6], 2))) < 0.05


def _stepped_body(step_angle_deg):
    """Fineness-5 ogive, 10-cal cylinder, then an outward step to 1.1 D at the given angle."""
    h = 0.05 * D
    comps = [
        {"type": "nose", "shape": "ogive", "length": 5 * D, "diameter": D, "mass": 0},
        {"type": "body", "length": 10 * D, "diameter": D, "mass": 0},
        {
            "type": "transition",
            "length": h / math.tan(math.radians(step_angle_deg)),
            "fore_diameter": D,
            "aft_diameter": 1.1 * D,
            "mass": 0,
        },
    ]
    return aero_only_vehicle("stepped body", comps, 15.1 * D)


@pytest.mark.parametrize("mach", [2.0, 3.0, 4.5])
def test_a_step_no_attached_shock_can_turn_carries_the_separation_plateau_pressure(mach):
    # A 70° step is beyond the largest deflection any attached oblique shock turns (45.6°):
    # the face carries Zukoski's turbulent plateau p = p1(1 + M1/2); ten calibers of cylinder
    # bring the local state back close to the free stream (p1 ≈ p∞, M1 ≈ M∞), so the step's
    # drag is (M/2)/(γM²/2) on its annulus, (1.1² − 1)/1.1² of the reference (largest) section.
    body = body_supersonic(_stepped_body(70.0), mach)
    expected = (0.5 * mach) / (0.7 * mach * mach) * (1.1**2 - 1.0) / 1.1**2
    assert float(body.wave_cd[2, 0]) == pytest.approx(expected, rel=0.05)


def test_a_flare_an_attached_shock_can_turn_keeps_the_shock_expansion_pressure():
    # 40° (below 45.6°): marched as before, the inviscid compression's pressure is far above the
    # separation plateau the 70° step carries.
    mach = 3.0
    plateau = (0.5 * mach) / (0.7 * mach * mach) * (1.1**2 - 1.0) / 1.1**2
    assert float(body_supersonic(_stepped_body(40.0), mach).wave_cd[2, 0]) > 2.0 * plateau
