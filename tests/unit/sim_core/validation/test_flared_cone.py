"""A flared body of revolution against the wind tunnel: NASA TN D-4865's Model 2, a blunted 2.75°
cone with an 18.5° flare, Mach 1.50–4.63 (data set
``wind_tunnel/tn_d_4865_flared_cone.json``).
It exercises the custom nose profile with a blunt tip, a cone and a flare in the supersonic
shock-expansion body model. The bounds are the measured differences with a small margin."""

import pytest

from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import compare_flared_cone

DATA = data_path("wind_tunnel/tn_d_4865_flared_cone.json")


@pytest.fixture(scope="module")
def points():
    return compare_flared_cone(DATA)


def test_centre_of_pressure_within_a_sixteenth_of_a_diameter(points):
    assert len(points) == 6
    assert all(abs(p.cp_error_diameters) < 0.07 for p in points)  # measured ≤ 0.061 d


def test_normal_force_where_the_flare_flow_is_attached(points):
    # Mach 1.5–2.96: −27 … +6 % (the report: the flare's shock detaches at Mach 1.50)
    attached = [p for p in points if p.mach <= 2.96]
    assert all(-0.30 < p.cn_alpha_error < 0.09 for p in attached)


def test_attached_flow_model_reads_high_where_the_flare_separates(points):
    # From Mach 2.96 the laminar boundary layer separates ahead of the flare (the report), which
    # unloads it; the model, attached flow only, reads +23 … +25 % at Mach 3.95 and 4.63 (its body
    # lift, fitted over 0–8° like the tunnel, grows with M·sin α up to 0.64 there).
    separated = [p for p in points if p.mach >= 3.95]
    assert all(0.15 < p.cn_alpha_error < 0.30 for p in separated)
