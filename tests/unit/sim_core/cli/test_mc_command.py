"""``python -m sim_core mc``: a local campaign, one CSV row per run, the same results whatever the
number of worker processes, and the printed verdict."""

from __future__ import annotations

import csv

import pytest
from karman_testlib import REPO

from sim_core.cli import main
from sim_core.cli.mc import run_campaign, write_csv

HPR = REPO / "vehicles" / "hpr-example.json"


def test_local_campaign_writes_one_row_per_run_and_is_deterministic(tmp_path):
    a = run_campaign(HPR, 12, seed=4, workers=2, progress=False)
    b = run_campaign(HPR, 12, seed=4, workers=1, progress=False)
    assert [r["index"] for r in a] == list(range(13))
    assert [r["summary"] for r in a] == [r["summary"] for r in b]
    path = tmp_path / "runs.csv"
    write_csv(a, path)
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 13 and rows[0]["run"] == "0"
    assert float(rows[3]["apogee_m"]) == pytest.approx(a[3]["summary"]["apogee_m"])


def test_mc_command_prints_a_verdict_and_writes_every_run(capsys, tmp_path):
    out_csv = tmp_path / "mc.csv"
    argv = ["mc", str(HPR), "--runs", "8", "--seed", "2", "--workers", "1"]
    assert main([*argv, "--csv", str(out_csv)]) == 0
    text = capsys.readouterr().out
    assert "verdict:" in text and "consumer risk" in text
    assert len(out_csv.read_text().splitlines()) == 10  # header, run 0 and 8 dispersed runs
