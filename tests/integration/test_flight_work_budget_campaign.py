"""No request can hang a worker: flight options that once froze every worker (``max_step_s`` 0
or negative) are refused with a 422 naming the field, and a campaign whose flights cannot finish
within the flight core's work budget ends within seconds with every run an ``error`` run whose
reason says so, while a campaign flying beside it completes normally."""

from __future__ import annotations

import time

import pytest

pytest_plugins = ["service_fixtures"]  # the stacks and servers these tests use


@pytest.fixture(params=["sqlite_service", "pg_service"])
def svc(request):  # noqa: ANN001, ANN201
    return request.getfixturevalue(request.param)


@pytest.mark.parametrize("value", [0, -1, 1e-12])
def test_a_step_that_cannot_advance_is_refused_naming_the_field(svc, value) -> None:  # noqa: ANN001
    vehicle_id = svc.vehicle()
    before = svc.client.get("/campaigns", params={"limit": 500}).json()["items"]
    r = svc.client.post(
        "/campaigns",
        json={"vehicle_id": vehicle_id, "runs": 2, "flight_options": {"max_step_s": value}},
    )
    assert r.status_code == 422, r.text
    locs = [e["loc"] for e in r.json()["detail"]]
    # a positive step below the minimum step is named by the pair's other half as well
    named = {"max_step_s"} if value <= 0 else {"max_step_s", "min_step_s"}
    assert any(loc[:2] == ["body", "flight_options"] and loc[2] in named for loc in locs), locs
    after = svc.client.get("/campaigns", params={"limit": 500}).json()["items"]
    assert len(after) == len(before)  # nothing stored


def test_a_campaign_over_its_work_budget_ends_in_error_runs_and_others_keep_flying(svc) -> None:  # noqa: ANN001
    starved = svc.campaign(runs=40, seed=41, flight_options={"max_steps": 30})
    normal = svc.campaign(runs=60, seed=42)
    t0 = time.monotonic()
    final = svc.wait(starved["id"], timeout=120)
    took = time.monotonic() - t0
    assert final["status"] == "completed"
    assert final["counts"]["error"] == 40 and final["counts"]["done"] == 0
    runs = svc.runs(starved["id"])
    assert all(r["status"] == "error" and r["outcome"] == "failure" for r in runs)
    assert all("work budget exhausted at t = " in (r["error"] or "") for r in runs)
    assert all("sim_error" in r["reasons"] for r in runs)
    other = svc.wait(normal["id"], timeout=240)
    assert other["status"] == "completed"
    assert other["counts"]["done"] + other["counts"]["error"] == 60
    assert other["counts"]["done"] >= 55  # the neighbour's flights really flew
    print(f"starved campaign of 40 runs finished in {took:.1f} s")
