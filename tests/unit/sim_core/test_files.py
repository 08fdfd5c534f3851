"""Bounded reads of input files: a file over its limit, a device such as /dev/zero, a FIFO and a
directory are refused with a message saying why, by the helper and by every reader of the files a
vehicle or a campaign names (motor curves, drag and RASAero tables, climatologies, GRAM
profiles, vehicle files) — none of them reads without limit or blocks."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from sim_core.files import FileReadError, confined_file, read_bytes_bounded, read_text_bounded

needs_dev_zero = pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")


def test_a_file_within_the_limit_is_read_whole(tmp_path: Path) -> None:
    p = tmp_path / "a.csv"
    p.write_text("Mach,Cd\n0,0.5\n")
    assert read_text_bounded(p, 15, "drag table") == "Mach,Cd\n0,0.5\n"
    assert read_bytes_bounded(p, 100) == b"Mach,Cd\n0,0.5\n"


def test_a_file_over_the_limit_is_refused_naming_the_limit(tmp_path: Path) -> None:
    p = tmp_path / "big.csv"
    p.write_bytes(b"x" * 1001)
    with pytest.raises(FileReadError, match=r"drag table .*larger than the limit of 1000 bytes"):
        read_text_bounded(p, 1000, "drag table")


@needs_dev_zero
def test_dev_zero_is_refused_as_not_a_regular_file() -> None:
    with pytest.raises(FileReadError, match="climatology '/dev/zero' is not a regular file"):
        read_text_bounded("/dev/zero", 10**9, "climatology")


def test_a_directory_and_a_fifo_are_refused_without_blocking(tmp_path: Path) -> None:
    with pytest.raises(FileReadError, match="not a regular file .a directory."):
        read_text_bounded(tmp_path, 1000, "motor file")
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)  # no writer: a blocking open would hang here
    with pytest.raises(FileReadError, match="not a regular file .a device, pipe or socket."):
        read_text_bounded(fifo, 1000, "motor file")


def test_a_missing_file_and_bad_text_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(FileReadError, match="cannot read .*No such file"):
        read_text_bounded(tmp_path / "nope.csv", 1000, "drag table")
    (tmp_path / "latin1.csv").write_bytes(b"Mach,C\xe9\n")
    with pytest.raises(FileReadError, match="not utf-8 text"):
        read_text_bounded(tmp_path / "latin1.csv", 1000, "drag table")


@needs_dev_zero
@pytest.mark.parametrize(
    "reader",
    [
        "sim_core.propulsion.motor:read_thrust_curve",
        "sim_core.aero.tables:read_cd_csv",
        "sim_core.aero.rasaero:read_rasaero_csv",
        "sim_core.atmosphere.climatology:load_climatology",
        "sim_core.atmosphere.gram:load_profile_database",
        "sim_core.vehicle:load_vehicle",
    ],
)
def test_every_input_reader_refuses_a_device(reader: str, tmp_path: Path) -> None:
    import importlib

    module, name = reader.split(":")
    read = getattr(importlib.import_module(module), name)
    # named like a file of the reader's type (the motor reader picks its format by extension)
    link = tmp_path / ("zero.eng" if "motor" in module else "zero.csv")
    link.symlink_to("/dev/zero")
    with pytest.raises(ValueError, match="not a regular file"):
        read(link)


def test_every_input_reader_refuses_a_file_over_its_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from sim_core import files
    from sim_core.aero.tables import read_cd_csv
    from sim_core.atmosphere.climatology import load_climatology
    from sim_core.atmosphere.gram import load_profile_database
    from sim_core.propulsion.motor import read_thrust_curve

    for name in (
        "MOTOR_FILE_MAX_BYTES",
        "TABLE_FILE_MAX_BYTES",
        "CLIMATOLOGY_MAX_BYTES",
        "PROFILE_FILE_MAX_BYTES",
    ):
        monkeypatch.setattr(files, name, 64)
    text = "altitude_m,wind_east_mps,wind_north_mps\n" + "0,1,2\n" * 40
    for suffix, read in (
        (".csv", read_thrust_curve),
        (".csv", read_cd_csv),
        (".json", load_climatology),
        (".csv", load_profile_database),
    ):
        p = tmp_path / f"big{suffix}"
        p.write_text(json.dumps({"x": text}) if suffix == ".json" else text)
        with pytest.raises(ValueError, match="larger than the limit of 64 bytes"):
            read(p)


def test_confined_names_resolve_only_to_regular_files_inside_the_folder(tmp_path: Path) -> None:
    folder = tmp_path / "campaign"
    (folder / "weather").mkdir(parents=True)
    (folder / "weather" / "site.json").write_text("{}")
    (tmp_path / "secret.json").write_text("{}")
    (folder / "out.json").symlink_to(tmp_path / "secret.json")
    (folder / "in.json").symlink_to(folder / "weather" / "site.json")
    assert confined_file("weather/site.json", folder) == (folder / "weather/site.json").resolve()
    assert confined_file("in.json", folder) == (folder / "weather/site.json").resolve()
    for name in (
        str(tmp_path / "secret.json"),  # absolute
        "/etc/passwd",
        "../secret.json",
        "weather/../../secret.json",
        "out.json",  # a symlink leading out
        "weather",  # a directory
        "missing.json",
        "C:\\secret.json",
        "",
        "a\x00b",
        None,
        42,
    ):
        assert confined_file(name, folder) is None, name
