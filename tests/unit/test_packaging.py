"""What the ``karman`` distribution installs, from pyproject.toml as setuptools reads it.

One distribution installs four top-level packages, ``sim_core``, ``api``, ``worker`` and ``db``
(docs/architecture.md §1), and nothing else at the top of site-packages (no ``tests``, ``bench``,
``scripts``, ``vehicles`` or ``docs``). Every data file of ``sim_core`` is package data: the
shipped climatology sites and the validation data sets with the vehicle and motor files they name
(sim_core/validation/data/), so the library works from an installed wheel. The package list and
the data files are computed the way setuptools computes them for the wheel
(``[tool.setuptools.packages.find]`` and ``[tool.setuptools.package-data]``); building a real
wheel (``pip wheel --no-deps .``) lists the same, but needs a build environment from the index.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from setuptools import find_namespace_packages, find_packages

REPO = Path(__file__).resolve().parents[2]
TOP_LEVEL = {"sim_core", "api", "worker", "db"}


@pytest.fixture(scope="module")
def config() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def packages(config) -> list[str]:
    find = config["tool"]["setuptools"]["packages"]["find"]
    finder = find_namespace_packages if find.get("namespaces", True) else find_packages
    where = find.get("where", ["."])
    assert where == ["."], "the checks below read the packages from the repository root"
    return finder(
        where=str(REPO), include=find.get("include", ["*"]), exclude=find.get("exclude", ())
    )


@pytest.fixture(scope="module")
def data_files(config, packages) -> set[str]:
    """Repository paths of the package-data files the wheel holds."""
    package_data = config["tool"]["setuptools"].get("package-data", {})
    out = set()
    for package in packages:
        folder = REPO / package.replace(".", "/")
        for pattern in [*package_data.get("*", []), *package_data.get(package, [])]:
            out |= {p.relative_to(REPO).as_posix() for p in folder.glob(pattern) if p.is_file()}
    return out


def test_only_the_four_packages_land_at_the_top_of_site_packages(packages):
    assert {p.split(".")[0] for p in packages} == TOP_LEVEL


def test_every_python_package_of_the_four_is_installed(packages):
    folders = {
        path.parent.relative_to(REPO).as_posix().replace("/", ".")
        for top in TOP_LEVEL
        for path in (REPO / top).rglob("*.py")
        if "__pycache__" not in path.parts
    }
    assert sorted(folders - set(packages)) == []


def test_every_data_file_of_the_library_is_package_data(data_files):
    on_disk = {
        path.relative_to(REPO).as_posix()
        for path in (REPO / "sim_core").rglob("*")
        if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".py"
    }
    assert sorted(on_disk - data_files) == []


def test_the_validation_data_sets_and_the_files_they_name_are_package_data(data_files):
    data = "sim_core/validation/data/"
    for name in (
        "wind_tunnel/arcas_robin.json",
        "wind_tunnel/arcas-robin-short.json",
        "wind_tunnel/arcas_robin_drag.json",
        "wind_tunnel/tn_3527_bodies.json",
        "rasaero/calisto-rasaero-ii.csv",
        "rasaero/calisto.json",
        "rasaero/README.md",
        "motors/Cesaroni_M1670.eng",
    ):
        assert data + name in data_files
    assert "sim_core/atmosphere/sites/spaceport_america_december.json" in data_files


def test_the_console_script_names_the_command_line(config):
    module, _, function = config["project"]["scripts"]["karman"].partition(":")
    assert (module, function) == ("sim_core.cli", "main")
    assert (REPO / "sim_core" / "cli" / "__init__.py").is_file()
