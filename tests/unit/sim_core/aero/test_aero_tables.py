"""Flight tables over Mach 0–6 from the full-range model, imports coefficient by coefficient,
item-9 geometry (custom blunt nose, boattail + flare, fins on a boattail). The build's cost is
printed by bench/setup_costs.py."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sim_core.aero import coefficients
from sim_core.aero.rasaero import write_rasaero_csv
from sim_core.aero.tables import ALT_MAX_M, ALT_STEP_M, _build_tables, build_tables, mach_grid
from sim_core.vehicle import VehicleError, load_vehicle, vehicle_from_dict

HPR = "vehicles/hpr-example.json"


@pytest.fixture(scope="module")
def hpr():
    return load_vehicle(HPR)


def test_tables_cover_mach_0_to_6_in_the_flight_layout(hpr):
    t = build_tables(hpr)
    n = mach_grid().size
    assert mach_grid()[-1] == 6.0 and t.mach_step == 0.05 and n == 121
    assert t.aero.shape == (n, 6)
    assert t.cd.shape == (2, int(ALT_MAX_M / ALT_STEP_M) + 1, n)
    assert np.all(np.isfinite(t.aero)) and np.all(np.isfinite(t.cd)) and np.all(t.cd > 0)
    cna, xcp, s1, s2 = t.aero[:, 0], t.aero[:, 1], t.aero[:, 2], t.aero[:, 3]
    np.testing.assert_allclose(s1, cna * xcp)
    assert np.all(s2 * cna >= s1 * s1 * (1 - 1e-12))  # Σcx²·Σc ≥ (Σcx)²: a variance ≥ 0
    assert np.all(t.aero[:, 5] > 0)  # positive damping in the flight core's convention


@pytest.mark.parametrize("mach", [0.3, 0.95, 1.1, 2.0, 4.5])
def test_tables_agree_with_the_public_coefficients(hpr, mach):
    t = build_tables(hpr)
    i = int(round(mach / 0.05)) if abs(mach / 0.05 - round(mach / 0.05)) < 1e-9 else None
    c = coefficients(hpr, mach)
    if i is None:  # between nodes: linear interpolation, as the flight core does
        f = mach / 0.05
        i0 = int(f)
        row = t.aero[i0] + (f - i0) * (t.aero[i0 + 1] - t.aero[i0])
        tol = 2e-2
    else:
        row, tol = t.aero[i], 1e-9
    assert row[0] == pytest.approx(c.cn_alpha, rel=tol)
    assert row[1] == pytest.approx(c.cp_m, rel=tol)
    assert row[3] == pytest.approx(c.moment_sums[2], rel=tol)
    assert row[4] == pytest.approx(c.cl_delta, rel=tol) and row[5] == pytest.approx(-c.clp, rel=tol)


def test_coefficients_work_across_the_whole_range(hpr):
    for mach in (0.0, 0.5, 0.8, 0.81, 1.0, 1.19, 1.2, 3.0, 6.0):
        c = coefficients(hpr, mach, alpha_rad=0.05)
        assert c.cn_alpha > 0 and 0 < c.cp_m < hpr.length_m
        assert c.cd_power_off > 0 and c.clp < 0 < c.cl_delta
        assert c.pitch_damping_sum(1.6) > 0


def _copy_vehicle(tmp_path, aero):
    shutil.copytree("vehicles/motors", tmp_path / "motors", dirs_exist_ok=True)
    data = json.loads(Path(HPR).read_text())
    data["aerodynamics"] = aero
    path = tmp_path / "v.json"
    path.write_text(json.dumps(data))
    return path


def _rasaero_file(tmp_path, hpr):
    m = np.linspace(0.0, 6.0, 61)
    cn = 10.0 + 0.5 * m
    cp = np.full_like(m, 2.0)
    write_rasaero_csv(tmp_path / "ras.csv", m, cn, cp, 0.5 + 0 * m, 0.45 + 0 * m)
    return m, cn, cp


def test_rasaero_import_supplies_chosen_coefficients_and_the_model_the_rest(tmp_path, hpr):
    _rasaero_file(tmp_path, hpr)
    computed = build_tables(hpr)
    v = load_vehicle(_copy_vehicle(tmp_path, {"rasaero_csv": "ras.csv", "cd_source": "computed"}))
    t = _build_tables(v)
    machs = mach_grid()
    np.testing.assert_allclose(t.aero[:, 0], 10.0 + 0.5 * machs, atol=1e-4)
    np.testing.assert_allclose(t.aero[:, 1], 2.0, atol=1e-5)
    np.testing.assert_allclose(t.aero[:, 2], t.aero[:, 0] * t.aero[:, 1], rtol=1e-12)
    np.testing.assert_allclose(t.cd, computed.cd)  # drag still computed
    np.testing.assert_allclose(t.aero[:, 4:], computed.aero[:, 4:])  # roll still computed
    # pitch damping: the computed distribution scaled and shifted to the imported CNα and CP
    k = t.aero[:, 0] / computed.aero[:, 0]
    dx = t.aero[:, 1] - computed.aero[:, 1]
    c = computed.aero
    np.testing.assert_allclose(t.aero[:, 3], k * (c[:, 3] + 2 * dx * c[:, 2] + dx * dx * c[:, 0]))

    v2 = load_vehicle(_copy_vehicle(tmp_path, {"rasaero_csv": "ras.csv", "cp_source": "computed"}))
    t2 = _build_tables(v2)
    np.testing.assert_allclose(t2.aero[:, 1], computed.aero[:, 1])
    np.testing.assert_allclose(t2.cd[0], 0.5, atol=1e-5)
    np.testing.assert_allclose(t2.cd[1], 0.45, atol=1e-5)


def test_mach_cd_csv_overrides_drag_only(tmp_path, hpr):
    (tmp_path / "cd.csv").write_text("Mach,Cd\n0,0.4\n6,0.2\n")
    v = load_vehicle(_copy_vehicle(tmp_path, {"cd_power_off": "cd.csv"}))
    t = _build_tables(v)
    np.testing.assert_allclose(t.cd[0, 0], 0.4 - 0.2 * mach_grid() / 6)
    np.testing.assert_allclose(t.cd[1], t.cd[0])
    np.testing.assert_allclose(t.aero, build_tables(hpr).aero)


def test_source_fields_are_validated(tmp_path):
    with pytest.raises(VehicleError, match="cn_alpha_source 'rasaero' needs 'rasaero_csv'"):
        load_vehicle(_copy_vehicle(tmp_path, {"cn_alpha_source": "rasaero"}))
    with pytest.raises(VehicleError, match="cd_source 'csv' needs 'cd_power_off'"):
        load_vehicle(_copy_vehicle(tmp_path, {"cd_source": "csv"}))
    with pytest.raises(VehicleError, match="'rasaero_csv'"):
        load_vehicle(_copy_vehicle(tmp_path, {"model": "tables"}))


def _item9_vehicle():
    """Custom nose with a blunt tip, conical boattail then flare, fins whose root sits on the
    boattail, double-wedge section."""
    comps = [
        {
            "type": "nose",
            "shape": "custom",
            "length": 0.5,
            "diameter": 0.12,
            "tip_radius": 0.005,
            "profile": [[0, 0], [0.08, 0.03], [0.25, 0.052], [0.5, 0.06]],
            "mass": 0,
        },
        {"type": "body", "length": 1.2, "diameter": 0.12, "mass": 0},
        {
            "type": "transition",
            "length": 0.2,
            "fore_diameter": 0.12,
            "aft_diameter": 0.09,
            "mass": 0,
        },
        {
            "type": "transition",
            "length": 0.08,
            "fore_diameter": 0.09,
            "aft_diameter": 0.11,
            "mass": 0,
        },
        {
            "type": "fins",
            "count": 4,
            "root_chord": 0.16,
            "tip_chord": 0.06,
            "span": 0.1,
            "sweep": 0.08,
            "thickness": 0.004,
            "cross_section": "double_wedge",
            "position": 1.72,
            "mass": 0,
        },
    ]
    data = {
        "name": "item 9",
        "components": comps,
        "motor": {
            "file": "motors/Cesaroni_M1670.eng",
            "position": 1.98,
            "length": 0.5,
            "diameter": 0.075,
            "propellant_mass": 0.001,
            "dry_mass": 0.001,
        },
        "mass_override": {"mass": 10.0, "cg": 1.0, "ixx": 0.05, "iyy": 5.0},
        "rail": {"length": 5.0},
    }
    return vehicle_from_dict(data, base_dir="vehicles")


def test_boattail_flare_and_fins_on_the_boattail_give_finite_tables():
    v = _item9_vehicle()
    t = _build_tables(v)
    assert np.all(np.isfinite(t.aero)) and np.all(np.isfinite(t.cd))
    machs = mach_grid()
    c_sub, c_sup = coefficients(v, 0.5), coefficients(v, 3.0)
    # subsonic: the boattail carries negative lift, the flare positive (Barrowman)
    assert c_sub.damping_cn_alpha[2] < 0 < c_sub.damping_cn_alpha[3]
    # supersonic: the boattail's negative lift is below its slender-body value (Mach lag of
    # linear theory, supersonic/linear.py) and the flare lifts less than its slender value
    boattail_slender = 2 * (0.045**2 - 0.06**2) / 0.06**2
    flare_slender = 2 * (0.055**2 - 0.045**2) / 0.06**2
    assert boattail_slender < c_sup.damping_cn_alpha[2] < 0.0
    assert abs(c_sup.damping_cn_alpha[3]) < flare_slender
    # fins on the boattail see the radius at mid root chord (Barrowman's and the panel model)
    from sim_core.aero.geometry import body_radius

    r = float(body_radius(v, 1.72 + 0.08))
    assert 0.045 < r < 0.06
    assert np.all(t.aero[machs >= 1.2, 0] > 0)


def test_dispersed_nozzle_exits_share_one_build_and_get_their_own_power_on_drag():
    """A liquid engine's nozzle exit is a dispersed input: each run's power-on drag must be the
    direct drag model's for its nozzle, while the expensive build is done once per geometry."""
    from sim_core.aero import tables
    from sim_core.aero.drag import drag_coefficient

    data = json.loads(Path("vehicles/osu-karman.json").read_text())
    base_dir = str(Path("vehicles").resolve())
    exits = []
    for scale in (0.8, 1.0, 1.15):
        d = json.loads(json.dumps(data))
        d["engine"]["nozzle"]["exit_diameter"] = data["engine"]["nozzle"]["exit_diameter"] * scale
        exits.append(vehicle_from_dict(d, base_dir=base_dir))
    first = build_tables(exits[0])
    entries = len(tables._CACHE)
    machs = mach_grid()
    for v in exits:
        t = build_tables(v)
        assert len(tables._CACHE) == entries  # no new build for another nozzle
        np.testing.assert_array_equal(t.aero, first.aero)
        np.testing.assert_array_equal(t.cd[0], first.cd[0])
        d_e = v.engine.nozzle.exit_diameter
        for alt_i in (0, 10):
            alt = alt_i * ALT_STEP_M
            re = tables._reynolds_per_m(np.maximum(machs, 1e-3), alt)
            direct = drag_coefficient(v, np.maximum(machs, 1e-3), re, True, d_e)
            np.testing.assert_allclose(t.cd[1, alt_i], direct, rtol=1e-12, atol=1e-12)
    # a bigger exit fills more of the base: less power-on drag
    cd_on = [build_tables(v).cd[1, 0, 10] for v in exits]
    assert cd_on[0] > cd_on[1] > cd_on[2]
