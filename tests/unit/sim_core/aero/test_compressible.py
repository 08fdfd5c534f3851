"""Tests of sim_core.aero.compressible against published values and independent computations.

Every reference below is computed here from a different formulation than the module's (shock
kinematics instead of the θ–β–M formula, a cone solution shot outward from the surface with a
fixed-step RK4 instead of adaptive integration inward from the shock, ...), or quoted from
NACA Report 1135 tables / docs/references.md §1.3.
"""

from __future__ import annotations

import math

import pytest
from scipy.optimize import brentq, minimize_scalar

from sim_core.aero.compressible import (
    busemann,
    busemann_cp,
    expansion,
    inverse_prandtl_meyer,
    isentropic_p0_p,
    mach_angle_deg,
    max_deflection_deg,
    oblique_shock,
    prandtl_meyer,
    taylor_maccoll,
)

G = 1.4

# ----------------------------------------------------------------------------- references


def _density_ratio(mn: float, g: float = G) -> float:
    """ρ1/ρ2 across a normal shock at normal Mach number mn."""
    return ((g - 1.0) * mn * mn + 2.0) / ((g + 1.0) * mn * mn)


def _deflection_from_kinematics(mach: float, beta: float, g: float = G) -> float:
    """Deflection (rad) from tangential-velocity continuity: tan(β−θ) = (ρ1/ρ2)·tan β."""
    return beta - math.atan(_density_ratio(mach * math.sin(beta), g) * math.tan(beta))


def _exact_shock_cp(mach: float, theta: float, g: float = G) -> float:
    """Weak-shock surface Cp for a compression θ (rad), independent of the module."""
    mu = math.asin(1.0 / mach)
    beta_hi = minimize_scalar(
        lambda b: -_deflection_from_kinematics(mach, b, g),
        bounds=(mu, 0.5 * math.pi),
        method="bounded",
        options={"xatol": 1e-12},
    ).x
    beta = brentq(
        lambda b: _deflection_from_kinematics(mach, b, g) - theta, mu, beta_hi, xtol=1e-16
    )
    mn2 = (mach * math.sin(beta)) ** 2
    p_ratio = (2.0 * g * mn2 - (g - 1.0)) / (g + 1.0)
    return 2.0 * (p_ratio - 1.0) / (g * mach * mach)


def _nu_air(mach: float) -> float:
    """ν(M) for γ = 1.4 in radians: √6·atan(√((M²−1)/6)) − atan(√(M²−1))
    (docs/references.md §1.3)."""
    b = math.sqrt(mach * mach - 1.0)
    return math.sqrt(6.0) * math.atan(b / math.sqrt(6.0)) - math.atan(b)


def _exact_pm_cp(mach: float, theta: float) -> float:
    """Isentropic Prandtl–Meyer Cp for a turn θ (rad; θ > 0 compression, θ < 0 expansion)."""
    nu2 = _nu_air(mach) - theta
    mach2 = brentq(lambda m: _nu_air(m) - nu2, 1.0, 100.0, xtol=1e-15, rtol=1e-15)
    p_ratio = ((1.0 + 0.2 * mach * mach) / (1.0 + 0.2 * mach2 * mach2)) ** 3.5
    return 2.0 * (p_ratio - 1.0) / (G * mach * mach)


# Independent conical-flow solution: velocities over V_max, equations derived directly from
# continuity + irrotationality (ρ'/ρ = −V·V'/a²), shot OUTWARD from the cone surface with a
# fixed-step RK4; the shock is where the Prandtl relation Vn1·Vn2 = a*² − (γ−1)/(γ+1)·Vt² holds.


def _cone_rhs(th: float, vr: float, vt: float, g: float) -> tuple[float, float]:
    a2 = 0.5 * (g - 1.0) * (1.0 - vr * vr - vt * vt)
    dvt = (vt * vt * vr / a2 - 2.0 * vr - vt / math.tan(th)) / (1.0 - vt * vt / a2)
    return vt, dvt


def _rk4(th: float, vr: float, vt: float, h: float, g: float) -> tuple[float, float]:
    k1 = _cone_rhs(th, vr, vt, g)
    k2 = _cone_rhs(th + h / 2, vr + h / 2 * k1[0], vt + h / 2 * k1[1], g)
    k3 = _cone_rhs(th + h / 2, vr + h / 2 * k2[0], vt + h / 2 * k2[1], g)
    k4 = _cone_rhs(th + h, vr + h * k3[0], vt + h * k3[1], g)
    return (
        vr + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
        vt + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
    )


def _prandtl_residual(th: float, vr: float, vt: float, g: float) -> float:
    # With V1 = Vr/cos θ: Vn1·Vn2 = (Vr tan θ)(−Vθ) against (γ−1)/(γ+1)·(1 − Vr²).
    return -vt * vr * math.tan(th) - (g - 1.0) / (g + 1.0) * (1.0 - vr * vr)


def _shoot_outward(vs: float, delta: float, g: float, h: float) -> tuple[float, float]:
    """From the cone (V_θ = 0, V_r = vs) to the shock ray; returns (shock angle, V1/V_max)."""
    th, vr, vt = delta, vs, 0.0
    while True:
        nvr, nvt = _rk4(th, vr, vt, h, g)
        if _prandtl_residual(th + h, nvr, nvt, g) >= 0.0:
            break
        th, vr, vt = th + h, nvr, nvt
        assert th < 0.5 * math.pi
    s = brentq(lambda s: _prandtl_residual(th + s, *_rk4(th, vr, vt, s, g), g), 0.0, h, xtol=1e-16)
    vr, _ = _rk4(th, vr, vt, s, g)
    return th + s, vr / math.cos(th + s)


def _mach_from_vmax_speed(v: float, g: float) -> float:
    return math.sqrt(2.0 / (g - 1.0) * v * v / (1.0 - v * v))


def _reference_cone(mach: float, half_angle_deg: float, g: float = G, h: float = 2e-4):
    delta = math.radians(half_angle_deg)
    v1 = math.sqrt(0.5 * (g - 1.0) * mach**2 / (1.0 + 0.5 * (g - 1.0) * mach**2))

    def mach_miss(vs: float) -> float:
        return _mach_from_vmax_speed(_shoot_outward(vs, delta, g, h)[1], g) - mach

    hi = v1 * (1.0 - 1e-6)  # the surface is slower than the free stream
    lo = hi - 0.02
    while mach_miss(lo) > 0.0:  # walk down to the first (weak-branch) crossing
        hi, lo = lo, lo - 0.02
    vs = brentq(mach_miss, lo, hi, xtol=1e-15)
    beta, v1_found = _shoot_outward(vs, delta, g, h)
    mn = mach * math.sin(beta)
    gm, gp = g - 1.0, g + 1.0
    p0_ratio = (0.5 * gp * mn * mn / (1.0 + 0.5 * gm * mn * mn)) ** (g / gm) * (
        2.0 * g * mn * mn / gp - gm / gp
    ) ** (-1.0 / gm)
    p_ratio = ((1.0 - vs * vs) / (1.0 - v1_found**2)) ** (g / gm) * p0_ratio
    cp = 2.0 * (p_ratio - 1.0) / (g * mach * mach)
    return math.degrees(beta), _mach_from_vmax_speed(vs, g), cp


# ---------------------------------------------------------------------------- oblique shock


@pytest.mark.parametrize(
    ("mach", "theta", "beta", "p21", "m2"),
    [(2.0, 10.0, 39.31, 1.7066, 1.6405), (3.0, 20.0, 37.76, 3.771, 1.994)],
)
def test_oblique_shock_matches_naca_1135_values(mach, theta, beta, p21, m2):
    s = oblique_shock(mach, theta)
    assert s.shock_angle_deg == pytest.approx(beta, abs=0.006)
    assert s.p2_p1 == pytest.approx(p21, rel=2e-4)
    assert s.mach2 == pytest.approx(m2, abs=6e-4)


@pytest.mark.parametrize(("mach", "theta"), [(1.5, 5.0), (2.0, 10.0), (3.0, 20.0), (8.0, 35.0)])
def test_oblique_shock_satisfies_shock_kinematics_and_normal_shock_relations(mach, theta):
    s = oblique_shock(mach, theta)
    beta = math.radians(s.shock_angle_deg)
    assert math.degrees(_deflection_from_kinematics(mach, beta)) == pytest.approx(theta, abs=1e-11)
    mn2 = (mach * math.sin(beta)) ** 2
    t21 = (2 * G * mn2 - (G - 1)) * ((G - 1) * mn2 + 2) / ((G + 1) ** 2 * mn2)
    assert s.p2_p1 == pytest.approx((2 * G * mn2 - (G - 1)) / (G + 1), rel=1e-13)
    assert s.rho2_rho1 == pytest.approx(1.0 / _density_ratio(math.sqrt(mn2)), rel=1e-13)
    assert s.t2_t1 == pytest.approx(t21, rel=1e-13)
    # Speed from tangential continuity, sound speed from T2/T1.
    v2_v1 = math.cos(beta) / math.cos(beta - math.radians(theta))
    assert s.mach2 == pytest.approx(mach * v2_v1 / math.sqrt(t21), rel=1e-12)
    # Total pressure from the entropy jump: p02/p01 = exp(−Δs/R).
    ds_r = (math.log(t21) * G / (G - 1)) - math.log(s.p2_p1)
    assert s.p02_p01 == pytest.approx(math.exp(-ds_r), rel=1e-12)


def test_vanishing_deflection_gives_mach_wave_with_no_pressure_rise():
    s = oblique_shock(2.5, 1e-7)
    assert s.shock_angle_deg == pytest.approx(mach_angle_deg(2.5), abs=1e-5)
    assert s.p2_p1 == pytest.approx(1.0, abs=1e-7)
    mu = math.degrees(math.asin(1.0 / 2.5))
    assert oblique_shock(2.5, 0.0).shock_angle_deg == pytest.approx(mu, abs=1e-12)


@pytest.mark.parametrize("mach", [1.2, 2.0, 3.0, 10.0])
def test_max_deflection_is_the_peak_of_the_shock_polar(mach):
    mu = math.asin(1.0 / mach)
    peak = minimize_scalar(
        lambda b: -_deflection_from_kinematics(mach, b),
        bounds=(mu, 0.5 * math.pi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert max_deflection_deg(mach) == pytest.approx(math.degrees(-peak.fun), abs=1e-9)


def test_max_deflection_at_mach_2_matches_chart_value():
    assert max_deflection_deg(2.0) == pytest.approx(22.97, abs=0.01)


def test_detached_oblique_shock_raises_with_limits_in_message():
    assert oblique_shock(2.0, max_deflection_deg(2.0)).mach2 < 1.0  # attached at the limit
    with pytest.raises(ValueError, match=r"shock detaches: deflection 25° exceeds maximum 22\.97"):
        oblique_shock(2.0, 25.0)


@pytest.mark.parametrize("call", [lambda: oblique_shock(1.0, 5.0), lambda: oblique_shock(0.8, 1)])
def test_subsonic_oblique_shock_is_rejected(call):
    with pytest.raises(ValueError, match="supersonic"):
        call()


def test_negative_deflection_is_rejected_for_a_shock():
    with pytest.raises(ValueError, match="compressive"):
        oblique_shock(2.0, -3.0)


# ---------------------------------------------------------------------------- Prandtl–Meyer


@pytest.mark.parametrize(("mach", "nu"), [(1.0, 0.0), (2.0, 26.3798), (3.0, 49.7573)])
def test_prandtl_meyer_matches_published_values(mach, nu):
    assert prandtl_meyer(mach) == pytest.approx(nu, abs=5e-5)


@pytest.mark.parametrize("mach", [1.0001, 1.3, 2.0, 4.7, 12.0, 60.0])
def test_inverse_prandtl_meyer_round_trips(mach):
    assert inverse_prandtl_meyer(prandtl_meyer(mach)) == pytest.approx(mach, rel=1e-10)


def test_prandtl_meyer_tends_to_its_limit_for_other_gamma():
    # γ = 5/3: ν_max = 90°·(√4 − 1) = 90°.
    assert prandtl_meyer(1e7, 5.0 / 3.0) == pytest.approx(90.0, abs=1e-4)
    with pytest.raises(ValueError):
        inverse_prandtl_meyer(90.0, 5.0 / 3.0)


def test_expansion_turns_by_the_prandtl_meyer_difference_isentropically():
    e = expansion(2.0, 10.0)
    assert math.degrees(_nu_air(e.mach2) - _nu_air(2.0)) == pytest.approx(10.0, abs=1e-10)
    assert e.p2_p1 == pytest.approx(isentropic_p0_p(2.0) / isentropic_p0_p(e.mach2), rel=1e-14)
    assert e.p2_p1 == pytest.approx(e.t2_t1 ** (G / (G - 1)), rel=1e-12)
    assert e.mach2 > 2.0 and e.p2_p1 < 1.0


def test_isentropic_pressure_ratio_matches_table_value():
    assert isentropic_p0_p(2.0) == pytest.approx(1.0 / 0.12780, rel=1e-4)  # NACA 1135 table


# ---------------------------------------------------------------------------- Taylor–Maccoll


@pytest.mark.parametrize("mach", [2.0, 3.0, 5.0])
@pytest.mark.parametrize("half_angle", [10.0, 15.0, 20.0])
def test_taylor_maccoll_matches_independent_outward_rk4_solution(mach, half_angle):
    beta, m_surf, cp = _reference_cone(mach, half_angle)
    cone = taylor_maccoll(mach, half_angle)
    assert cone.shock_angle_deg == pytest.approx(beta, abs=1e-8)
    assert cone.surface_mach == pytest.approx(m_surf, abs=1e-10)
    assert cone.surface_cp == pytest.approx(cp, abs=1e-10)
    assert cone.surface_cp == pytest.approx(
        2.0 * (cone.surface_p_pinf - 1.0) / (G * mach * mach), rel=1e-14
    )


def test_cone_beyond_wedge_detachment_limit_still_attaches():
    # At Mach 2 a wedge detaches above 22.97°, a cone only above ~40.7°.
    beta, m_surf, cp = _reference_cone(2.0, 40.0)
    cone = taylor_maccoll(2.0, 40.0)
    assert cone.shock_angle_deg == pytest.approx(beta, abs=1e-7)
    assert cone.surface_mach == pytest.approx(m_surf, abs=1e-8)
    assert cone.surface_mach < 1.0
    assert cone.surface_cp == pytest.approx(cp, abs=1e-8)


def test_cone_shock_is_weaker_than_wedge_shock():
    assert taylor_maccoll(3.0, 15.0).shock_angle_deg < oblique_shock(3.0, 15.0).shock_angle_deg


@pytest.mark.parametrize("mach", [1.5, 2.0])
def test_slender_cone_pressure_approaches_slender_body_theory(mach):
    b = math.sqrt(mach * mach - 1.0)
    errors = []
    for deg in (1.0, 2.0, 3.0):
        d = math.radians(deg)
        slender = d * d * (2.0 * math.log(2.0 / (b * d)) - 1.0)
        errors.append(abs(taylor_maccoll(mach, deg).surface_cp / slender - 1.0))
    assert errors[1] < 0.04 and errors[2] < 0.04
    assert errors[0] < errors[1] < errors[2]  # the theory's error vanishes with the angle


def test_detached_cone_shock_raises():
    with pytest.raises(
        ValueError, match=r"cone shock detaches: half-angle 45° exceeds maximum 40\.6"
    ):
        taylor_maccoll(2.0, 45.0)
    with pytest.raises(ValueError, match="cone shock detaches"):
        taylor_maccoll(1.2, 30.0)


def test_cone_too_slender_to_resolve_is_refused_not_misreported():
    with pytest.raises(ValueError, match="too slender"):
        taylor_maccoll(2.0, 0.01)


@pytest.mark.parametrize("call", [lambda: taylor_maccoll(0.9, 10.0), lambda: busemann(1.0)])
def test_subsonic_cone_and_busemann_are_rejected(call):
    with pytest.raises(ValueError, match="supersonic"):
        call()


# ------------------------------------------------------------------------------- Busemann


def test_busemann_first_and_second_order_coefficients_at_mach_2():
    co = busemann(2.0)
    assert co.c1 == pytest.approx(2.0 / math.sqrt(3.0), rel=1e-15)
    assert co.c2 == pytest.approx(22.0 / 15.0, rel=1e-14)  # (2.4·16 − 12)/(2·9), 2β⁴ denominator


def _series_errors(mach: float, theta: float) -> tuple[float, float]:
    """Series − exact Cp for a compression (oblique shock) and an expansion (Prandtl–Meyer)."""
    comp = busemann_cp(mach, theta) - _exact_shock_cp(mach, theta)
    expa = busemann_cp(mach, -theta) - _exact_pm_cp(mach, -theta)
    return comp, expa


@pytest.mark.parametrize("mach", [1.5, 2.0, 3.0])
def test_busemann_error_shrinks_like_fourth_power_of_deflection(mach):
    big = _series_errors(mach, math.radians(4.0))
    small = _series_errors(mach, math.radians(2.0))
    for e_big, e_small in zip(big, small, strict=True):
        assert 10.0 < e_big / e_small < 22.0


@pytest.mark.parametrize("mach", [1.5, 2.0, 3.0])
@pytest.mark.parametrize("deg", [1.0, 3.0, 5.0])
def test_busemann_series_agrees_with_exact_pressures(mach, deg):
    theta = math.radians(deg)
    comp, expa = _series_errors(mach, theta)
    assert abs(comp) < 0.005 * _exact_shock_cp(mach, theta)
    assert abs(expa) < 0.005 * abs(_exact_pm_cp(mach, -theta))


@pytest.mark.parametrize("mach", [1.5, 2.0, 3.0])
def test_busemann_c3_equals_extrapolated_third_derivative_of_exact_pressures(mach):
    co = busemann(mach)

    def third_order_part(exact_cp, theta):
        return (exact_cp - co.c1 * theta - co.c2 * theta**2) / theta**3

    h = math.radians(1.0)
    # (exact − 2nd-order series)/θ³ = C3 + O(θ); Richardson removes the O(θ) term.
    exp_h = third_order_part(_exact_pm_cp(mach, -h), -h)
    exp_h2 = third_order_part(_exact_pm_cp(mach, -h / 2), -h / 2)
    assert 2.0 * exp_h2 - exp_h == pytest.approx(co.c3, rel=2e-3, abs=2e-4)
    sh_h = third_order_part(_exact_shock_cp(mach, h), h)
    sh_h2 = third_order_part(_exact_shock_cp(mach, h / 2), h / 2)
    assert 2.0 * sh_h2 - sh_h == pytest.approx(co.c3_shock, rel=2e-3, abs=2e-4)


def test_isentropic_series_misses_the_shock_entropy_at_third_order():
    mach = 3.0
    errs = []
    for deg in (4.0, 2.0):
        theta = math.radians(deg)
        errs.append(busemann_cp(mach, theta, shock_correction=False) - _exact_shock_cp(mach, theta))
    assert 6.0 < errs[0] / errs[1] < 10.0  # θ³, not θ⁴


@pytest.mark.parametrize("mach", [1.5, 2.0, 3.0])
def test_flat_plate_load_cancels_second_order_term(mach):
    co = busemann(mach)
    a = math.radians(4.0)
    plain = busemann_cp(mach, a, shock_correction=False) - busemann_cp(
        mach, -a, shock_correction=False
    )
    assert plain == pytest.approx(2 * co.c1 * a + 2 * co.c3 * a**3, rel=1e-14)
    corrected = busemann_cp(mach, a) - busemann_cp(mach, -a)
    assert corrected == pytest.approx(2 * co.c1 * a + (co.c3 + co.c3_shock) * a**3, rel=1e-14)
    # Linear theory: 4/β per radian.
    assert corrected / a == pytest.approx(4.0 / math.sqrt(mach * mach - 1.0), rel=0.05)

    def load_error(alpha: float, shock_correction: bool = True) -> float:
        exact = _exact_shock_cp(mach, alpha) - _exact_pm_cp(mach, -alpha)
        series = busemann_cp(mach, alpha, shock_correction=shock_correction) - busemann_cp(
            mach, -alpha, shock_correction=shock_correction
        )
        return series - exact

    # The sides' θ⁴ errors partly cancel in the load, so the order is at least four (ratio ≥ 16
    # up to higher-order terms) and the shock-corrected load beats the isentropic one.
    assert load_error(a) / load_error(a / 2) > 12.0
    assert abs(load_error(a / 2)) < abs(load_error(a / 2, shock_correction=False))
