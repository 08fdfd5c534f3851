"""The API in-process (FastAPI's TestClient) on a temporary SQLite database: hostile input —
non-finite numbers, lone UTF-16 surrogates, huge or deeply nested values, over-long paths, chunked
bodies over the limit — gets a 4xx whose body is strict JSON, never a 500 and never a stored row
that a later read cannot serve; every status code the API answers is in its OpenAPI document."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from fastapi.testclient import TestClient

from db.settings import get_settings

REPO = Path(__file__).resolve().parents[3]
TOKEN = "unit-test-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
CD_CSV = "Mach,Cd\n0,0.45\n0.8,0.47\n1.0,0.60\n1.2,0.55\n2,0.45\n5,0.30\n"


def vehicle_payload() -> dict[str, Any]:
    """``POST /vehicles`` body: hpr-example with a tabulated drag curve."""
    data = json.loads((REPO / "vehicles" / "hpr-example.json").read_text())
    data["aerodynamics"] = {"model": "tables", "cd_power_off": "cd.csv"}
    motor = data["motor"]["file"]
    files = {"cd.csv": CD_CSV, motor: (REPO / "vehicles" / motor).read_text()}
    return {"vehicle": data, "files": files, "source": "unit tests"}


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def strict_json(text: str | bytes) -> Any:
    """``json.loads`` that refuses NaN/Infinity (as browsers' JSON.parse does)."""
    return json.loads(text, parse_constant=_no_constants)


def raw(value: Any) -> bytes:
    """JSON as a hostile client writes it: NaN/Infinity allowed, surrogates as \\ud800 escapes."""
    return json.dumps(value, allow_nan=True, ensure_ascii=True).encode()


@pytest.fixture(scope="module")
def clients(tmp_path_factory):  # noqa: ANN201
    """(client with the token, anonymous client) on a fresh SQLite database."""
    home = tmp_path_factory.mktemp("karman-home")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("KARMAN_HOME", str(home))
        mp.setenv("KARMAN_API_TOKEN", TOKEN)
        for name in ("KARMAN_DATABASE_URL", "KARMAN_BROKER_URL", "KARMAN_READS_REQUIRE_TOKEN"):
            mp.delenv(name, raising=False)
        get_settings.cache_clear()
        from db.migrate import upgrade

        upgrade()
        import api.campaigns
        from api.main import create_app

        mp.setattr(api.campaigns, "send_advance", lambda campaign_id: None)  # no broker here
        app = create_app()
        with (
            TestClient(app, raise_server_exceptions=False, headers=AUTH) as client,
            TestClient(app, raise_server_exceptions=False) as anonymous,
        ):
            yield client, anonymous
    from db.session import get_engine

    get_engine().dispose()
    get_settings.cache_clear()


@pytest.fixture(scope="module")
def client(clients) -> TestClient:  # noqa: ANN001
    return clients[0]


@pytest.fixture(scope="module")
def vehicle_id(client: TestClient) -> int:
    r = client.post("/vehicles", json=vehicle_payload())
    assert r.status_code in (200, 201), r.text
    return r.json()["id"]


def post(client: TestClient, path: str, body: Any):  # noqa: ANN201
    return client.post(path, content=raw(body), headers={"content-type": "application/json"})


def assert_field_errors(r) -> list[dict]:  # noqa: ANN001
    """A 422 whose body is strict JSON with detail = [{loc, msg, type}, ...]."""
    assert r.status_code == 422, (r.status_code, r.text[:500])
    detail = strict_json(r.content)["detail"]
    assert isinstance(detail, list) and detail
    for entry in detail:
        assert isinstance(entry["loc"], list) and all(
            isinstance(p, str | int) for p in entry["loc"]
        )
        assert isinstance(entry["msg"], str) and isinstance(entry["type"], str)
        assert set(entry) <= {"loc", "msg", "type", "field", "input"}
    return detail


def stored_everything_is_readable(client: TestClient) -> tuple[int, int]:
    """GET every stored vehicle and campaign (200, strict JSON); (vehicles, campaigns)."""
    r = client.get("/vehicles", params={"limit": 1000})
    assert r.status_code == 200, r.text[:300]
    vehicles = strict_json(r.content)
    for v in vehicles:
        one = client.get(f"/vehicles/{v['id']}")
        assert one.status_code == 200, one.text[:300]
        strict_json(one.content)
    r = client.get("/campaigns", params={"limit": 500})
    assert r.status_code == 200, r.text[:300]
    campaigns = strict_json(r.content)["items"]
    for c in campaigns:
        for path in (f"/campaigns/{c['id']}", f"/campaigns/{c['id']}/runs?format=jsonl"):
            one = client.get(path)
            assert one.status_code == 200, (path, one.text[:300])
    return len(vehicles), len(campaigns)


def with_leaf(body: dict, path: list, value: Any) -> dict:
    out = copy.deepcopy(body)
    node = out
    for key in path[:-1]:
        node = node[key] if isinstance(node, list) else node.setdefault(key, {})
    node[path[-1]] = value
    return out


HOSTILE_NUMBERS = [math.nan, math.inf, -math.inf]
CAMPAIGN_PATHS = [
    ["runs"],
    ["seed"],
    ["stopping"],
    ["stopping", "producer_risk"],
    ["requirement", "reliability"],
    ["mission", "min_apogee_m"],
    ["dispersions", "thrust_scale"],
    ["flight_options", "max_step_s"],
    ["wave_size"],
]
VEHICLE_PATHS = [
    ["vehicle", "rail", "length"],
    ["vehicle", "name"],
    ["vehicle", "motor", "position"],
    ["vehicle", "not_a_field"],
    ["source"],
    ["files", "cd.csv"],
]


def _campaign_body(vehicle_id: int) -> dict:
    return {
        "vehicle_id": vehicle_id,
        "runs": 5,
        "stopping": {"rule": "fixed"},
        "requirement": {"reliability": 0.9, "consumer_risk": 0.1},
        "mission": {},
        "dispersions": {},
        "flight_options": {},
    }


@pytest.mark.parametrize("number", HOSTILE_NUMBERS, ids=["NaN", "Infinity", "-Infinity"])
@pytest.mark.parametrize("path", CAMPAIGN_PATHS, ids=".".join)
def test_non_finite_numbers_in_a_campaign_are_422_with_strict_json(
    client: TestClient, vehicle_id: int, path: list, number: float
) -> None:
    assert_field_errors(
        post(client, "/campaigns", with_leaf(_campaign_body(vehicle_id), path, number))
    )


@pytest.mark.parametrize("number", HOSTILE_NUMBERS, ids=["NaN", "Infinity", "-Infinity"])
@pytest.mark.parametrize("path", VEHICLE_PATHS, ids=".".join)
def test_non_finite_numbers_in_a_vehicle_are_422_with_strict_json(
    client: TestClient, path: list, number: float
) -> None:
    assert_field_errors(post(client, "/vehicles", with_leaf(vehicle_payload(), path, number)))


def test_1e309_is_refused_like_infinity(client: TestClient, vehicle_id: int) -> None:
    body = raw(_campaign_body(vehicle_id)).replace(b'"runs": 5', b'"runs": 1e309')
    r = client.post("/campaigns", content=body, headers={"content-type": "application/json"})
    detail = assert_field_errors(r)
    assert detail[0]["loc"] == ["body", "runs"]
    assert detail[0]["input"] == "Infinity"


SURROGATE = "\ud800"


@pytest.mark.parametrize(
    "path",
    [
        ["vehicle", "name"],
        ["vehicle", "components", 0, "name"],
        ["vehicle", "motor", "file"],
        ["vehicle", "x" + SURROGATE],
        ["source"],
        ["files", "cd.csv"],
        ["files", "extra" + SURROGATE + ".csv"],
    ],
    ids=str,
)
def test_a_lone_surrogate_in_a_vehicle_is_422_and_nothing_is_stored(
    client: TestClient, path: list
) -> None:
    before = stored_everything_is_readable(client)
    body = with_leaf(vehicle_payload(), path, f"a{SURROGATE}b")
    detail = assert_field_errors(post(client, "/vehicles", body))
    assert detail[0]["loc"][:2] == ["body", path[0]]
    assert stored_everything_is_readable(client) == before


@pytest.mark.parametrize(
    "path",
    [
        ["name"],
        ["mission", "name"],
        ["mission", "k" + SURROGATE],
        ["dispersions", "thrust_scale"],
        ["dispersions", "d" + SURROGATE],
        ["flight_options", "o" + SURROGATE],
        ["sweep", "grid"],
    ],
    ids=str,
)
def test_a_lone_surrogate_in_a_campaign_is_422_and_nothing_is_stored(
    client: TestClient, vehicle_id: int, path: list
) -> None:
    before = stored_everything_is_readable(client)
    body = with_leaf(_campaign_body(vehicle_id), path, f"a{SURROGATE}b")
    detail = assert_field_errors(post(client, "/campaigns", body))
    assert detail[0]["loc"][:2] == ["body", path[0]]
    assert stored_everything_is_readable(client) == before


def _nested(depth: int) -> Any:
    value: Any = 1
    for _ in range(depth):
        value = {"a": [value]}
    return value


@pytest.mark.parametrize(
    "where,value",
    [
        (["vehicle", "notes"], _nested(40)),
        (["vehicle", "notes"], list(range(150_000))),
        (["vehicle", "notes"], "x" * 20_000),
        (["vehicle", "notes"], 10**30),
        (["vehicle", "k" * 2000], 1),
        (["files", "cd.csv"], "x" * 4_100_000),
    ],
    ids=["deep", "many", "long-string", "huge-int", "long-key", "huge-file"],
)
def test_huge_and_deeply_nested_values_are_4xx_with_strict_json(
    client: TestClient, where: list, value: Any
) -> None:
    r = post(client, "/vehicles", with_leaf(vehicle_payload(), where, value))
    if r.status_code == 413:  # bigger than the body limit: refused before it is read
        strict_json(r.content)
        return
    detail = assert_field_errors(r)
    assert detail[0]["loc"][:2] == ["body", where[0]]


def test_huge_values_in_a_campaign_are_422(client: TestClient, vehicle_id: int) -> None:
    for path, value in [
        (["dispersions", "x"], _nested(40)),
        (["mission", "x"], "y" * 20_000),
        (["sweep", "x"], 10**30),
        (["runs"], 10**30),
    ]:
        assert_field_errors(
            post(client, "/campaigns", with_leaf(_campaign_body(vehicle_id), path, value))
        )


def test_an_over_long_motor_path_is_422_naming_the_field(client: TestClient) -> None:
    body = vehicle_payload()
    body["vehicle"]["motor"]["file"] = "a" * 5000
    detail = assert_field_errors(post(client, "/vehicles", body))
    assert detail[0]["loc"] == ["body", "vehicle", "motor", "file"]


def test_a_chunked_body_over_the_limit_is_413(client: TestClient) -> None:
    limit = get_settings().max_body_bytes

    def chunks():  # no Content-Length: sent chunked
        yield b'{"vehicle": {"name": "'
        for _ in range(limit // 65536 + 2):
            yield b"x" * 65536
        yield b'"}}'

    r = client.post("/vehicles", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413, r.text[:300]
    assert "larger than" in strict_json(r.content)["detail"]


def test_a_stopping_object_with_its_defaults_written_out_is_accepted(
    client: TestClient, vehicle_id: int
) -> None:
    from api.schemas import Stopping

    stopping = Stopping().model_dump()  # every field, rule "fixed"
    r = client.post("/campaigns", json={"vehicle_id": vehicle_id, "runs": 5, "stopping": stopping})
    assert r.status_code == 201, r.text
    changed = {**stopping, "batch_size": 9}
    r = client.post("/campaigns", json={"vehicle_id": vehicle_id, "runs": 5, "stopping": changed})
    assert assert_field_errors(r)[0]["loc"] == ["body", "stopping", "batch_size"]


def test_stored_nan_and_surrogates_are_served_as_strict_json(
    client: TestClient, vehicle_id: int
) -> None:
    """Rows written before the input checks (or by other code) still read back."""
    from db.models import Campaign, Run
    from db.session import session_scope

    with session_scope(write=True) as s:
        c = Campaign(
            name="old",
            kind="monte_carlo",
            vehicle_id=vehicle_id,
            config={"mission": {"note" + SURROGATE: SURROGATE}, "x": math.nan},
            seed=1,
            planned_runs=1,
            status="completed",
            sim_core_version="t",
            snapshot={"verdict": {"status": "qualified", "pf": math.nan}},
        )
        s.add(c)
        s.flush()
        s.add(
            Run(
                campaign_id=c.id,
                index=0,
                rerun_number=0,
                seed=1,
                status="done",
                attempts=1,
                inputs={"features": {"f" + SURROGATE: math.inf}},
                duration_s=math.nan,
            )
        )
        campaign_id = c.id
    r = client.get(f"/campaigns/{campaign_id}")
    assert r.status_code == 200, r.text[:300]
    body = strict_json(r.content)
    assert body["config"]["x"] is None
    assert body["config"]["mission"] == {"note\ufffd": "\ufffd"}
    for fmt in ("jsonl", "csv"):
        r = client.get(f"/campaigns/{campaign_id}/runs", params={"format": fmt})
        assert r.status_code == 200, r.text[:300]
        if fmt == "jsonl":
            [strict_json(line) for line in r.text.splitlines()]
    r = client.get(f"/campaigns/{campaign_id}/runs")
    assert r.status_code == 200 and strict_json(r.content)["total"] == 1
    with session_scope(write=True) as s:  # leave no odd rows for the other tests
        s.query(Run).filter(Run.campaign_id == campaign_id).delete()
        s.query(Campaign).filter(Campaign.id == campaign_id).delete()


def test_a_vehicle_whose_answer_fails_is_not_stored(client: TestClient, monkeypatch) -> None:  # noqa: ANN001
    import api.vehicles

    def broken(row, full=False):  # noqa: ANN001, ANN202
        raise RuntimeError("cannot build the answer")

    before = stored_everything_is_readable(client)
    monkeypatch.setattr(api.vehicles, "vehicle_out", broken)
    body = vehicle_payload()
    body["source"] = "a vehicle whose answer fails"
    r = client.post("/vehicles", json=body)
    assert r.status_code == 500
    monkeypatch.undo()
    assert stored_everything_is_readable(client) == before


def test_a_campaign_whose_answer_fails_is_not_stored(
    client: TestClient, vehicle_id: int, monkeypatch
) -> None:  # noqa: ANN001
    import api.campaigns

    def broken(session, c, live=True, full=False):  # noqa: ANN001, ANN202
        raise RuntimeError("cannot build the answer")

    before = stored_everything_is_readable(client)
    monkeypatch.setattr(api.campaigns, "campaign_out", broken)
    r = client.post("/campaigns", json={"vehicle_id": vehicle_id, "runs": 5})
    assert r.status_code == 500
    monkeypatch.undo()
    assert stored_everything_is_readable(client) == before


# ---- every status code is documented ---------------------------------------------------------


def test_every_error_answer_is_in_the_openapi_document(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    field_error = doc["components"]["schemas"]["FieldError"]
    assert {"loc", "msg", "type"} <= set(field_error["required"])
    for path, item in doc["paths"].items():
        for method, op in item.items():
            codes = set(op["responses"])
            where = f"{method.upper()} {path}"
            assert "503" in codes, where
            if "{" in path:
                assert "404" in codes, where
            if op.get("parameters") or op.get("requestBody"):
                schema = op["responses"]["422"]["content"]["application/json"]["schema"]
                assert schema == {"$ref": "#/components/schemas/ValidationErrorOut"}, where
            if op.get("requestBody"):
                assert {"400", "413"} <= codes, where
            if method == "post":
                assert {"401", "409"} <= codes, where
    assert "429" in doc["paths"]["/runs/{run_id}"]["get"]["responses"]
    assert "401" in doc["paths"]["/campaigns"]["get"]["responses"]  # reads_require_token


def test_a_422_from_a_handler_has_the_same_shape_as_pydantic_ones(client: TestClient) -> None:
    r = client.post("/campaigns", json={"vehicle_id": 2_000_000})  # no such vehicle: a handler
    assert assert_field_errors(r)[0]["loc"] == ["body", "vehicle_id"]
    r = client.get("/runs/0")  # pydantic
    assert assert_field_errors(r)[0]["loc"] == ["path", "run_id"]
    r = client.post(
        "/campaigns", content=b"{not json", headers={"content-type": "application/json"}
    )
    assert assert_field_errors(r)[0]["type"] == "json_invalid"


# ---- re-flights are rate-limited for clients without the token ---------------------------------


def test_re_flights_without_the_token_are_rate_limited_with_retry_after(
    clients, vehicle_id: int, monkeypatch
) -> None:  # noqa: ANN001
    import api.trajectory
    from api.runs import REFLY_LIMIT
    from db.models import Campaign, Run
    from db.session import session_scope

    client, anonymous = clients
    flown = []
    monkeypatch.setattr(
        api.trajectory, "refly", lambda run, max_points: flown.append(run.id) or {"status": "ok"}
    )
    with session_scope(write=True) as s:
        c = Campaign(
            kind="monte_carlo",
            vehicle_id=vehicle_id,
            config={},
            seed=1,
            planned_runs=1,
            status="completed",
            sim_core_version="t",
        )
        s.add(c)
        s.flush()
        run = Run(campaign_id=c.id, index=0, rerun_number=0, seed=1, status="done", attempts=1)
        s.add(run)
        s.flush()
        run_id, campaign_id = run.id, c.id
    REFLY_LIMIT.reset()
    answers = [anonymous.get(f"/runs/{run_id}", params={"trajectory": "true"}) for _ in range(10)]
    codes = [r.status_code for r in answers]
    assert codes[: int(REFLY_LIMIT.burst)] == [200] * int(REFLY_LIMIT.burst), codes
    assert codes[-1] == 429, codes
    limited = answers[-1]
    assert int(limited.headers["Retry-After"]) >= 1
    assert "API token" in strict_json(limited.content)["detail"]
    assert anonymous.get(f"/runs/{run_id}").status_code == 200  # plain reads are not limited
    for _ in range(10):  # with the token: not limited
        assert client.get(f"/runs/{run_id}", params={"trajectory": "true"}).status_code == 200
    assert len(flown) == int(REFLY_LIMIT.burst) + 10
    REFLY_LIMIT.reset()
    with session_scope(write=True) as s:
        s.query(Run).filter(Run.campaign_id == campaign_id).delete()
        s.query(Campaign).filter(Campaign.id == campaign_id).delete()


# ---- deployment ---------------------------------------------------------------------------------


def test_flower_is_published_on_loopback_only_and_takes_basic_auth_from_the_environment() -> None:
    compose = yaml.safe_load((REPO / "docker-compose.yml").read_text())
    flower = compose["services"]["flower"]
    assert flower["ports"] and all(p.startswith("127.0.0.1:") for p in flower["ports"])
    assert "FLOWER_BASIC_AUTH" in flower["environment"]
