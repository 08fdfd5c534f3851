"""The computed normal force and centre of pressure against wind-tunnel measurements of a finned
sounding rocket from Mach 0.6 to 4.63: NASA's half-scale Arcas Robin models (TN D-4013 and
TN D-4014, 1967; short and long body), data set ``wind_tunnel/arcas_robin.json``.

The issue's aim is Barrowman's own ±10 % over the whole range. Measured (printed by
``make validate-aero``): the default model (Pitts K_W(B) + K_B(W) interference, cross-flow body
lift) over-predicts CNα by up to 43 % (rms 24 %) and puts the CP within 0.62 caliber of the
tunnel's from Mach 1.5 up, within 2.1 calibers everywhere; the classical 1 + r/(s + r) option is
within 11.3 % everywhere but at Mach 1.0 (−22/−23 %, the tunnel's transonic peak, which the
bridged model has not), rms 9.8 %, CP within 1.2 calibers. So the ±10 % aim is nearly met by the
classical option and not by the default; the bounds below are the measured accuracy with a small
margin, so that a change that makes the model worse against the tunnel fails here. The data are
plot readings (C_N ±0.01–0.02, CP ±0.3–0.6 % of length), far below these errors.
"""

import numpy as np
import pytest

from sim_core.validation import data_path
from sim_core.validation.wind_tunnel import compare_wind_tunnel

DATA = data_path("wind_tunnel/arcas_robin.json")


@pytest.fixture(scope="module")
def default():
    return compare_wind_tunnel(DATA)


@pytest.fixture(scope="module")
def classical():
    return compare_wind_tunnel(DATA, {"interference": "barrowman"})


@pytest.fixture(scope="module")
def linear_only():
    return compare_wind_tunnel(DATA, {"crossflow_k": 0.0})


def _errors(points, mach_min=0.0, mach_max=9.0):
    sel = [p for p in points if mach_min <= p.mach <= mach_max]
    return (
        np.array([p.cn_alpha_error for p in sel]),
        np.array([p.cp_error_calibers for p in sel]),
    )


def test_the_data_set_spans_mach_0p6_to_4p63_for_both_bodies(default):
    by_config = {}
    for p in default:
        by_config.setdefault(p.configuration, []).append(p.mach)
    assert set(by_config) == {"short", "long"}
    for machs in by_config.values():
        assert min(machs) == 0.6 and max(machs) == 4.63
    assert len(default) == 22


def test_measured_slopes_are_those_of_a_finned_rocket(default):
    # Sanity of the readings: CNα on the body cross-section rises to a transonic peak near Mach 1
    # and falls supersonically, as the reports' plots show.
    for config in ("short", "long"):
        pts = {p.mach: p.cn_alpha_measured for p in default if p.configuration == config}
        assert pts[1.0] > pts[0.6] and pts[1.0] > pts[1.8]
        sup = [pts[m] for m in sorted(pts) if m >= 1.8]
        assert all(a > b for a, b in zip(sup, sup[1:], strict=False))


def test_default_model_cp_within_two_thirds_of_a_caliber_supersonically(default):
    _, cp = _errors(default, mach_min=1.5)
    assert np.max(np.abs(cp)) < 0.7  # measured 0.61


def test_default_model_cp_within_about_two_calibers_across_the_range(default):
    _, cp = _errors(default)
    assert np.max(np.abs(cp)) < 2.25  # measured 2.10 (long body at Mach 1.0)


def test_default_model_cn_alpha_error_is_bounded(default):
    cn, _ = _errors(default, mach_min=1.8)
    assert np.all(cn > 0.0) and np.max(cn) < 0.27  # measured +4 … +24 %
    cn, _ = _errors(default)
    assert np.max(np.abs(cn)) < 0.47  # measured 43 % (Mach 0.9)
    assert np.sqrt(np.mean(cn**2)) < 0.26  # measured 24 %


def test_transonic_bridge_keeps_mach_1_to_1p2_near_the_tunnel(default):
    # A bridge ending at Mach 1.2 on supersonic strip theory gave +78 … +104 % here.
    cn, _ = _errors(default, mach_min=1.0, mach_max=1.2)
    assert np.max(np.abs(cn)) < 0.31  # measured 1 … 28 %


def test_classical_interference_within_barrowmans_band_but_at_the_transonic_peak(classical):
    cn, cp = _errors(classical)
    assert np.max(np.abs(cn)) < 0.25  # measured 23.1 % (long body, Mach 1.0)
    assert np.sqrt(np.mean(cn**2)) < 0.11  # measured 9.8 %
    assert np.max(np.abs(cp)) < 1.3  # measured 1.19
    off_peak = np.array([p.cn_alpha_error for p in classical if p.mach != 1.0])
    assert len(off_peak) == 20 and np.max(np.abs(off_peak)) < 0.12  # measured 11.3 %
    cn, _ = _errors(classical, mach_min=1.5)
    assert np.all(cn > 0.0) and np.max(cn) < 0.12  # measured +3.3 … +11.3 %


def test_crossflow_body_lift_moves_the_cp_forward_towards_the_tunnel(default, linear_only):
    # Without the viscous body lift the CP sits aft of the measured one (the model promises more
    # stability than the rocket has) by 0.8 caliber on average; with it, 0.33.
    _, with_cf = _errors(default)
    _, without = _errors(linear_only)
    assert np.mean(without) > 0.7
    assert abs(np.mean(with_cf)) < 0.5 * np.mean(without)


# ---- where the error lies: body alone (fins-off data) and the fins' increment -------------------


@pytest.fixture(scope="module")
def split_default():
    from sim_core.validation.wind_tunnel import compare_fins_off

    return compare_fins_off(DATA)


@pytest.fixture(scope="module")
def split_classical():
    from sim_core.validation.wind_tunnel import compare_fins_off

    return compare_fins_off(DATA, {"interference": "barrowman"})


def test_fins_off_data_cover_both_bodies_and_the_fins_carry_most_of_the_lift(split_default):
    assert {p.configuration for p in split_default} == {"short", "long"}
    assert len(split_default) == 22
    # sanity of the readings: the fins always add lift, and more than the slender body alone
    # gives up to Mach 3 (above it the body's supersonic lift overtakes the fins')
    assert all(p.fins_measured > 0 and p.body_measured > 0 for p in split_default)
    assert all(p.fins_measured > p.body_measured for p in split_default if p.mach < 3.0)


def test_classical_fin_increment_is_within_twelve_percent_outside_mach_0p9_to_1(split_classical):
    # Measured: −9.3 … +11.3 % (fins on − fins off, both bodies); at Mach 0.9–1.0 the tunnel's
    # transonic peak (−28 … +21 %) is not captured by the bridged model.
    errs = [p.fins_error for p in split_classical if not 0.9 <= p.mach <= 1.0]
    assert len(errs) == 17 and max(abs(e) for e in errs) < 0.12


def test_pitts_interference_over_predicts_the_fin_increment_subsonically(
    split_default, split_classical
):
    # Measured +22 … +63 % at Mach 0.6–0.95: the Pitts K_W(B) + K_B(W) carry-over is the main
    # part of the default model's CNα excess on these fins, whose roots sit on the boattail.
    for pitts, classic in zip(split_default, split_classical, strict=True):
        assert pitts.fins_model > classic.fins_model  # the carry-over only adds lift
    sub = [p.fins_error for p in split_default if p.mach < 0.96]
    assert min(sub) > 0.15 and max(sub) < 0.70


def test_body_alone_error_is_bounded(split_default):
    # Measured −31 … +37 % of a small slope (1.4–4.6 per rad; about ±0.2 in the plot readings),
    # +15 % on average. Before linear theory on the boattail and Jorgensen's η for the body
    # lift (K = 1.1 then): −19 … +79 %, +35 % on average.
    errs = np.array([p.body_error for p in split_default])
    assert np.max(np.abs(errs)) < 0.40 and np.mean(errs) < 0.18


def test_supersonic_body_alone_follows_the_tunnel_once_the_boattail_unloads(split_default):
    # Mach 1.5–4.63, both bodies: +3.7 … +35.5 %, falling with Mach (the shock-expansion body
    # against the fins-off model; the old slender-body relaxation on the boattail gave +14 … +79 %)
    sup = [p for p in split_default if p.mach >= 1.5]
    assert len(sup) == 11 and all(0.0 < p.body_error < 0.38 for p in sup)
    assert all(p.body_error < 0.10 for p in sup if p.mach >= 3.9)


def test_model_curve_is_the_tables_reduction_between_the_tunnel_points(default):
    import json
    from pathlib import Path

    from sim_core.validation.wind_tunnel import model_curve

    conf = json.loads(Path(DATA).read_text())["configurations"]["short"]
    alpha = tuple(a for a, _ in conf["cn"]["2.3"])
    cn, cp = model_curve(DATA, "short", np.array([2.3]), alpha_deg=alpha)
    point = next(p for p in default if p.configuration == "short" and p.mach == 2.3)
    assert cn[0] == pytest.approx(point.cn_alpha_model, rel=1e-12)
    assert cp[0] == pytest.approx(point.cp_percent_model, rel=1e-12)
    # the plotted curve between the tunnel's Mach numbers (its smoothness in value and slope is
    # test_transonic's): finite, positive, and through the tabulated reduction's neighbourhood
    grid = np.arange(0.6, 4.7, 0.05)
    cn, cp = model_curve(DATA, "short", grid)
    assert np.all(np.isfinite(cn)) and np.all(cn > 0) and np.all((cp > 40) & (cp < 100))
