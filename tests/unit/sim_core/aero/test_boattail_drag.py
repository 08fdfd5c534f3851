"""Supersonic boattail pressure drag against measured boattails (data set
``wind_tunnel/boattail_drag.json``). The model's afterbody pressures are inviscid (second-order
shock-expansion); on these very boattails the reports' exact inviscid solution (method of
characteristics) read 18–20 % above the measurement, the boundary layer softening the expansion.
So the model is checked to read high by about that much, for every length and area ratio, not to
match."""

import json

import pytest

from sim_core.aero.drag import drag_breakdown
from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import aero_only_vehicle

DATA = json.loads(data_path("wind_tunnel/boattail_drag.json").read_text())
D = 0.1


def _cylinder_with_boattail(length_ratio: float, diameter_ratio: float):
    """An ogive nose, 8 calibers of cylinder (the flow reaches the shoulder at free-stream
    pressure), then the conical boattail."""
    components = [
        {"type": "nose", "shape": "ogive", "length": 5 * D, "diameter": D, "mass": 0},
        {"type": "body", "length": 8 * D, "diameter": D, "mass": 0},
        {
            "type": "transition",
            "length": length_ratio * D,
            "fore_diameter": D,
            "aft_diameter": diameter_ratio * D,
            "mass": 0,
        },
    ]
    return aero_only_vehicle("boattail model", components, (13 + length_ratio) * D)


@pytest.mark.parametrize("row", DATA["rows"], ids=lambda r: f"M{r['mach']}-{r['length_ratio']}")
def test_boattail_pressure_drag_reads_inviscid_high_by_about_a_fifth(row):
    vehicle = _cylinder_with_boattail(row["length_ratio"], row["diameter_ratio"])
    cd = drag_breakdown(vehicle, row["mach"], 1e7)["transitions"]
    # measured: +13 … +27 % over the eight rows (the inviscid characteristics: +18 … +20 %)
    assert 0.08 < cd / row["cd"] - 1 < 0.32


def test_boattail_drag_falls_with_length_as_measured():
    rows = [r for r in DATA["rows"] if r["mach"] == 1.91 and r["diameter_ratio"] == 0.506]
    model = [
        drag_breakdown(_cylinder_with_boattail(r["length_ratio"], 0.506), 1.91, 1e7)["transitions"]
        for r in sorted(rows, key=lambda r: r["length_ratio"])
    ]
    assert model == sorted(model, reverse=True)  # a longer, gentler boattail drags less
