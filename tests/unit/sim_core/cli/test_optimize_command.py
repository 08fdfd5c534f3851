"""``python -m sim_core optimize``: the thesis's Table 4.2 layout and the history as JSON."""

from __future__ import annotations

import json

from karman_testlib import REPO

from sim_core.cli import main


def test_optimize_command_prints_the_table_4_2_layout_and_writes_the_history(capsys, tmp_path):
    out = tmp_path / "hist.json"
    vehicle = str(REPO / "vehicles" / "osu-karman.json")
    argv = ["optimize", vehicle, "--budget", "3", "--workers", "1", "--json", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "Propellant mass (kg)" in text and "Optimized" in text
    history = json.loads(out.read_text())
    assert len(history) == 4  # the initial design and three evaluations
    assert {"design", "objective", "constraints", "info"} <= set(history[0])
