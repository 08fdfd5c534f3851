"""Hostile input against the real stacks, on both backends: non-finite numbers and lone UTF-16
surrogates are 422 with a strict-JSON body and store nothing (every stored vehicle and campaign
still reads back), a chunked body over the limit is 413, and identical vehicle uploads racing each
other all get the one stored vehicle."""

from __future__ import annotations

import json
import threading
import uuid
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import pytest
from service_harness import fast_vehicle_payload

pytest_plugins = ["service_fixtures"]  # the stacks and servers these tests use


@pytest.fixture(params=["sqlite_service", "pg_service"], ids=["sqlite", "postgres"])
def service(request):  # noqa: ANN001, ANN201
    return request.getfixturevalue(request.param)


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def strict_json(text: str | bytes) -> Any:
    return json.loads(text, parse_constant=_refuse_constant)


def send(svc, path: str, body: Any):  # noqa: ANN001, ANN201
    """POST ``body`` as a hostile client writes it: NaN/Infinity literals, \\ud800 escapes."""
    data = json.dumps(body, allow_nan=True, ensure_ascii=True).encode()
    return svc.client.post(path, content=data, headers={"content-type": "application/json"})


def assert_422(r) -> list[dict]:  # noqa: ANN001
    assert r.status_code == 422, (r.status_code, r.text[:400])
    detail = strict_json(r.content)["detail"]
    assert detail and all({"loc", "msg", "type"} <= set(e) for e in detail), detail
    return detail


def everything_reads_back(svc) -> tuple[int, int]:  # noqa: ANN001
    """Every stored vehicle and campaign answers 200 with strict JSON; so do a campaign's runs
    export and its sensitivity ranking (or a 4xx); (vehicles, campaigns)."""
    vehicles = strict_json(svc.client.get("/vehicles", params={"limit": 1000}).content)
    for v in vehicles:
        r = svc.client.get(f"/vehicles/{v['id']}")
        assert r.status_code == 200, r.text[:300]
        strict_json(r.content)
    r = svc.client.get("/campaigns", params={"limit": 500})
    assert r.status_code == 200, r.text[:300]
    campaigns = strict_json(r.content)["items"]
    for c in campaigns:
        r = svc.client.get(f"/campaigns/{c['id']}")
        assert r.status_code == 200, r.text[:300]
        strict_json(r.content)
        for path in (
            f"/campaigns/{c['id']}/runs?format=jsonl",
            f"/campaigns/{c['id']}/sensitivity",
        ):
            r = svc.client.get(path)
            assert r.status_code < 500, (path, r.text[:300])
    return len(vehicles), len(campaigns)


NAN, INF = float("nan"), float("inf")


def test_non_finite_numbers_are_422_with_a_strict_json_body(service) -> None:  # noqa: ANN001
    vid = service.vehicle()
    before = everything_reads_back(service)
    for body in (
        {"vehicle_id": vid, "runs": NAN},
        {"vehicle_id": vid, "stopping": {"rule": "sequential", "producer_risk": INF}},
        {"vehicle_id": vid, "requirement": {"reliability": -INF}},
        {"vehicle_id": vid, "dispersions": {"thrust_scale": NAN}},
        {"vehicle_id": vid, "mission": {"min_apogee_m": INF}},
    ):
        assert_422(send(service, "/campaigns", body))
    payload = fast_vehicle_payload()
    payload["vehicle"]["rail"]["length"] = NAN
    assert_422(send(service, "/vehicles", payload))
    assert everything_reads_back(service) == before


def test_lone_surrogates_are_422_and_nothing_is_stored(service) -> None:  # noqa: ANN001
    vid = service.vehicle()
    before = everything_reads_back(service)
    bad = "x\ud800"
    for body in (
        {"vehicle_id": vid, "name": bad},
        {"vehicle_id": vid, "mission": {bad: 1}},
        {"vehicle_id": vid, "dispersions": {"thrust_scale": bad}},
        {"vehicle_id": vid, "flight_options": {bad: 1.0}},
    ):
        assert_422(send(service, "/campaigns", body))
    for change in (
        lambda p: p["vehicle"].update(name=bad),
        lambda p: p.update(source=bad),
        lambda p: p["files"].update({"cd.csv": bad}),
        lambda p: p["vehicle"]["components"][0].update(name=bad),
    ):
        payload = fast_vehicle_payload()
        change(payload)
        assert_422(send(service, "/vehicles", payload))
    assert everything_reads_back(service) == before


def test_a_chunked_body_over_the_limit_is_413(service) -> None:  # noqa: ANN001
    def chunks():  # no Content-Length: Transfer-Encoding chunked
        yield b'{"vehicle": {"name": "'
        for _ in range(70):
            yield b"x" * 65536  # 4.5 MB, over the default 4 MB limit
        yield b'"}}'

    r = service.client.post(
        "/vehicles", content=chunks(), headers={"content-type": "application/json"}
    )
    assert r.status_code == 413, r.text[:300]
    assert "larger than" in strict_json(r.content)["detail"]


def test_ten_simultaneous_identical_uploads_all_get_the_same_vehicle(service) -> None:  # noqa: ANN001
    for _ in range(3):  # a few rounds: one race may happen to serialise by itself
        payload = fast_vehicle_payload(name=f"race {uuid.uuid4().hex[:8]}")  # new content
        start = threading.Barrier(10)

        def upload(_: int, payload=payload, start=start):  # noqa: ANN001, ANN202
            start.wait()
            return service.client.post("/vehicles", json=payload)

        with ThreadPoolExecutor(10) as pool:
            answers = list(pool.map(upload, range(10)))
        codes = sorted(r.status_code for r in answers)
        assert codes == [200] * 9 + [201], [(r.status_code, r.text[:200]) for r in answers]
        assert len({r.json()["id"] for r in answers}) == 1
