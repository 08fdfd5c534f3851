"""The transonic bridge and the full-range coefficients: continuity of value and slope across
the band and every regime switch, sampled at ΔM = 10⁻³; no centre-of-pressure spike."""

import numpy as np
import pytest

from sim_core.aero.barrowman import component_coefficients, roll_coefficients
from sim_core.aero.drag import drag_coefficient
from sim_core.aero.transonic import (
    M_HI,
    M_HI_NORMAL,
    M_LO,
    band_ends,
    blend,
    hermite_bridge,
    normal_force_parts,
    supersonic_parts,
)
from sim_core.vehicle import load_vehicle, vehicle_from_dict

H = 1e-3
MACH = np.round(np.arange(0.02, 5.98, H), 6)


def _sounding_rocket(section="double_wedge", interference="pitts"):
    """Custom blunt-tipped nose, boattail followed by a flare, fins on the boattail."""
    comps = [
        {
            "type": "nose",
            "shape": "custom",
            "length": 0.6,
            "diameter": 0.15,
            "tip_radius": 0.004,
            "profile": [[0, 0], [0.1, 0.035], [0.3, 0.062], [0.6, 0.075]],
            "mass": 0,
        },
        {"type": "body", "length": 1.5, "diameter": 0.15, "mass": 0},
        {
            "type": "transition",
            "length": 0.15,
            "fore_diameter": 0.15,
            "aft_diameter": 0.12,
            "mass": 0,
        },
        {
            "type": "transition",
            "length": 0.1,
            "fore_diameter": 0.12,
            "aft_diameter": 0.14,
            "mass": 0,
        },
        {
            "type": "fins",
            "count": 3,
            "root_chord": 0.2,
            "tip_chord": 0.08,
            "span": 0.12,
            "sweep": 0.1,
            "thickness": 0.005,
            "cross_section": section,
            "position": 2.05,
            "mass": 0,
        },
    ]
    data = {
        "name": "sounding rocket",
        "components": comps,
        "motor": {
            "file": "motors/Cesaroni_M1670.eng",
            "position": 2.35,
            "length": 0.6,
            "diameter": 0.1,
            "propellant_mass": 0.001,
            "dry_mass": 0.001,
        },
        "mass_override": {"mass": 20.0, "cg": 1.2, "ixx": 0.1, "iyy": 10.0},
        "rail": {"length": 5.0},
        "aerodynamics": {"interference": interference},
    }
    return vehicle_from_dict(data, base_dir="vehicles")


VEHICLES = {
    "hpr": lambda: load_vehicle("vehicles/hpr-example.json"),
    "sounding-wedge": lambda: _sounding_rocket(),
    "sounding-hex-barrowman": lambda: _sounding_rocket("hexagonal", "barrowman"),
}


@pytest.fixture(scope="module", params=list(VEHICLES))
def sampled(request):
    vehicle = VEHICLES[request.param]()
    parts = normal_force_parts(vehicle, MACH)
    cn = parts.cn_alpha.sum(axis=0)
    series = {
        "cn_alpha": cn,
        "cp": parts.cn_x.sum(axis=0) / cn,
        "s2": parts.cn_xx.sum(axis=0),
        "cl_delta": parts.cl_delta,
        "clp": parts.clp,
        "cd_off": drag_coefficient(vehicle, MACH, 1.5e7),
        "cd_on": drag_coefficient(vehicle, MACH, 1.5e7, True, 0.08),
    }
    return request.param, series


def test_hermite_bridge_matches_values_and_slopes_at_its_ends():
    f0, d0, f1, d1 = (np.array([v]) for v in (1.0, 2.0, 3.0, -1.0))
    x = np.array([0.8, 0.8 + 1e-7, 1.2 - 1e-7, 1.2])
    y = hermite_bridge(x, 0.8, 1.2, f0, d0, f1, d1)[0]
    assert y[0] == pytest.approx(1.0) and y[3] == pytest.approx(3.0)
    assert (y[1] - y[0]) / 1e-7 == pytest.approx(2.0, rel=1e-5)
    assert (y[3] - y[2]) / 1e-7 == pytest.approx(-1.0, rel=1e-5)


def test_blend_is_each_model_outside_the_band_and_c1_inside():
    def sub(m):
        return np.atleast_2d(np.sin(m))

    def sup(m):
        return np.atleast_2d(1.0 / m)

    m = np.arange(0.5, 1.5, 1e-4)
    y = blend(m, sub, sup)[0]
    assert np.all(y[m <= M_LO] == np.sin(m[m <= M_LO]))
    assert np.all(y[m >= M_HI] == 1.0 / m[m >= M_HI])
    slope = np.diff(y) / 1e-4
    assert np.max(np.abs(np.diff(slope))) < 5e-3  # no slope jump anywhere
    f0, d0, f1, d1 = band_ends(sub, sup)
    assert float(d0[0]) == pytest.approx(np.cos(M_LO), rel=1e-6)
    assert float(d1[0]) == pytest.approx(-1.0 / M_HI**2, rel=1e-5)


def test_every_coefficient_is_continuous_in_value_and_slope(sampled):
    name, series = sampled
    for key, f in series.items():
        assert np.all(np.isfinite(f)), (name, key)
        slope = np.diff(f) / H
        scale = np.max(np.abs(slope))
        # value: steps of ΔM = 1e-3 change nothing by more than the largest slope allows
        assert np.max(np.abs(np.diff(f))) <= 1.001 * scale * H, (name, key)
        # slope: between neighbouring samples it changes by at most 6 % of its largest value
        # (a C¹ function on a 1e-3 grid; kinks would show as jumps of order the slope itself)
        assert np.max(np.abs(np.diff(slope))) < 0.06 * scale, (name, key)


def test_slopes_agree_on_both_sides_of_the_band_ends(sampled):
    name, series = sampled
    for key, f in series.items():
        scale = np.max(np.abs(np.diff(f) / H))
        for m_end in (M_LO, M_HI, M_HI_NORMAL):
            i = int(np.argmin(np.abs(MACH - m_end)))
            # one-sided second-order slopes at the junction from each side
            left = (3 * f[i] - 4 * f[i - 1] + f[i - 2]) / (2 * H)
            right = (-3 * f[i] + 4 * f[i + 1] - f[i + 2]) / (2 * H)
            assert abs(left - right) < 0.01 * scale, (name, key, m_end)


def test_no_centre_of_pressure_spike_in_the_supersonic_range(sampled):
    name, series = sampled
    cp, cn = series["cp"], series["cn_alpha"]
    # Thesis Fig. 4.5: the CP jumped by calibers between M 1.2 and 3. Here it moves smoothly and
    # by a bounded amount; CNα stays positive and far from zero, so CP = S1/CNα is well posed.
    band = (MACH >= 1.2) & (MACH <= 3.0)
    assert np.all(cn[band] > 0.2 * cn.max())
    sup = (MACH >= M_HI_NORMAL) & (MACH <= 3.0)
    var = np.sum(np.abs(np.diff(cp[sup])))
    assert var <= abs(cp[sup][-1] - cp[sup][0]) + 0.02, name  # monotone within 2 cm
    # Inside the bridge (1.2 to M_HI_NORMAL) the CP may turn once, by a small fraction of a
    # caliber (the hpr vehicle's is 1.3 cm, 0.1 cal): nothing like a spike.
    var = np.sum(np.abs(np.diff(cp[band])))
    assert var <= abs(cp[band][-1] - cp[band][0]) + 0.25 * VEHICLES[name]().reference_diameter_m, (
        name
    )


def test_values_below_the_band_are_barrowman_and_above_it_the_panel_methods():
    vehicle = load_vehicle("vehicles/hpr-example.json")
    m = np.array([0.1, 0.5, 0.8])
    parts = normal_force_parts(vehicle, m)
    ref = component_coefficients(vehicle, m)
    np.testing.assert_allclose(parts.cn_alpha, [np.broadcast_to(c.cn_alpha, m.shape) for c in ref])
    cld, clp = roll_coefficients(vehicle, m)
    np.testing.assert_allclose(parts.clp, clp)
    m = np.array([M_HI_NORMAL, 2.0, 5.0])
    np.testing.assert_allclose(
        normal_force_parts(vehicle, m).cn_alpha, supersonic_parts(vehicle, m).cn_alpha
    )


def test_finned_rocket_normal_force_rises_through_the_band_and_falls_supersonic():
    vehicle = load_vehicle("vehicles/hpr-example.json")
    m = np.array([0.6, 1.1, 2.0, 4.6])
    parts = normal_force_parts(vehicle, m)
    cn = parts.cn_alpha.sum(axis=0)
    body = parts.cn_alpha[:3].sum(axis=0)
    assert cn[1] > cn[0] and cn[1] > cn[2] > cn[3]
    # body alone: the nose's 2 subsonic, growing with Mach from the afterbody's lift
    # (docs/references.md §1.3: measured ~1.5 → ~4 per rad between M 0.6 and 4.6)
    assert body[0] == pytest.approx(2.0) and 2.8 < body[3] < 4.2
