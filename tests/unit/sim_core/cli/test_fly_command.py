"""``python -m sim_core fly``: the summary as JSON, the time series as CSV, a bad vehicle file as
status 2 without a traceback."""

from __future__ import annotations

import json

from karman_testlib import REPO

from sim_core.cli import main

HPR = REPO / "vehicles" / "hpr-example.json"


def test_fly_command_prints_the_json_summary_and_writes_the_time_series(capsys, tmp_path):
    csv_path = tmp_path / "flight.csv"
    assert main(["fly", str(HPR), "--json", "--csv", str(csv_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "ok"
    assert out["summary"]["apogee_m"] > 1000
    header = csv_path.read_text().splitlines()[0].split(",")
    assert {"time_s", "altitude_m", "mach", "stability_cal", "thrust_n"} <= set(header)


def test_fly_command_rejects_a_bad_vehicle_with_status_2_and_no_traceback(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"name": "x", "components": []}))
    assert main(["fly", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "components" in err and "Traceback" not in err
