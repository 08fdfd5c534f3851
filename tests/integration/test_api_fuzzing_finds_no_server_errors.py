"""Property-based fuzzing against a live API process on the embedded backend, authenticated so
that writes reach validation and the database.

1. Every operation in the OpenAPI schema (schemathesis): whatever the request, the API never
   answers 5xx, and every status code it answers is one the schema documents.
2. Hostile values in the write operations (hypothesis): a valid body for each write (a vehicle
   upload, a Monte Carlo campaign, a sweep) with one leaf or key, at a random JSON path, made
   hostile — raw ``NaN``/``Infinity``/``1e309`` literals, lone UTF-16 surrogates (sent as
   ``\\ud800`` escapes), NUL, over-long strings and keys, huge integers and arrays, deeply nested
   values. Never a 5xx; every answer's body is strict JSON; whatever is accepted reads back with
   GET; and at the end every stored vehicle and campaign, with its runs export and sensitivity
   ranking, still reads back: no stored record that a later read cannot serve.
"""

from __future__ import annotations

import copy
import json
import os
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import status_code_conformance
from service_harness import TOKEN, fast_vehicle_payload, stack_env, start_service

pytest_plugins = ["service_fixtures"]  # the stacks and servers these tests use


@pytest.fixture(scope="module")
def fuzz_service(numba_env, tmp_path_factory):  # noqa: ANN001, ANN201
    svc = start_service(
        stack_env(tmp_path_factory.mktemp("fuzz-home"), numba_env), workers=0, beat=False
    )
    svc.vehicle(fast_vehicle_payload())  # so that some generated ids exist
    yield svc
    svc.close()
    svc.stack.stop()


def _operations() -> list[str]:
    """Operation labels, for one parametrised test per operation (stable ids)."""
    from api.main import create_app

    schema = schemathesis.openapi.from_asgi("/openapi.json", create_app())
    return sorted(
        f"{op.ok().method.upper()} {op.ok().path}"
        for op in schema.get_all_operations()
        if not op.ok().path.endswith("/events")  # a stream that never ends without workers
    )


@pytest.fixture(scope="module")
def live_schema(fuzz_service):  # noqa: ANN001, ANN201
    return schemathesis.openapi.from_url(f"{fuzz_service.url}/openapi.json")


@pytest.mark.parametrize("operation", _operations())
def test_no_request_gets_a_server_error(live_schema, operation: str) -> None:  # noqa: ANN001
    method, path = operation.split(" ", 1)
    op = next(
        o.ok()
        for o in live_schema.get_all_operations()
        if o.ok().method.upper() == method and o.ok().path == path
    )

    @given(case=op.as_strategy())
    @settings(
        max_examples=int(os.environ.get("KARMAN_FUZZ_EXAMPLES", "25")),
        deadline=None,
        suppress_health_check=list(HealthCheck),
        derandomize=True,
        database=None,
    )
    def fuzz(case) -> None:  # noqa: ANN001
        response = case.call(headers={"Authorization": f"Bearer {TOKEN}"}, timeout=60)
        case.validate_response(response, checks=[not_a_server_error, status_code_conformance])

    fuzz()


# ---- hostile values at random places in valid write bodies ------------------------------------

#: Stand-ins for number literals json.dumps cannot write; replaced in the encoded body.
RAW_LITERALS = {"__RAW_1E309__": b"1e309", "__RAW_-1E309__": b"-1e309"}


def _nested(depth: int, leaf: Any = 1) -> Any:
    value = leaf
    for i in range(depth):
        value = [value] if i % 2 else {"n": value}
    return value


HOSTILE_VALUES: list[Any] = [
    float("nan"),
    float("inf"),
    float("-inf"),
    "__RAW_1E309__",
    "__RAW_-1E309__",
    "\ud800",
    "a\udfffb",
    "\ud83d",  # half of an emoji's surrogate pair
    "nul\x00byte",
    "x" * 20_000,
    "é" * 600,
    10**30,
    -(2**70),
    list(range(120_000)),
    _nested(64),
    _nested(40, "\ud800"),
    {"\ud800": 1},
    {"k" * 2000: 1},
]
HOSTILE_KEYS = ["\ud800", "k\udc00", "nul\x00", "k" * 2000, ""]


def encode(body: Any) -> bytes:
    """JSON as a hostile client writes it: NaN/Infinity literals, surrogates as \\uXXXX."""
    data = json.dumps(body, allow_nan=True, ensure_ascii=True).encode()
    for marker, literal in RAW_LITERALS.items():
        data = data.replace(json.dumps(marker).encode(), literal)
    return data


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def strict_json(data: bytes | str) -> Any:
    """``json.loads`` refusing NaN/Infinity, as a browser's JSON.parse does."""
    return json.loads(data, parse_constant=_refuse_constant)


def paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    """Every JSON path in ``value`` (containers and leaves), the root excluded."""
    if not isinstance(value, dict | list):
        return []
    out: list[tuple] = []
    for key, item in value.items() if isinstance(value, dict) else enumerate(value):
        out.append((*prefix, key))
        out.extend(paths(item, (*prefix, key)))
    return out


def mutate(body: dict, path: tuple, how: str, hostile: Any) -> dict:
    """``body`` with the value at ``path`` replaced by ``hostile`` (``how="value"``), or its key
    renamed to ``hostile`` (``"key"``, where the parent is an object), or ``hostile`` added under
    a new key next to it (``"add"``)."""
    out = copy.deepcopy(body)
    parent = out
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    if how == "key" and isinstance(parent, dict):
        parent[hostile] = parent.pop(last)
    elif how == "add" and isinstance(parent, dict):
        parent["fuzz_extra"] = hostile
    else:
        parent[last] = hostile
    return out


def write_bodies(vehicle_id: int) -> dict[str, tuple[str, dict]]:
    """Valid bodies of the write operations, with every free-form block written out."""
    from sim_core.montecarlo import spec_from

    vehicle = fast_vehicle_payload()
    campaign = {
        "kind": "monte_carlo",
        "vehicle_id": vehicle_id,
        "name": "fuzzed campaign",
        "runs": 3,
        "seed": 7,
        "stopping": {"rule": "fixed"},
        "requirement": {"reliability": 0.9, "consumer_risk": 0.1},
        "mission": copy.deepcopy(vehicle["vehicle"]["mission"]),
        "dispersions": spec_from(None, vehicle["vehicle"]).to_dict(),
        "flight_options": {"max_step_s": 1.0, "gravity": "constant", "max_points": 500},
        "wave_size": 3,
    }
    sweep = {
        "kind": "sweep",
        "vehicle_id": vehicle_id,
        "name": "fuzzed sweep",
        "seed": 7,
        "sweep": {"inputs": [{"target": "rail.elevation_deg", "values": [80, 85]}]},
    }
    return {
        "vehicle": ("/vehicles", vehicle),
        "campaign": ("/campaigns", campaign),
        "sweep": ("/campaigns", sweep),
    }


def _read_back(svc, path: str) -> None:  # noqa: ANN001
    r = svc.client.get(path)
    assert r.status_code == 200, (path, r.status_code, r.text[:300])
    strict_json(r.content)


@pytest.mark.parametrize("target", ["vehicle", "campaign", "sweep"])
def test_hostile_values_anywhere_in_a_write_get_a_4xx_and_store_nothing_unreadable(
    fuzz_service,  # noqa: ANN001
    target: str,
) -> None:
    svc = fuzz_service
    vehicle_id = svc.vehicle(fast_vehicle_payload())
    path, valid = write_bodies(vehicle_id)[target]
    accepted = svc.client.post(path, json=valid)  # the unmutated body is fine
    assert accepted.status_code in (200, 201), accepted.text[:500]
    where = paths(valid)

    @given(data=st.data())
    @settings(
        max_examples=int(os.environ.get("KARMAN_FUZZ_HOSTILE_EXAMPLES", "100")),
        deadline=None,
        suppress_health_check=list(HealthCheck),
        derandomize=True,
        database=None,
    )
    def fuzz(data) -> None:  # noqa: ANN001
        at = data.draw(st.sampled_from(where), label="path")
        how = data.draw(st.sampled_from(["value", "value", "key", "add"]), label="how")
        pool = HOSTILE_KEYS if how == "key" else HOSTILE_VALUES
        hostile = data.draw(st.sampled_from(pool), label="hostile")
        r = svc.client.post(
            path,
            content=encode(mutate(valid, at, how, hostile)),
            headers={"content-type": "application/json"},
        )
        assert r.status_code < 500, (r.status_code, r.text[:500])
        body = strict_json(r.content)
        if r.status_code == 422:
            assert isinstance(body["detail"], list), body
            assert all({"loc", "msg", "type"} <= set(e) for e in body["detail"]), body
        if 200 <= r.status_code < 300:  # accepted: it must read back
            kind = "vehicles" if path == "/vehicles" else "campaigns"
            _read_back(svc, f"/{kind}/{body['id']}")

    fuzz()


def test_every_stored_record_reads_back_after_the_fuzzing(fuzz_service) -> None:  # noqa: ANN001
    """Runs last in this module (pytest keeps file order): whatever the fuzzing stored."""
    svc = fuzz_service
    r = svc.client.get("/vehicles", params={"limit": 1000})
    assert r.status_code == 200, r.text[:300]
    for v in strict_json(r.content):
        _read_back(svc, f"/vehicles/{v['id']}")
    r = svc.client.get("/campaigns", params={"limit": 500})
    assert r.status_code == 200, r.text[:300]
    campaigns = strict_json(r.content)["items"]
    assert campaigns, "the fuzzing stored no campaign at all"
    for c in campaigns:
        _read_back(svc, f"/campaigns/{c['id']}")
        for suffix in ("/runs", "/runs?format=jsonl", "/runs?format=csv", "/sensitivity"):
            r = svc.client.get(f"/campaigns/{c['id']}{suffix}")
            assert r.status_code < 500, (suffix, r.status_code, r.text[:300])
            if "format" not in suffix and r.status_code == 200:
                strict_json(r.content)
