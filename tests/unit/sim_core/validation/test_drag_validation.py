"""Zero-lift forebody drag (sim_core.validation.forebody_drag) against the Arcas Robin
wind-tunnel models' measured axial force (NASA TN D-4013/D-4014; data set
``wind_tunnel/arcas_robin_drag.json``)."""

import json

import pytest

from sim_core.validation import data_path
from sim_core.validation.forebody_drag import (
    compare_forebody_drag,
    fin_drag_increments,
    forebody_drag_rows,
)

DRAG = data_path("wind_tunnel/arcas_robin_drag.json")


@pytest.fixture(scope="module")
def points():
    return compare_forebody_drag(DRAG)


def test_drag_data_pairs_fins_on_and_off_at_the_normal_force_data_mach_numbers():
    # The drag readings come from the same reports and Mach numbers as the normal-force ones:
    # a transcription slip (a missing or misplaced row) shows up as a mismatch.
    drag = json.loads(DRAG.read_text())["configurations"]
    cn = json.loads(data_path("wind_tunnel/arcas_robin.json").read_text())["configurations"]
    for name, conf in drag.items():
        on = sorted(r[0] for r in conf["rows"] if r[1] == "on")
        off = sorted(r[0] for r in conf["rows"] if r[1] == "off")
        assert on == off == sorted(float(m) for m in cn[name]["cn"])
        # every body's drag is larger with its fins than without
        by = {(r[0], r[1]): r[2] for r in conf["rows"]}
        assert all(by[(m, "on")] > by[(m, "off")] for m in on)


def test_supersonic_forebody_drag_with_fins_is_within_fifteen_percent_of_the_tunnel(points):
    # Plot-reading uncertainty is 0.0016-0.003 on 0.18-0.49 (under 2 %). With the tunnel's
    # tripped boundary layer the model reads +5 … +12 % from Mach 1.5: the body's excess below.
    sup = [p for p in points if p.fins and p.mach >= 1.5]
    assert len(sup) == 11
    assert all(0.0 < p.error < 0.15 for p in sup), [round(p.error, 3) for p in sup]


def test_supersonic_fin_drag_increment_matches_the_tunnel(points):
    # Fins on minus fins off from Mach 2.3 (friction of a tripped layer + Busemann thickness
    # drag): 0.041-0.085 measured, each a difference of two readings (±0.004 together); the
    # model is within 0.015 of every one.
    inc = [(m, a, b) for _c, m, a, b in fin_drag_increments(points) if m >= 2.3]
    assert len(inc) == 8
    assert all(abs(b - a) < 0.015 for _m, a, b in inc), inc


def test_the_grit_strips_raise_the_fins_friction_over_natural_transition(points):
    # The fins' mean-chord Reynolds number is 6.9e5: with a natural laminar run (floored by the
    # 2 µm rough-wall limit) their friction is 1/1.2 to 1/1.6 of the fully turbulent value the
    # tunnel's grit strips give, the more so where compressibility lowers the rough limit.
    natural = compare_forebody_drag(DRAG, {"boundary_layer": "natural"})
    f_nat = {(p.configuration, p.mach): p.terms["friction_fins"] for p in natural if p.fins}
    f_trip = {(p.configuration, p.mach): p.terms["friction_fins"] for p in points if p.fins}
    ratio = [f_trip[k] / f_nat[k] for k in f_trip]
    assert all(1.15 < r < 1.7 for r in ratio)


def test_forebody_drag_leaves_out_the_base_and_sums_its_terms(points):
    p = next(q for q in points if q.configuration == "short" and q.fins and q.mach == 2.96)
    assert p.model == pytest.approx(sum(p.terms.values()), rel=1e-12)
    assert "base" not in p.terms and p.terms["friction_fins"] > 0.0


def test_fins_off_rows_have_no_fin_terms(points):
    off = [p for p in points if not p.fins]
    assert len(off) == 22
    assert all(p.terms["friction_fins"] == 0.0 and p.terms["fin_wave"] == 0.0 for p in off)


def test_drag_table_summarises_every_point_and_band(points):
    rows = forebody_drag_rows(points)
    assert len(rows) == 1 + len(points) + 6 + 3
    assert rows[-4].startswith("fins off M >= 1.5") and rows[-1].startswith("  long")
