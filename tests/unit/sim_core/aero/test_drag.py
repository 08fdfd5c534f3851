"""Drag build-up against flat-plate friction laws, gas-dynamic relations, hand-computed areas and
a comparable vehicle's published drag curve (RocketPy's Calisto)."""

import csv
import math

import numpy as np
import pytest

from sim_core.aero.drag import (
    RE_CRIT,
    base_drag_coefficient,
    drag_breakdown,
    drag_coefficient,
    laminar_cf,
    skin_friction,
    smooth_cf,
    stagnation_pressure_coefficient,
    turbulent_cf,
)
from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import aero_only_vehicle
from sim_core.vehicle import load_vehicle

IN = 0.0254
CALISTO = data_path("rasaero/calisto-rocketpy-power-off-drag.csv")


def _sea_level_re(mach):
    return 1.225 * 340.29 * np.asarray(mach, dtype=float) / 1.789e-5


@pytest.fixture(scope="module")
def hpr():
    return load_vehicle("vehicles/hpr-example.json")


def _vehicle(components, length_m, roughness=20e-6):
    return aero_only_vehicle("test", components, length_m, {"surface_roughness": roughness})


def _finned(section="rounded", nose=None, tail=None, roughness=20e-6):
    nose = nose or {"shape": "ogive"}
    comps = [
        {"type": "nose", "length": 0.4, "diameter": 0.1, "mass": 0} | nose,
        {"type": "body", "length": 1.2, "diameter": 0.1, "mass": 0},
    ]
    length = 1.6
    if tail:
        comps.append(tail)
        length += tail["length"]
    comps.append(
        {
            "type": "fins",
            "count": 4,
            "root_chord": 0.15,
            "tip_chord": 0.06,
            "span": 0.1,
            "sweep": 0.08,
            "thickness": 0.004,
            "cross_section": section,
            "position": 1.6 - 0.15,
            "mass": 0,
        }
    )
    return _vehicle(comps, length, roughness)


# --- skin friction ----------------------------------------------------------------------------


def test_laminar_friction_is_blasius_below_critical_reynolds():
    for re in (2e4, 1e5, 4.9e5):
        assert float(skin_friction(re)) == pytest.approx(1.328 / math.sqrt(re), rel=1e-12)


@pytest.mark.parametrize("re", [1e6, 1e7, 1e8, 1e9])
def test_turbulent_form_agrees_with_schlichting_within_five_percent(re):
    schlichting = 0.455 / math.log10(re) ** 2.58
    assert float(turbulent_cf(re)) == pytest.approx(schlichting, rel=0.05)


def test_friction_is_continuous_through_transition_and_tends_to_turbulent():
    below = float(smooth_cf(RE_CRIT * (1 - 1e-9)))
    above = float(smooth_cf(RE_CRIT * (1 + 1e-9)))
    assert above == pytest.approx(below, rel=1e-6)
    assert float(smooth_cf(1e9)) == pytest.approx(float(turbulent_cf(1e9)), rel=2e-3)
    assert float(smooth_cf(1e7)) < float(turbulent_cf(1e7))  # the laminar run lowers it
    assert float(laminar_cf(RE_CRIT)) == pytest.approx(1.328 / math.sqrt(RE_CRIT))


def test_tripped_boundary_layer_is_turbulent_from_the_leading_edge():
    # A grit strip or rough leading edge: the fully turbulent law at every Re, with its
    # compressibility factor; it exceeds the natural-transition value most where the laminar
    # run is long (Re near Re_crit) and tends to it at high Re.
    for re, mach in ((2e5, 0.3), (7e5, 0.6), (1e7, 2.0)):
        tripped = float(skin_friction(re, 0.0, mach, tripped=True))
        assert tripped == pytest.approx(
            float(turbulent_cf(re)) * (1 + 0.15 * mach**2) ** -0.58, rel=1e-12
        )
        assert tripped > float(skin_friction(re, 0.0, mach))
    ratio = [float(skin_friction(re, tripped=True)) / float(skin_friction(re)) for re in (7e5, 1e9)]
    assert ratio[0] > 1.8 and ratio[1] == pytest.approx(1.0, abs=3e-3)


def test_vehicle_files_boundary_layer_option_raises_friction_not_pressure_drag():
    natural = _finned()
    tripped = aero_only_vehicle(
        "test",
        [c.model_dump() for c in natural.components],
        natural.length_m,
        {"surface_roughness": 20e-6, "boundary_layer": "tripped"},
    )
    a = drag_breakdown(natural, 0.5, 3e6)
    b = drag_breakdown(tripped, 0.5, 3e6)
    assert b["friction_fins"] > a["friction_fins"] and b["friction_body"] >= a["friction_body"]
    assert b["base"] == a["base"] and b["nose_pressure"] == a["nose_pressure"]


def test_rough_wall_limit_takes_over_at_high_reynolds():
    k_over_l = 20e-6 / 2.5
    assert float(skin_friction(1e9, k_over_l)) == pytest.approx(0.032 * k_over_l**0.2, rel=1e-12)
    # a smooth-wall value above the rough limit wins
    assert float(skin_friction(1e5, k_over_l)) == pytest.approx(1.328 / math.sqrt(1e5))


@pytest.mark.parametrize("mach", [0.3, 0.5, 0.8])
def test_compressibility_lowers_friction_like_one_minus_tenth_mach_squared(mach):
    for k_over_l in (0.0, 1e-5):
        ratio = float(skin_friction(1e8, k_over_l, mach)) / float(skin_friction(1e8, k_over_l))
        assert ratio == pytest.approx(1 - 0.1 * mach * mach, rel=0.015)


# --- pressure terms -----------------------------------------------------------------------------


def test_stagnation_pressure_coefficient_matches_isentropic_and_pitot_relations():
    m = 0.2
    assert float(stagnation_pressure_coefficient(m)) == pytest.approx(
        1 + m * m / 4 + m**4 / 40, rel=1e-5
    )
    # M 1: (1.2^3.5 − 1)/0.7; M 2: pitot p02/p1 = 5.6404 (NACA 1135 tables).
    assert float(stagnation_pressure_coefficient(1.0)) == pytest.approx(
        (1.2**3.5 - 1) / 0.7, rel=1e-9
    )
    assert float(stagnation_pressure_coefficient(2.0)) == pytest.approx(
        (5.6404 - 1) / 2.8, rel=1e-4
    )


def test_base_drag_law_is_continuous_at_mach_one():
    assert float(base_drag_coefficient(0.0)) == pytest.approx(0.12)
    assert float(base_drag_coefficient(1.0 - 1e-9)) == pytest.approx(
        float(base_drag_coefficient(1.0 + 1e-9)), rel=1e-6
    )
    assert float(base_drag_coefficient(2.0)) == pytest.approx(0.125)


def test_conical_nose_carries_subsonic_pressure_drag_and_ogive_none():
    cone = drag_breakdown(_finned(nose={"shape": "conical"}), 0.3, _sea_level_re(0.3))
    ogive = drag_breakdown(_finned(), 0.3, _sea_level_re(0.3))
    assert cone["nose_pressure"] == pytest.approx(0.8 * math.sin(math.atan(0.05 / 0.4)) ** 2)
    assert ogive["nose_pressure"] == 0.0


def test_blunt_tip_adds_stagnation_drag():
    sharp = drag_breakdown(_finned(), 0.5, _sea_level_re(0.5))
    blunt = drag_breakdown(
        _finned(nose={"shape": "ogive", "tip_radius": 0.01}), 0.5, _sea_level_re(0.5)
    )
    assert sharp["nose_tip"] == 0.0
    expected = 0.5 * 0.85 * float(stagnation_pressure_coefficient(0.5)) * (0.01 / 0.05) ** 2
    assert blunt["nose_tip"] == pytest.approx(expected)


def test_fin_section_orders_subsonic_drag_square_rounded_sharp():
    cd = {
        s: drag_coefficient(_finned(s), 0.5, _sea_level_re(0.5))
        for s in ("square", "rounded", "airfoil", "double_wedge", "hexagonal")
    }
    assert cd["square"] > cd["rounded"] > cd["airfoil"]
    assert cd["double_wedge"] == pytest.approx(cd["hexagonal"])
    assert cd["airfoil"] > cd["double_wedge"]  # rounded leading edge vs sharp


def test_short_boattail_acts_as_base_and_long_one_has_no_pressure_drag():
    def boattail(length):
        return {
            "type": "transition",
            "length": length,
            "fore_diameter": 0.1,
            "aft_diameter": 0.07,
            "mass": 0,
        }

    a_ref = math.pi * 0.05**2
    short = drag_breakdown(_finned(tail=boattail(0.02)), 0.3, _sea_level_re(0.3))  # γ = 0.67
    long_ = drag_breakdown(_finned(tail=boattail(0.12)), 0.3, _sea_level_re(0.3))  # γ = 4
    annulus = math.pi * (0.05**2 - 0.035**2) / a_ref
    cb = float(base_drag_coefficient(0.3))
    assert short["transitions"] == pytest.approx(cb * annulus)
    assert long_["transitions"] == 0.0
    assert long_["base"] == pytest.approx(cb * (0.035 / 0.05) ** 2)


# --- areas --------------------------------------------------------------------------------------


def test_wetted_areas_count_both_fin_faces_and_the_whole_body(hpr):
    # Hand figures in inches: fins 2 faces × 4 fins × (12 + 4)/2 × 5.5 in² = 352 in²,
    # body tubes π × 5.5 × 78 in² (the von Kármán nose is checked through a cone below).
    b = drag_breakdown(hpr, 0.3, _sea_level_re(0.3))
    a_ref = math.pi * (2.75 * IN) ** 2
    mac = (2 / 3) * (12 + 4 - 48 / 16) * IN
    cf_fin = float(skin_friction(_sea_level_re(0.3) * mac, 20e-6 / mac, 0.3))
    assert b["friction_fins"] == pytest.approx(
        cf_fin * (1 + 2 * 0.19 * IN / mac) * 352 * IN**2 / a_ref, rel=1e-9
    )

    cone = _vehicle(
        [
            {"type": "nose", "shape": "conical", "length": 0.4, "diameter": 0.1, "mass": 0},
            {"type": "body", "length": 1.2, "diameter": 0.1, "mass": 0},
        ],
        1.6,
    )
    wet = math.pi * 0.05 * math.hypot(0.05, 0.4) + math.pi * 0.1 * 1.2
    cf = float(skin_friction(_sea_level_re(0.3) * 1.6, 20e-6 / 1.6, 0.3))
    got = drag_breakdown(cone, 0.3, _sea_level_re(0.3))["friction_body"]
    assert got == pytest.approx(cf * (1 + 0.5 / 16) * wet / (math.pi * 0.05**2), rel=1e-6)


# --- whole vehicle ------------------------------------------------------------------------------


def test_hpr_example_subsonic_drag_is_typical_of_hpr_rockets(hpr):
    cd = drag_coefficient(hpr, 0.3, _sea_level_re(0.3), power_on=False)
    assert 0.35 < cd < 0.55


def _calisto():
    with CALISTO.open() as fh:
        rows = [(float(a), float(b)) for a, b in csv.reader(fh)]
    return np.array(rows).T


def test_hpr_drag_curve_has_the_shape_of_calisto_published_curve(hpr):
    mach_c, cd_c = _calisto()
    mach = np.linspace(0.1, 2.0, 191)
    cd = drag_coefficient(hpr, mach, _sea_level_re(mach))
    ref = np.interp(mach, mach_c, cd_c)
    sub = mach <= 0.8
    assert np.all(np.abs(cd[sub] / ref[sub] - 1) < 0.35)  # level comparable subsonic
    peak = mach[np.argmax(cd)]
    assert 0.95 <= peak <= 1.2  # transonic rise peaks near M 1 like Calisto's (M 1.06)
    assert 0.5 < cd.max() < 0.85
    assert cd[-1] < 0.8 * cd.max()  # and falls off supersonic
    assert 0.4 < np.interp(1.5, mach, cd) < 0.8


def test_power_on_fills_base_with_nozzle_exit(hpr):
    m, re = 0.4, _sea_level_re(0.4)
    off = drag_breakdown(hpr, m, re, power_on=False)
    on = drag_breakdown(hpr, m, re, power_on=True, nozzle_exit_d=0.07)
    assert on["total"] < off["total"]
    assert on["base"] == pytest.approx(off["base"] * (1 - (0.07 / (5.5 * IN)) ** 2))
    assert drag_coefficient(hpr, m, re, power_on=True) == off["total"]  # no nozzle given


def test_breakdown_terms_sum_to_total(hpr):
    b = drag_breakdown(hpr, 0.7, _sea_level_re(0.7))
    assert sum(v for k, v in b.items() if k != "total") == pytest.approx(b["total"])


@pytest.mark.parametrize("section", ["square", "rounded", "airfoil", "double_wedge", "hexagonal"])
def test_drag_is_continuous_in_mach(section):
    vehicle = _finned(
        section,
        nose={"shape": "conical", "tip_radius": 0.005},
        tail={
            "type": "transition",
            "length": 0.05,
            "fore_diameter": 0.1,
            "aft_diameter": 0.08,
            "mass": 0,
        },
    )
    mach = np.arange(0.02, 3.0, 1e-4)
    for re in (_sea_level_re(mach), np.full_like(mach, 3e6)):
        cd = drag_coefficient(vehicle, mach, re)
        assert np.all(np.isfinite(cd)) and np.all(cd > 0)
        assert np.max(np.abs(np.diff(cd))) < 1e-3  # steps of 1e-4 in Mach: no jumps


def test_vectorised_grid_equals_pointwise_values(hpr):
    mach = np.linspace(0.0, 3.0, 120)[:, None]
    re = np.geomspace(1e5, 3e7, 12)[None, :]
    grid = drag_coefficient(hpr, mach, re)
    assert grid.shape == (120, 12)
    assert grid[37, 5] == pytest.approx(drag_coefficient(hpr, float(mach[37, 0]), float(re[0, 5])))
    assert isinstance(drag_coefficient(hpr, 0.5, 1e7), float)
