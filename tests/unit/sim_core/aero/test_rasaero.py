"""RASAero II "Aero Plots" CSV import: round trip through a file written in the documented layout
(docs/references.md §1.6), header matching, unit conversion, row selection and error messages."""

import numpy as np
import pytest

from sim_core.aero.rasaero import HEADER, INCH, read_rasaero_csv, write_rasaero_csv
from sim_core.validation import data_path

MACH = np.array([0.1, 0.5, 0.9, 1.2, 2.0, 3.5])
CNA = np.array([9.1, 9.4, 10.8, 11.9, 8.2, 6.0])
CP_M = np.array([1.95, 1.96, 2.01, 2.05, 1.92, 1.80])
CD_OFF = np.array([0.45, 0.47, 0.58, 0.66, 0.48, 0.36])
CD_ON = CD_OFF - 0.05


@pytest.fixture()
def written(tmp_path):
    path = tmp_path / "aero.csv"
    write_rasaero_csv(path, MACH, CNA, CP_M, CD_OFF, CD_ON, alphas_deg=(0.0, 2.0, 4.0))
    return path


def test_round_trip_recovers_every_column_in_si_units(written):
    t = read_rasaero_csv(written)
    np.testing.assert_allclose(t.mach, MACH)
    np.testing.assert_allclose(t.cn_alpha, CNA, atol=1e-5)
    np.testing.assert_allclose(t.cp_m, CP_M, atol=1e-4 * INCH)
    np.testing.assert_allclose(t.cd_power_off, CD_OFF, atol=1e-5)
    np.testing.assert_allclose(t.cd_power_on, CD_ON, atol=1e-5)


def test_file_has_the_documented_header_and_one_row_per_mach_and_alpha(written):
    lines = written.read_text().splitlines()
    assert lines[0] == ",".join(HEADER)
    assert len(lines) == 1 + MACH.size * 3
    # CP in inches from the nose tip
    first = lines[1].split(",")
    assert float(first[HEADER.index("CP (0 to 4 deg)")]) == pytest.approx(CP_M[0] / INCH, abs=1e-3)


def test_headers_match_ignoring_case_and_whitespace_and_column_order(tmp_path, written):
    rows = [line.split(",") for line in written.read_text().splitlines()]
    header = [h.upper().replace(" ", "  ") + " " for h in rows[0]]
    order = list(reversed(range(len(header))))
    text = "\n".join(",".join(r[i] for i in order) for r in [header] + rows[1:])
    path = tmp_path / "shuffled.csv"
    path.write_text(text)
    t = read_rasaero_csv(path)
    np.testing.assert_allclose(t.cn_alpha, CNA, atol=1e-5)
    np.testing.assert_allclose(t.cd_power_on, CD_ON, atol=1e-5)


def test_drag_comes_from_the_zero_incidence_power_columns_not_bare_cd(tmp_path):
    path = tmp_path / "a.csv"
    # α rows in any order; the α = 4 rows carry more drag and the bare CD repeats α = 0 power-off
    write_rasaero_csv(path, MACH, CNA, CP_M, CD_OFF, CD_ON, alphas_deg=(4.0, 0.0, 2.0))
    t = read_rasaero_csv(path)
    np.testing.assert_allclose(t.cd_power_on, CD_ON, atol=1e-5)
    assert np.all(t.cd_power_on < t.cd_power_off)


def test_interpolation_between_and_beyond_the_table():
    from sim_core.aero.rasaero import RasaeroTable

    t = RasaeroTable(MACH, CNA, CP_M, CD_OFF, CD_ON)
    assert t.at("cn_alpha", np.array(0.3)) == pytest.approx(9.25)
    assert t.at("cd_power_off", np.array(6.0)) == pytest.approx(CD_OFF[-1])


def test_missing_column_and_bad_values_are_reported_with_file_and_line(tmp_path, written):
    text = written.read_text().replace("CNalpha (0 to 4 deg) (per rad)", "CNa")
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    with pytest.raises(ValueError, match="missing column 'CNalpha"):
        read_rasaero_csv(bad)
    lines = written.read_text().splitlines()
    cells = lines[3].split(",")
    cells[HEADER.index("CD Power-Off")] = "n/a"
    lines[3] = ",".join(cells)
    bad.write_text("\n".join(lines))
    with pytest.raises(ValueError, match=r"bad.csv line 4: column 'CD Power-Off'"):
        read_rasaero_csv(bad)
    with pytest.raises(ValueError, match="cannot read RASAero table"):
        read_rasaero_csv(tmp_path / "absent.csv")


REAL_EXPORT = data_path("rasaero/calisto-rasaero-ii.csv")


def test_a_real_rasaero_ii_export_is_read_at_zero_incidence_in_si_units():
    """Rows of RASAero II's own export of Calisto (sim_core/validation/data/rasaero/README.md):
    45 Mach numbers at α = 0 and 25 of them again at α = 2°; the reader keeps the α = 0 rows."""
    t = read_rasaero_csv(REAL_EXPORT)
    assert t.mach.size == 45 and t.mach[0] == 0.01 and t.mach[-1] == 2.2
    assert t.cn_alpha[t.mach == 0.5][0] == pytest.approx(6.09012647597463, rel=1e-12)
    assert t.cp_m[t.mach == 0.5][0] == pytest.approx(66.24412827552997 * 0.0254, rel=1e-12)
    # the drag peak of the export, at Mach 1.05, with the motor off and on (no base fill here)
    i = int(np.argmax(t.cd_power_off))
    assert t.mach[i] == 1.05 and t.cd_power_off[i] == pytest.approx(0.728153196147868)
    assert np.array_equal(t.cd_power_on, t.cd_power_off)
    # the "(0 to 4 deg)" CP, the reader's choice, differs from the bare CP above Mach 0.9
    assert t.cp_m[t.mach == 1.0][0] == pytest.approx(69.9472680413384 * INCH, rel=1e-12)
