"""Cancel means stop, on both backends: the cancel's answer already has the final counts (queued
and flying runs ``cancelled``, finished ones kept), nothing of the campaign flies or is counted
afterwards, it lists as cancelled, and cancelling a finished campaign answers 409."""

from __future__ import annotations

import time

import pytest

pytest_plugins = ["service_fixtures"]  # the stacks and servers these tests use

FINAL = ("queued", "running", "done", "error", "cancelled", "success", "failure", "total")


@pytest.fixture(params=["sqlite_service", "pg_service"])
def svc(request):  # noqa: ANN001, ANN201
    return request.getfixturevalue(request.param)


def test_a_cancelled_campaign_s_counts_are_final_at_the_cancel(svc) -> None:  # noqa: ANN001
    c = svc.campaign(runs=3000, seed=31, flight_options={"max_step_s": 0.02})
    svc.wait(c["id"], until=lambda s: s["counts"]["done"] >= 10)
    r = svc.client.post(f"/campaigns/{c['id']}/cancel")
    assert r.status_code == 202, r.text
    answer = r.json()
    assert answer["status"] == "cancelled" and answer["cancel_requested"] is True
    counts = answer["counts"]
    assert counts["queued"] == 0 and counts["running"] == 0
    assert counts["done"] >= 10 and counts["cancelled"] > 0
    assert counts["done"] + counts["error"] + counts["cancelled"] == counts["total"]
    time.sleep(4)  # workers were mid-chunk: give them time to write whatever they would
    later = svc.get(c["id"])
    assert later["status"] == "cancelled"
    assert {k: later["counts"][k] for k in FINAL} == {k: counts[k] for k in FINAL}
    statuses = {row[2] for row in svc.db_rows(c["id"])}
    assert statuses <= {"done", "error", "cancelled"}
    listed = svc.client.get("/campaigns", params={"status": "running"}).json()["items"]
    assert c["id"] not in [item["id"] for item in listed]


def test_cancelling_a_finished_campaign_answers_409(svc) -> None:  # noqa: ANN001
    c = svc.campaign(runs=5, seed=32)
    assert svc.wait(c["id"])["status"] == "completed"
    r = svc.client.post(f"/campaigns/{c['id']}/cancel")
    assert r.status_code == 409
    assert "completed" in r.json()["detail"]
    assert svc.get(c["id"])["status"] == "completed"
