"""Viscous cross-flow body lift: planform area and centroid against closed forms, the coefficient
K·A_plan/A_ref and its cross-flow Mach dependence, and the normal force and moment the flight
core applies with it."""

import math

import numpy as np
import pytest

from sim_core import load_vehicle
from sim_core.aero import coefficients
from sim_core.aero.crossflow import (
    CROSSFLOW_DRAG,
    CROSSFLOW_MACH_STEP,
    GALEJS_K,
    N_CROSSFLOW_MACH,
    body_crossflow,
    body_planform,
    crossflow_coefficient,
    crossflow_eta,
    crossflow_factor,
)
from sim_core.aero.drag import stagnation_pressure_coefficient
from sim_core.flight import layout as L
from sim_core.flight.dynamics import crossflow_ratio, rhs, rotate
from sim_core.flight.phases import PH_SIZE
from sim_core.flight.simulate import prepare
from sim_core.vehicle import vehicle_from_dict


def _cone_cylinder(k=None):
    data = {
        "name": "cone-cylinder",
        "components": [
            {"type": "nose", "shape": "conical", "length": 0.5, "diameter": 0.1, "mass": 0},
            {"type": "body", "length": 1.5, "diameter": 0.1, "mass": 0},
            {"type": "fins", "count": 4, "root_chord": 0.1, "tip_chord": 0.05, "span": 0.08,
             "sweep": 0.05, "mass": 0},
        ],
        "motor": {"file": "motors/Cesaroni_M1670.eng", "position": 2.0, "length": 0.5,
                  "diameter": 0.05, "propellant_mass": 0.001, "dry_mass": 0.001},
        "mass_override": {"mass": 5.0, "cg": 1.0, "ixx": 0.01, "iyy": 1.0},
        "rail": {"length": 1.0},
    }  # fmt: skip
    if k is not None:
        data["aerodynamics"] = {"crossflow_k": k}
    return vehicle_from_dict(data, base_dir="vehicles")


def test_planform_of_a_cone_cylinder_matches_its_closed_form():
    # Cone: area R·L_n, centroid 2L_n/3; cylinder: area d·L_c, centroid at its middle.
    area, x = body_planform(_cone_cylinder())
    a_cone, a_cyl = 0.05 * 0.5, 0.1 * 1.5
    assert area == pytest.approx(a_cone + a_cyl, rel=1e-6)
    assert x == pytest.approx((a_cone * 2 * 0.5 / 3 + a_cyl * 1.25) / (a_cone + a_cyl), rel=1e-5)


def test_coefficient_is_k_times_planform_over_reference_area():
    cross = body_crossflow(_cone_cylinder(GALEJS_K))
    assert cross.k == pytest.approx(GALEJS_K * 0.175 / (math.pi * 0.05**2), rel=1e-6)
    assert body_crossflow(_cone_cylinder(0.0)).k == 0.0
    # odd in alpha, k·sin²α in its size
    a = np.radians([-8.0, 4.0, 8.0])
    cn = cross.normal_force(a)
    assert cn[0] == pytest.approx(-cn[2])
    assert cn[2] == pytest.approx(cross.k * math.sin(a[2]) ** 2, rel=1e-12)
    assert cn[2] / cn[1] == pytest.approx((math.sin(a[2]) / math.sin(a[1])) ** 2, rel=1e-12)


def test_default_factor_is_jorgensens_eta_times_cylinder_crossflow_drag():
    # Jorgensen (NASA TR R-474) Fig. 4: η rises with fineness, 0.61 at l/d 4, 0.75 at 20,
    # towards the infinite cylinder's 1; C_dc = 1.2 in subcritical cross flow.
    assert crossflow_eta(4.0) == pytest.approx(0.608, abs=1e-3)
    assert crossflow_eta(20.0) == pytest.approx(0.753, abs=1e-3)
    assert crossflow_eta(1.0) == crossflow_eta(2.0) and crossflow_eta(80.0) == crossflow_eta(50.0)
    f = np.array([crossflow_eta(x) for x in np.linspace(2.0, 50.0, 97)])
    assert np.all(np.diff(f) > 0) and np.all(f < 1.0)
    v = _cone_cylinder()  # l/d = 20
    assert crossflow_factor(v) == pytest.approx(0.753 * CROSSFLOW_DRAG, abs=2e-3)
    assert body_crossflow(v).k == pytest.approx(
        crossflow_factor(v) * 0.175 / (math.pi * 0.05**2), rel=1e-12
    )
    assert crossflow_factor(_cone_cylinder(0.5)) == 0.5  # a file's K wins


def test_normal_force_at_incidence_adds_body_lift_ahead_of_the_linear_cp():
    c = coefficients(_cone_cylinder(), 0.5)
    cn0, cp0 = c.normal_force(0.0)
    assert cn0 == 0.0 and cp0 == c.cp_m
    alpha = math.radians(10.0)
    cn, cp = c.normal_force(alpha)
    s = math.sin(alpha)
    ratio = float(body_crossflow(_cone_cylinder()).ratio_at(0.5 * s))
    assert ratio > 1.0  # M sin α = 0.087: Jorgensen's coefficient has begun to rise
    assert cn == pytest.approx(c.cn_alpha * s + c.cn_crossflow * ratio * s * s)
    assert c.crossflow_x_m < cp < c.cp_m  # the body lift pulls the CP forward


def test_crossflow_coefficient_at_low_crossflow_mach_is_eta_times_1_2():
    # Jorgensen's low-speed prescription for any fineness: η(l/d)·C_dn with C_dn = 1.2.
    for f in (4.0, 10.0, 18.2, 40.0):
        assert crossflow_coefficient(f, 0.0) == pytest.approx(crossflow_eta(f) * 1.2, rel=1e-12)


def test_crossflow_coefficient_forgets_the_body_length_from_crossflow_mach_0_8():
    # From M_n 0.8 Jorgensen's η is 0.98–0.99 (his Fig. 6): every fineness takes Fig. 5's
    # η·C_dn (1.52 at 0.8, 1.63 at 1.1, 1.46 at 1.6), and its rise from 0.83–0.98 at M_n = 0.
    mn = np.array([0.8, 1.1, 1.6])
    for f in (4.0, 18.2, 40.0):
        assert crossflow_coefficient(f, mn) == pytest.approx([1.52, 1.63, 1.46], abs=1e-12)
    grid = np.linspace(0.0, 0.8, 81)
    for f in (4.0, 18.2, 40.0):
        assert np.all(np.diff(crossflow_coefficient(f, grid)) > 0)


def test_high_crossflow_mach_coefficient_approaches_modified_newtonian_from_above():
    # A circular cylinder's front half under modified-Newtonian pressure C_p = C_p0·cos²θ has
    # C_d = (2/3)·C_p0 (C_p0 behind the normal shock, an exact relation); the measured curve
    # (Fig. 1, η = 1) lies above it by the lee side's suction, which fades as M_n grows.
    excess = []
    for mn in (2.8, 3.6, 4.8):
        newton = 2.0 / 3.0 * float(stagnation_pressure_coefficient(mn))
        excess.append(float(crossflow_coefficient(18.2, mn)) / newton - 1.0)
    assert all(0.0 < e < 0.16 for e in excess)
    assert excess[0] > excess[1] > excess[2]


def test_ratio_table_is_the_coefficient_over_its_low_speed_value():
    v = _cone_cylinder()  # l/d = 20
    cross = body_crossflow(v)
    grid = CROSSFLOW_MACH_STEP * np.arange(N_CROSSFLOW_MACH)
    assert len(cross.ratio) == N_CROSSFLOW_MACH and cross.ratio[0] == 1.0
    expected = crossflow_coefficient(20.0, grid) / crossflow_coefficient(20.0, 0.0)
    assert np.asarray(cross.ratio) == pytest.approx(expected, rel=1e-12)
    assert cross.ratio_at(9.0) == cross.ratio[-1]  # held past the grid
    assert body_crossflow(_cone_cylinder(GALEJS_K)).ratio == (1.0,) * N_CROSSFLOW_MACH


def test_flight_core_reads_the_same_ratio_as_the_aero_module():
    prep = prepare(load_vehicle("vehicles/hpr-example.json"))
    cross = body_crossflow(load_vehicle("vehicles/hpr-example.json"))
    for mn in (0.0, 0.05, 0.37, 1.0, 1.55, 4.8, 7.0):
        assert crossflow_ratio(mn, prep.par) == pytest.approx(float(cross.ratio_at(mn)), rel=1e-12)


def test_flight_core_applies_the_crossflow_force_at_the_planform_centroid():
    vehicle = load_vehicle("vehicles/hpr-example.json")
    prep = prepare(vehicle)
    par = prep.par
    y = prep.y0.copy()
    y[L.Z] = 1000.0
    # Velocity 150 m/s at 12° incidence in the body x–z plane, no rotation.
    q = y[L.Q0 : L.Q3 + 1]
    ux, uz = np.empty(3), np.empty(3)
    rotate(q, 1.0, 0.0, 0.0, ux)
    rotate(q, 0.0, 0.0, 1.0, uz)
    alpha = math.radians(12.0)
    y[L.VX : L.VZ + 1] = 150.0 * (math.cos(alpha) * ux + math.sin(alpha) * uz)
    y[L.WX : L.WZ + 1] = 0.0
    t = 60.0  # coasting: no thrust, burnt-out mass
    out = {}
    for k in (0.0, par[L.P_CF]):
        model = prep.model._replace(par=par.copy())
        model.par[L.P_CF] = k
        dydt, aux, work = np.zeros(y.size), np.zeros(L.N_AUX), np.zeros(L.WORK_SIZE)
        rhs(t, y, L.COAST, np.zeros(PH_SIZE), model, dydt, aux, work)
        out[k] = (dydt.copy(), aux.copy())
    (d0, a0), (d1, _) = out[0.0], out[par[L.P_CF]]
    qdyn = a0[L.X_Q]
    mass, cg = a0[L.X_MASS], a0[L.X_CG]
    ratio = float(body_crossflow(vehicle).ratio_at(a0[L.X_MACH] * math.sin(alpha)))
    f_cf = qdyn * par[L.P_AREF] * par[L.P_CF] * ratio * math.sin(alpha) ** 2
    # extra acceleration along −body z (the normal force opposes the lateral velocity)
    extra = (d1[L.VX : L.VZ + 1] - d0[L.VX : L.VZ + 1]) @ uz
    assert extra == pytest.approx(-f_cf / mass, rel=1e-9)
    # extra pitching acceleration: that force at the planform centroid, about the CG
    iyy = prep.mtab[-1, L.M_IYY]  # burnt out: the table's last row
    assert prep.mtab[-1, L.M_T] < t
    dw = d1[L.WY] - d0[L.WY]
    assert dw * iyy == pytest.approx((cg - par[L.P_XCF]) * f_cf, rel=1e-9)
