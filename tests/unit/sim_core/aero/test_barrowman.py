"""Barrowman normal force, CP and roll coefficients against independent references:
OpenRocket's unit-test rocket, Barrowman's printed worked examples (docs/references.md §1.1,
§1.2), closed-form nose volumes and strip-theory roll equilibrium."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from sim_core.aero import coefficients, reynolds_per_metre
from sim_core.aero.barrowman import (
    TRANSONIC_LIMIT_MACH,
    component_coefficients,
    fin_cn_alpha_single,
    normal_force,
    nose_volume,
    roll_coefficients,
    roll_forcing,
)
from sim_core.aero.interference import roll_damping_factor, roll_forcing_factor
from sim_core.validation.wind_tunnel import aero_only_vehicle
from sim_core.vehicle import load_vehicle

IN = 0.0254


def _vehicle(components, length_m, interference="barrowman"):
    """A vehicle around the given components; the motor and masses only satisfy the schema."""
    return aero_only_vehicle("test", components, length_m, {"interference": interference})


def _alpha_iii(count=3, interference="barrowman", cant_deg=0.0):
    return _vehicle(
        [
            {"type": "nose", "shape": "ogive", "length": 0.07, "diameter": 0.024, "mass": 0},
            {"type": "body", "length": 0.20, "diameter": 0.024, "mass": 0},
            {
                "type": "fins",
                "count": count,
                "root_chord": 0.05,
                "tip_chord": 0.03,
                "sweep": 0.02,
                "span": 0.05,
                "thickness": 0.0032,
                "position": 0.22,
                "cant_deg": cant_deg,
                "mass": 0,
            },
        ],
        0.27,
        interference,
    )


def _nose_only(**nose):
    nose = {"type": "nose", "length": 0.3, "diameter": 0.1, "mass": 0} | nose
    return _vehicle([nose, {"type": "body", "length": 0.5, "diameter": 0.1, "mass": 0}], 0.8)


def _part(vehicle, kind, mach=0.0):
    return next(p for p in component_coefficients(vehicle, mach) if p.kind == kind)


# --- OpenRocket's BarrowmanCalculatorTest rocket (Estes Alpha III, M 0.3) -------------------------


def test_openrocket_nose_has_cn_alpha_two_at_exact_ogive_cp():
    nose = _part(_alpha_iii(), "nose", 0.3)
    assert nose.cn_alpha == pytest.approx(2.0, abs=1e-9)
    assert nose.cp_m == pytest.approx(0.03235, abs=1e-5)


def test_openrocket_three_and_four_fin_sets_match_at_mach_0_3():
    assert _part(_alpha_iii(3), "fins", 0.3).cn_alpha == pytest.approx(24.146933, rel=1e-6)
    assert _part(_alpha_iii(4), "fins", 0.3).cn_alpha == pytest.approx(32.195911, rel=1e-6)


def test_openrocket_whole_rocket_cn_alpha_and_cp():
    cn, cp = normal_force(_alpha_iii(), 0.3)
    assert cn == pytest.approx(26.146933, rel=1e-6)
    assert cp == pytest.approx(0.22352, abs=3e-5)


def test_openrocket_figures_embed_mach_0_3_compressibility_not_mach_zero():
    # OpenRocket's expected values carry β = √(1 − 0.3²) in the fin formula: at M 0 they are 2 %
    # lower, so the figures above are not incompressible ones.
    at_zero = _part(_alpha_iii(), "fins", 0.0).cn_alpha
    assert at_zero == pytest.approx(24.146933 * 0.9825, rel=2e-3)


# --- Barrowman's printed worked examples (incompressible, lengths in inches, 1 %) ---------------


def _testbed_ii():
    # Boattail 0.976 → 0.736 in over 1.375 in from 9.75 in; the fins sit on the 0.736 in tail.
    return _vehicle(
        [
            {
                "type": "nose",
                "shape": "ogive",
                "length": "2.75 in",
                "diameter": "0.976 in",
                "mass": 0,
            },
            {"type": "body", "length": "7 in", "diameter": "0.976 in", "mass": 0},
            {
                "type": "transition",
                "length": "1.375 in",
                "fore_diameter": "0.976 in",
                "aft_diameter": "0.736 in",
                "mass": 0,
            },
            {"type": "body", "length": "8.5 in", "diameter": "0.736 in", "mass": 0},
            {
                "type": "fins",
                "count": 4,
                "root_chord": "3 in",
                "tip_chord": "2 in",
                "span": "1.5 in",
                "sweep": "1.5 in",
                "position": "16.625 in",
                "mass": 0,
            },
        ],
        19.625 * IN,
    )


def _aerobee_350():
    return _vehicle(
        [
            {"type": "nose", "shape": "ogive", "length": "110 in", "diameter": "22 in", "mass": 0},
            {"type": "body", "length": "340.45 in", "diameter": "22 in", "mass": 0},
            {
                "type": "fins",
                "count": 4,
                "root_chord": "50 in",
                "tip_chord": "25 in",
                "span": "34.2 in",
                "sweep": "34.2 in",
                "position": "400.45 in",
                "mass": 0,
            },
        ],
        450.45 * IN,
    )


def _javelin():
    return _vehicle(
        [
            {
                "type": "nose",
                "shape": "ogive",
                "length": "3.6 in",
                "diameter": "0.75 in",
                "mass": 0,
            },
            {"type": "body", "length": "9.2 in", "diameter": "0.75 in", "mass": 0},
            {
                "type": "fins",
                "count": 4,
                "root_chord": "1.6 in",
                "tip_chord": "0.85 in",
                "span": "1.65 in",
                "sweep": "0.75 in",
                "position": "11.2 in",
                "mass": 0,
            },
        ],
        12.8 * IN,
    )


@pytest.mark.parametrize(
    ("build", "cn_total", "cp_total_in", "cn_fins", "cp_fins_in"),
    [
        (_testbed_ii, 21.44, 16.7, 20.3, 17.958),
        (_aerobee_350, 21.5, 391.0, 19.5, 425.37),
        (_javelin, 35.9, 11.3, 33.9, 11.86),
    ],
    ids=["testbed_ii", "aerobee_350", "javelin"],
)
def test_barrowman_printed_examples_within_one_percent(
    build, cn_total, cp_total_in, cn_fins, cp_fins_in
):
    vehicle = build()
    cn, cp = normal_force(vehicle, 0.0)
    fins = _part(vehicle, "fins")
    assert cn == pytest.approx(cn_total, rel=0.01)
    assert cp / IN == pytest.approx(cp_total_in, rel=0.01)
    assert fins.cn_alpha == pytest.approx(cn_fins, rel=0.01)
    assert fins.cp_m / IN == pytest.approx(cp_fins_in, rel=0.01)


def test_testbed_boattail_has_negative_lift_at_frustum_centroid_of_area_change():
    tr = _part(_testbed_ii(), "transition")
    assert tr.cn_alpha == pytest.approx(2 * ((0.736 / 0.976) ** 2 - 1), rel=1e-9)
    # Independent form of the frustum CP: x_f + (L·A_aft − V)/(A_aft − A_fore).
    length, rf, ra = 1.375 * IN, 0.488 * IN, 0.368 * IN
    volume = math.pi * length / 3 * (rf * rf + rf * ra + ra * ra)
    x = 9.75 * IN + (length * math.pi * ra * ra - volume) / (math.pi * (ra * ra - rf * rf))
    assert tr.cp_m == pytest.approx(x, rel=1e-9)


# --- nose shapes: CNα = 2, CP = L − V/A_base against closed-form volumes -------------------------


@pytest.mark.parametrize(
    ("nose", "cp_over_length"),
    [
        ({"shape": "conical"}, 2 / 3),
        ({"shape": "von_karman"}, 1 / 2),  # V = π R² L / 2 for the LD-Haack profile
        ({"shape": "power", "power": 0.5}, 1 / 2),  # V = π R² L/(2n + 1)
        ({"shape": "power", "power": 0.75}, 0.6),
        ({"shape": "elliptical"}, 1 / 3),  # half prolate spheroid, V = (2/3) π R² L
    ],
    ids=["conical", "von_karman", "power_0.5", "power_0.75", "elliptical"],
)
def test_nose_cp_follows_exact_volume_for_each_shape(nose, cp_over_length):
    part = _part(_nose_only(**nose), "nose")
    assert part.cn_alpha == pytest.approx(2.0, abs=1e-9)
    assert part.cp_m == pytest.approx(cp_over_length * 0.3, rel=2e-5)


def test_custom_profile_nose_cp_from_its_piecewise_volume():
    # Cone to r 0.05 over 0.1 m, then straight to the base: volume of a cone plus a cylinder.
    vehicle = _nose_only(shape="custom", profile=[[0, 0], [0.1, 0.05], [0.3, 0.05]])
    volume = math.pi * 0.05**2 * (0.1 / 3 + 0.2)
    assert _part(vehicle, "nose").cp_m == pytest.approx(
        0.3 - volume / (math.pi * 0.05**2), rel=1e-9
    )


def test_blunt_tipped_cone_volume_matches_quadrature_of_its_outline():
    vehicle = _nose_only(shape="conical", tip_radius=0.01)
    nose = vehicle.components[0]

    # Sphere cap (x < r_n, where it is wider) merged with the cone r = R x / L.
    def r(x):
        cone = 0.05 * x / 0.3
        cap = math.sqrt(max(2 * 0.01 * x - x * x, 0.0)) if x < 0.01 else 0.0
        return max(cone, cap)

    exact = quad(lambda x: math.pi * r(x) ** 2, 0, 0.3, points=[0.01], limit=200)[0]
    assert nose_volume(nose) == pytest.approx(exact, rel=1e-6)
    assert _part(vehicle, "nose").cp_m < 0.2  # blunting moves the CP forward of 2L/3


def test_body_tube_carries_no_linear_normal_force():
    for part in component_coefficients(_alpha_iii(), 0.5):
        if part.kind == "body":
            assert part.cn_alpha == 0.0


# --- interference and compressibility ----------------------------------------------------------


def test_pitts_option_scales_fins_by_one_plus_lambda_over_barrowman():
    lam = 0.012 / 0.062
    pitts = _part(_alpha_iii(interference="pitts"), "fins", 0.3).cn_alpha
    barrowman = _part(_alpha_iii(interference="barrowman"), "fins", 0.3).cn_alpha
    # K_W(B) + K_B(W) = (1 + λ)² against Barrowman's 1 + λ, both at the fin CP.
    assert pitts / barrowman == pytest.approx(1 + lam, rel=1e-12)
    assert _part(_alpha_iii(interference="pitts"), "fins").cp_m == pytest.approx(0.239375)


def test_high_aspect_ratio_fin_follows_prandtl_glauert_and_holds_above_limit():
    fins = _vehicle(
        [
            {"type": "nose", "shape": "ogive", "length": 0.1, "diameter": 0.05, "mass": 0},
            {"type": "body", "length": 0.3, "diameter": 0.05, "mass": 0},
            {
                "type": "fins",
                "count": 4,
                "root_chord": 0.02,
                "tip_chord": 0.02,
                "span": 5.0,
                "mass": 0,
            },
        ],
        0.4,
    ).components[2]
    a_ref = math.pi * 0.05**2 / 4
    base = fin_cn_alpha_single(fins, a_ref, 0.0)
    for m in (0.3, 0.6, 0.8):
        assert fin_cn_alpha_single(fins, a_ref, m) / base == pytest.approx(
            1 / math.sqrt(1 - m * m), rel=5e-3
        )
    held = fin_cn_alpha_single(fins, a_ref, TRANSONIC_LIMIT_MACH)
    assert fin_cn_alpha_single(fins, a_ref, 0.95) == held
    assert fin_cn_alpha_single(fins, a_ref, 2.0) == held


def test_vehicle_cn_alpha_rises_with_mach_to_the_transonic_limit_then_holds():
    mach = np.linspace(0.0, 1.5, 151)
    cn, cp = normal_force(_alpha_iii(), mach)
    below = mach <= TRANSONIC_LIMIT_MACH
    assert np.all(np.diff(cn[below]) > 0)
    assert np.all(cn[~below] == cn[below][-1])
    scalar_cn, scalar_cp = normal_force(_alpha_iii(), 0.55)
    assert np.interp(0.55, mach, cn) == pytest.approx(scalar_cn, rel=1e-4)
    assert np.interp(0.55, mach, cp) == pytest.approx(scalar_cp, rel=1e-4)


def test_component_pairs_reproduce_vehicle_cn_alpha_and_cp():
    vehicle = load_vehicle("vehicles/hpr-example.json")
    parts = component_coefficients(vehicle, 0.4)
    cn, cp = normal_force(vehicle, 0.4)
    assert sum(p.cn_alpha for p in parts) == pytest.approx(cn)
    assert sum(p.cn_alpha * p.cp_m for p in parts) / cn == pytest.approx(cp)


# --- roll ----------------------------------------------------------------------------------------


def test_roll_damping_opposes_roll_and_forcing_is_positive_per_radian():
    cld, clp = roll_coefficients(_alpha_iii(), 0.3)
    assert cld > 0
    assert clp < 0


def test_roll_forcing_is_proportional_to_cant():
    one = roll_forcing(_alpha_iii(cant_deg=1.0), 0.3)
    two = roll_forcing(_alpha_iii(cant_deg=2.0), 0.3)
    minus_two = roll_forcing(_alpha_iii(cant_deg=-2.0), 0.3)
    assert roll_forcing(_alpha_iii(cant_deg=0.0), 0.3) == 0.0
    assert two == pytest.approx(2 * one, rel=1e-12)
    assert minus_two == pytest.approx(-two, rel=1e-12)
    cld, _ = roll_coefficients(_alpha_iii(cant_deg=2.0), 0.3)
    assert two == pytest.approx(cld * math.radians(2.0), rel=1e-12)


def test_steady_spin_matches_strip_theory_of_canted_fins():
    # Strips at radius y see incidence δ − p·y/V; zero net roll moment when
    # p/V = δ·∫c·y dy / ∫c·y² dy, whatever the fins' lift slope, times the body's effect on
    # forcing over its effect on damping, k_T(B)/k_R(B).
    vehicle = _alpha_iii(cant_deg=1.0)
    cld, clp = roll_coefficients(vehicle, 0.3)
    d = vehicle.reference_diameter_m
    delta = math.radians(1.0)
    p_hat = -cld * delta / clp  # p·d/(2V)
    r, s, cr, ct = 0.012, 0.05, 0.05, 0.03
    chord = lambda y: cr + (ct - cr) * (y - r) / s  # noqa: E731
    m1 = quad(lambda y: chord(y) * y, r, r + s)[0]
    m2 = quad(lambda y: chord(y) * y * y, r, r + s)[0]
    tau = (r + s) / r
    body = roll_forcing_factor(tau) / roll_damping_factor(tau, ct / cr)
    assert 2 * p_hat / d == pytest.approx(delta * m1 / m2 * body, rel=1e-10)


# --- package-level coefficients() --------------------------------------------------------------


def test_coefficients_gather_normal_force_roll_and_drag_at_sea_level_reynolds():
    vehicle = load_vehicle("vehicles/hpr-example.json")
    c = coefficients(vehicle, 0.3)
    cn, cp = normal_force(vehicle, 0.3)
    assert (c.cn_alpha, c.cp_m) == pytest.approx((cn, cp))
    assert c.reynolds_per_m == pytest.approx(1.225 * 340.29 * 0.3 / 1.789e-5)
    assert c.clp < 0 and c.cl_delta > 0 and c.cl_cant == 0.0
    assert 0.3 < c.cd_power_off < 0.6
    assert c.cd_power_on == c.cd_power_off  # no nozzle exit given
    assert coefficients(vehicle, 0.3, nozzle_exit_d=0.07).cd_power_on < c.cd_power_off
    x_cg = 1.6
    expected = sum(p.cn_alpha * (p.cp_m - x_cg) ** 2 for p in component_coefficients(vehicle, 0.3))
    assert c.pitch_damping_sum(x_cg) == pytest.approx(expected)


def test_reynolds_number_at_altitude_uses_standard_atmosphere():
    # US 1976 at 10 km: ρ 0.41351 kg/m³, a 299.53 m/s, μ 1.4577e-5 Pa·s.
    assert reynolds_per_metre(1.0, 10_000.0) == pytest.approx(
        0.41351 * 299.53 / 1.4577e-5, rel=2e-3
    )
    vehicle = load_vehicle("vehicles/hpr-example.json")
    assert coefficients(vehicle, 0.5, reynolds_per_m=1e6).reynolds_per_m == 1e6
