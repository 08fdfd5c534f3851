"""Linear supersonic theory of a body at incidence (sim_core.aero.supersonic.linear): the doublet
potential against the wave equation, the march against Tsien's closed-form cone, the slender-body
limit and the boattail's Mach lag."""

import math

import numpy as np
import pytest

from sim_core.aero.supersonic.linear import crossflow_loading, segment_potential


def _cn_alpha(x, r, lam, a_ref):
    return 2 * math.pi * np.trapezoid(lam * r, x) / a_ref


@pytest.mark.parametrize("beta", [0.6, 1.5, 3.0])
@pytest.mark.parametrize("x,r", [(2.0, 0.3), (1.4, 0.2), (3.0, 0.05)])
def test_segment_doublet_solves_the_linearised_potential_equation(beta, x, r):
    # φ = cos θ·G(x, r): β²φ_xx = φ_rr + φ_r/r + φ_θθ/r², i.e. β²G_xx = G_rr + G_r/r − G/r²,
    # by central differences at points well inside the segment's Mach cone.
    xi_a, xi_b = 0.0, 0.5
    assert x - beta * r > xi_b + 0.05  # every point lies behind the whole segment's Mach cone
    h = 1e-3 * r

    def g(xx, rr):
        return float(segment_potential(xx, rr, xi_a, xi_b, beta))

    g0 = g(x, r)
    gxx = (g(x + h, r) - 2 * g0 + g(x - h, r)) / h**2
    grr = (g(x, r + h) - 2 * g0 + g(x, r - h)) / h**2
    gr = (g(x, r + h) - g(x, r - h)) / (2 * h)
    lhs, rhs = beta**2 * gxx, grr + gr / r - g0 / r**2
    scale = abs(grr) + abs(gr / r) + abs(g0 / r**2)
    assert abs(lhs - rhs) < 1e-5 * scale


def _tsien_cone(mach, half_angle_deg):
    """Closed-form linear-theory cone (Tsien 1938): f′ constant from the tip, tangency on
    r = x tan δ gives CNα = 2/(1 + β²τ²·arcosh(1/(βτ))/√(1 − β²τ²)), τ = tan δ."""
    bt = math.sqrt(mach * mach - 1) * math.tan(math.radians(half_angle_deg))
    return 2.0 / (1.0 + bt * bt * math.acosh(1.0 / bt) / math.sqrt(1.0 - bt * bt))


@pytest.mark.parametrize("half_angle", [5.0, 10.0, 15.0])
@pytest.mark.parametrize("mach", [1.5, 2.0, 3.0])
def test_march_from_a_pointed_tip_reproduces_tsiens_cone(mach, half_angle):
    x = np.linspace(0.0, 1.0, 41)
    r = x * math.tan(math.radians(half_angle))
    lam = crossflow_loading(x, r, [mach], 0.0)[0]
    cn = _cn_alpha(x, r, lam, math.pi * r[-1] ** 2)
    assert cn == pytest.approx(_tsien_cone(mach, half_angle), rel=1e-3)
    assert cn < 2.0  # below slender-body theory, more so as βτ grows


def _boattail(mach, n=24, length=1.757, r0=1.125, rb=0.654):
    x = np.linspace(0.0, length, n + 1)
    r = r0 + (rb - r0) * x / length
    lam = crossflow_loading(x, r, np.atleast_1d(mach), r0)
    return np.array([_cn_alpha(x, r, row, math.pi * r0**2) for row in lam])


def test_boattail_tends_to_slender_body_theory_as_mach_falls_to_one():
    # Slender-body theory: CNα = 2(A_base − A_0)/A_0 (−1.324 for the Arcas Robin's boattail).
    slender = 2 * ((0.654 / 1.125) ** 2 - 1)
    cn = _boattail([1.0001, 1.001, 1.01])
    assert cn[0] == pytest.approx(slender, rel=0.01)
    assert np.all(np.diff(cn) > 0)  # and moves away from it monotonically


def test_boattail_lift_falls_with_mach_and_is_converged_in_stations():
    machs = np.array([1.2, 1.5, 2.0, 3.0, 4.0, 6.0])
    cn = _boattail(machs)
    slender = 2 * ((0.654 / 1.125) ** 2 - 1)
    assert np.all((slender < cn) & (cn < 0.0))
    assert np.all(np.diff(cn) > 0)  # the Mach lag grows with β·r/L
    fine = _boattail(machs, n=96)
    assert np.allclose(cn, fine, rtol=2e-3)


def test_flow_outside_its_own_mach_cone_is_refused():
    x = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="Mach cone"):
        crossflow_loading(x, 0.3 * x, [5.0], 0.0)  # β·tan δ = 4.9·0.3 > 1
