"""``python -m sim_core aero``: prints the coefficient table and writes it as CSV."""

import csv

import pytest

from sim_core.cli import main


def test_aero_command_prints_a_table_and_writes_csv(tmp_path, capsys):
    out_csv = tmp_path / "aero.csv"
    rc = main(["aero", "vehicles/hpr-example.json", "--mach", "0.5", "2.0", "--csv", str(out_csv)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "CNa/rad" in text and "Cd off" in text and "cn_alpha computed" in text
    assert "table written to" in text
    rows = list(csv.DictReader(out_csv.open()))
    assert [float(r["mach"]) for r in rows] == [0.5, 2.0]
    assert float(rows[0]["cn_alpha"]) > 10 and 0 < float(rows[1]["cd_power_off"]) < 1
    assert float(rows[1]["cp_cal"]) == pytest.approx(float(rows[1]["cp_m"]) / 0.1397, rel=1e-6)


def test_aero_command_names_the_interference_and_body_lift_models(tmp_path, capsys):
    import json
    from pathlib import Path

    from sim_core import load_vehicle
    from sim_core.aero.crossflow import CROSSFLOW_DRAG, crossflow_eta

    hpr = Path("vehicles/hpr-example.json")
    assert main(["aero", str(hpr), "--mach", "0.5"]) == 0
    text = capsys.readouterr().out
    v = load_vehicle(hpr)
    eta_k = crossflow_eta(v.length_m / v.reference_diameter_m) * CROSSFLOW_DRAG
    assert (
        "Pitts K_W(B) + K_B(W)" in text
        and f"Jorgensen eta*C_dn at M sin(alpha) = 0 = {eta_k:.3f}" in text
    )
    raw = json.loads(hpr.read_text())
    raw["aerodynamics"] = {"interference": "barrowman", "crossflow_k": 1.1}
    raw["motor"]["file"] = str((hpr.parent / raw["motor"]["file"]).resolve())
    path = tmp_path / "classical.json"
    path.write_text(json.dumps(raw))
    assert main(["aero", str(path), "--mach", "0.5"]) == 0
    text = capsys.readouterr().out
    assert "classical 1 + r/(s + r)" in text and "file's crossflow_k = 1.100" in text


def test_aero_command_default_grid_spans_subsonic_to_hypersonic(capsys):
    assert main(["aero", "vehicles/hpr-example.json"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()[:1].isdigit()]
    assert len(lines) >= 10 and lines[0].split()[0] == "0.100" and lines[-1].split()[0] == "6.000"


def test_aero_command_rejects_mach_outside_the_tables(capsys):
    assert main(["aero", "vehicles/hpr-example.json", "--mach", "7"]) == 2
    assert "0 to 6" in capsys.readouterr().err


def test_aero_command_reports_a_bad_vehicle_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    assert main(["aero", str(bad)]) == 2
    assert "not valid JSON" in capsys.readouterr().err
