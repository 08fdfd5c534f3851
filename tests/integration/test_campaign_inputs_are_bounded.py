"""Campaign inputs are bounded on both backends: weather options that name server files
(``/etc/passwd``, ``/dev/zero``, ``../../etc/passwd``) and meaningless numbers (a mission apogee
or a dispersion sigma of ``1e309``, sent as raw JSON text: Python reads it as Infinity) get the
same 422 on SQLite and Postgres, naming the field, without telling whether a server path exists,
and nothing is stored. A climatology uploaded with the vehicle is what a campaign may name
instead, and the workers fly it from the campaign's own files."""

from __future__ import annotations

import json
from typing import Any

from service_harness import Service, fast_vehicle_payload

pytest_plugins = ["service_fixtures"]  # the stacks and servers these tests use

SITE = "spaceport_america_december"
WEATHER_LOC = ["body", "dispersions", "weather"]


def _body(vehicle_id: int, **fields: Any) -> dict[str, Any]:
    return {"vehicle_id": vehicle_id, "runs": 3, "seed": 5, **fields}


def _weather(site: str) -> dict[str, Any]:
    return {"dispersions": {"dispersions": [], "weather": {"site": site}}}


SIGMA = {"dispersions": [{"target": "aero.cd_scale", "sigma": "__NUMBER__"}], "weather": None}

# (label, request fields, raw number replacing "__NUMBER__" or None, expected loc or words)
CASES = [
    ("site /etc/passwd", _weather("/etc/passwd"), None, [*WEATHER_LOC, "site"]),
    ("site /dev/zero", _weather("/dev/zero"), None, [*WEATHER_LOC, "site"]),
    ("site ../../etc/passwd", _weather("../../etc/passwd"), None, [*WEATHER_LOC, "site"]),
    (
        "profiles /etc/passwd",
        {"dispersions": {"weather": {"profiles": ["/etc/passwd"]}}},
        None,
        [*WEATHER_LOC, "profiles"],
    ),
    ("mission apogee 1e309", {"mission": {"min_apogee_m": "__NUMBER__"}}, "1e309", "min_apogee_m"),
    ("dispersion sigma 1e309", {"dispersions": SIGMA}, "1e309", "sigma"),
    (
        "reliability 1e-320",
        {"mission": {"min_apogee_m": 1000, "reliability": 1e-320}},
        None,
        ["body", "mission", "reliability"],
    ),
]


def _post(svc: Service, fields: dict[str, Any], number: str | None, vid: int):  # noqa: ANN202
    text = json.dumps(_body(vid, **fields))
    if number is not None:
        text = text.replace('"__NUMBER__"', number)
    return svc.client.post(
        "/campaigns", content=text.encode(), headers={"Content-Type": "application/json"}
    )


def _campaign_ids(svc: Service) -> list[int]:
    r = svc.client.get("/campaigns", params={"limit": 500})
    r.raise_for_status()
    return [c["id"] for c in r.json()["items"]]


def test_bad_inputs_get_the_same_field_level_422_on_both_backends_and_store_nothing(
    sqlite_service: Service,
    pg_service: Service,
) -> None:
    services = {"sqlite": sqlite_service, "postgres": pg_service}
    vids = {name: svc.vehicle() for name, svc in services.items()}
    before = {name: _campaign_ids(svc) for name, svc in services.items()}
    for label, fields, number, expected in CASES:
        answers = {}
        for name, svc in services.items():
            r = _post(svc, fields, number, vids[name])
            assert r.status_code == 422, f"{label} on {name}: {r.status_code} {r.text}"
            detail = r.json()["detail"]
            assert isinstance(detail, list) and detail, f"{label} on {name}: {r.text}"
            if isinstance(expected, list):
                assert [e["loc"] for e in detail] == [expected], f"{label} on {name}: {r.text}"
            else:
                assert expected in r.text, f"{label} on {name}: {r.text}"
            answers[name] = [(e["loc"], e["msg"]) for e in detail]
        assert answers["sqlite"] == answers["postgres"], label
    for name, svc in services.items():
        assert _campaign_ids(svc) == before[name], f"a campaign was stored on {name}"


def test_the_refusal_of_a_server_path_does_not_tell_whether_it_exists(
    sqlite_service: Service,
) -> None:
    svc = sqlite_service
    vid = svc.vehicle()
    messages = []
    for path in ("/etc/passwd", "/etc/no-such-karman-file"):
        r = _post(svc, _weather(path), None, vid)
        assert r.status_code == 422, r.text
        (e,) = r.json()["detail"]
        assert e["loc"] == [*WEATHER_LOC, "site"]
        assert "is not a shipped site" in e["msg"] and "uploaded with the vehicle" in e["msg"]
        messages.append(e["msg"].replace(path, "X"))
    assert messages[0] == messages[1]


def test_a_climatology_uploaded_with_the_vehicle_is_flown_from_the_campaigns_files(
    sqlite_service: Service,
) -> None:
    from sim_core.atmosphere.climatology import SITES_DIR

    svc = sqlite_service
    payload = fast_vehicle_payload()
    payload["files"]["weather/site.json"] = (SITES_DIR / f"{SITE}.json").read_text()
    r = svc.client.post("/vehicles", json=payload)
    assert r.status_code in (200, 201), r.text
    assert "weather/site.json" in r.json()["files"]
    vid = r.json()["id"]
    c = svc.campaign(vehicle_id=vid, runs=3, seed=11, **_weather("weather/site.json"))
    final = svc.wait(c["id"], timeout=120)
    assert final["status"] == "completed", final
    runs = svc.runs(c["id"])
    assert len(runs) == 3 and all(run["status"] == "done" for run in runs), runs
    assert all(run["inputs"]["weather_seed"] is not None for run in runs if run["index"] > 0)
