"""``python -m sim_core weather``: sampled profiles as a CSV that reads back as a profile database,
a PNG plot, bad input as status 2 without a traceback."""

from __future__ import annotations

import numpy as np

from sim_core.atmosphere.climatology import load_climatology
from sim_core.atmosphere.gram import load_profile_database
from sim_core.atmosphere.stochastic import generate
from sim_core.cli import main


def test_weather_command_csv_reads_back_as_the_campaign_s_weather(tmp_path):
    out = tmp_path / "wx.csv"
    argv = ["weather", "spaceport_america_december", "--samples", "4", "--seed", "3"]
    assert main([*argv, "--csv", str(out)]) == 0
    assert out.exists() and out.with_suffix(".png").exists()
    db = load_profile_database(out)
    b = generate(load_climatology("spaceport_america_december"), 4, seed=3)
    assert len(db) == 4
    for j, real in enumerate(db.realisations):
        assert np.allclose(real.east_mps, b.east_mps[j], rtol=1e-5, atol=1e-4)
        assert np.allclose(real.temperature_factor, b.temperature_factor[j], rtol=1e-5)


def test_weather_command_writes_the_plot_where_asked(tmp_path):
    out = tmp_path / "sub.csv"
    argv = ["weather", "spaceport_america_december", "--samples", "3", "--csv", str(out)]
    assert main([*argv, "--plot", str(tmp_path / "fig.png")]) == 0
    assert len(load_profile_database(out)) == 3 and (tmp_path / "fig.png").stat().st_size > 0


def test_weather_command_reports_bad_input_without_a_traceback(tmp_path, capsys):
    assert main(["weather", str(tmp_path / "missing.json"), "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert "weather: error" in err and "Traceback" not in err
