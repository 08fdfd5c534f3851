"""Roll damping of the Basic Finner against Barrowman's printed theory value and the wind-tunnel
measurements he compared it with (data set
``wind_tunnel/basic_finner_roll.json``)."""

import pytest

from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import compare_roll_damping

DATA = data_path("wind_tunnel/basic_finner_roll.json")


@pytest.mark.parametrize("interference", ["pitts", "barrowman"])
def test_subsonic_roll_damping_is_barrowmans_printed_value(interference):
    # Strip theory alone gives −28.7; k_R(B) = 1 + 2/(τ(τ + 1)) = 7/6 at τ = 3 makes it −33.5.
    points = compare_roll_damping(DATA, {"interference": interference})
    (theory,) = [p for p in points if p.kind == "theory"]
    assert theory.mach == 0.07
    assert theory.model == pytest.approx(theory.reference, rel=0.03)  # read to ±0.3 (1 %)


def test_supersonic_roll_damping_follows_the_wind_tunnel():
    # Measured: −33.6 … −18.3 from Mach 1.51 to 3.0; the model is within +1 … −12 % (without the
    # body's k_R(B) it was −14 … −24 %), and falls with Mach as the tunnel's does.
    tunnel = [p for p in compare_roll_damping(DATA) if p.kind == "wind tunnel"]
    assert len(tunnel) == 5
    assert all(-0.13 < p.error < 0.03 for p in tunnel)
    clps = [p.model for p in tunnel]
    assert clps == sorted(clps)  # less damping (C_lp nearer 0) at higher Mach, as measured
