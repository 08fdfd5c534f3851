"""Weather options confined to a campaign's own files (the service's mode): a ``site`` is a
shipped climatology or a file uploaded with the vehicle, ``profiles`` are uploaded files; any
other name — an absolute path, ``..``, a symbolic link out of the folder, a device — is refused
with one message that does not tell whether that path exists on the server. Without confinement
(the local CLI) a user's own files are read as before, bounded in size."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from sim_core.atmosphere.climatology import SITES_DIR, Climatology
from sim_core.atmosphere.gram import ProfileDatabase
from sim_core.atmosphere.weather_source import WeatherOptionError, weather_source

SITE = "spaceport_america_december"
PROFILE_CSV = "altitude_m,wind_east_mps,wind_north_mps\n0,1,2\n10000,20,3\n"


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A campaign's files folder with an uploaded climatology and profile CSV, next to a
    'server file' outside it."""
    f = tmp_path / "campaign"
    (f / "weather").mkdir(parents=True)
    shutil.copy(SITES_DIR / f"{SITE}.json", f / "weather" / "my_site.json")
    (f / "gram.csv").write_text(PROFILE_CSV)
    shutil.copy(SITES_DIR / f"{SITE}.json", tmp_path / "server_secret.json")
    (f / "escape.json").symlink_to(tmp_path / "server_secret.json")
    return f


def _refusal(options: dict, folder: Path) -> WeatherOptionError:
    with pytest.raises(WeatherOptionError) as info:
        weather_source(options, confine_to=folder)
    return info.value


@pytest.mark.parametrize(
    "name",
    [
        "/etc/passwd",
        "/dev/zero",
        "../server_secret.json",
        "weather/../../server_secret.json",
        "escape.json",  # a symlink leading out of the folder
        "no_such_site",
        "weather",  # a directory inside the folder
    ],
)
def test_a_site_outside_the_campaign_files_is_refused_naming_the_option(
    name: str, folder: Path
) -> None:
    err = _refusal({"site": name}, folder)
    assert err.option == "site"
    assert str(err).startswith(f"weather.site: {name!r} is not a shipped site (shipped: {SITE}")
    assert str(err).endswith("nor a file uploaded with the vehicle")


def test_the_refusal_does_not_reveal_whether_a_server_path_exists(folder: Path) -> None:
    real = str(folder.parent / "server_secret.json")  # exists
    fake = str(folder.parent / "server_absent.json")  # does not
    a = str(_refusal({"site": real}, folder)).replace(real, "X")
    b = str(_refusal({"site": fake}, folder)).replace(fake, "X")
    assert a == b
    c = str(_refusal({"profiles": [real]}, folder)).replace(real, "X")
    d = str(_refusal({"profiles": [fake]}, folder)).replace(fake, "X")
    assert c == d and "uploaded with the vehicle" in c


def test_shipped_site_names_and_uploaded_files_are_read(folder: Path) -> None:
    shipped, _ = weather_source({"site": SITE}, confine_to=folder)
    uploaded, _ = weather_source({"site": "weather/my_site.json"}, confine_to=folder)
    assert isinstance(shipped, Climatology) and isinstance(uploaded, Climatology)
    assert uploaded.name == shipped.name
    db, _ = weather_source({"profiles": ["gram.csv"]}, confine_to=folder)
    assert isinstance(db, ProfileDatabase) and len(db) == 1
    default, _ = weather_source({}, latitude_deg=32.99, longitude_deg=-106.97, confine_to=folder)
    assert default.name == shipped.name


@pytest.mark.parametrize("name", ["/etc/passwd", "../gram.csv", "escape.json", "missing.csv"])
def test_profiles_outside_the_campaign_files_are_refused(name: str, folder: Path) -> None:
    err = _refusal({"profiles": ["gram.csv", name]}, folder)
    assert err.option == "profiles"
    assert str(err) == f"weather.profiles: {name!r} is not a file uploaded with the vehicle"


def test_profiles_and_site_must_be_strings(folder: Path) -> None:
    assert _refusal({"profiles": [{"a": 1}]}, folder).option == "profiles"
    assert _refusal({"site": 3}, folder).option == "site"


def test_without_confinement_a_users_own_absolute_path_is_read(folder: Path) -> None:
    own = folder / "weather" / "my_site.json"
    src, _ = weather_source({"site": str(own)})
    assert isinstance(src, Climatology)


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_without_confinement_a_device_is_still_refused() -> None:
    with pytest.raises(ValueError, match="not a regular file"):
        weather_source({"site": "/dev/zero"})
    with pytest.raises(ValueError, match="not a regular file"):
        weather_source({"profiles": ["/dev/zero"]})


def test_the_service_flight_confines_weather_to_the_vehicle_folder(vehicle_dir: Path) -> None:
    """``run_flight(..., confine_files=True)`` (what a worker calls) refuses a site outside the
    campaign's folder as a recorded run error, and flies a shipped one."""
    from karman_testlib import BASE_VEHICLE

    from sim_core.montecarlo import run_flight

    spec = {"dispersions": [], "weather": {"site": "/etc/passwd"}}
    out = run_flight(BASE_VEHICLE, str(vehicle_dir), spec, 1, 1, confine_files=True)
    assert not out.outcome and "sim_error" in out.reasons
    assert "weather.site: '/etc/passwd' is not a shipped site" in out.status
    spec["weather"] = {"site": SITE}
    assert run_flight(BASE_VEHICLE, str(vehicle_dir), spec, 1, 1, confine_files=True).summary
