"""The per-wave history rows of a fixed-N campaign: counts from the lowest-indexed finished runs,
and the consumer risk of each count against the binomial CDF computed here with scipy."""

from __future__ import annotations

from types import SimpleNamespace

from scipy import stats

from worker.snapshot import wave_snapshots

P_DESIGN = 0.05


def _rows(outcomes: str) -> list[SimpleNamespace]:
    """Finished runs in index order: ``s`` success, ``f`` failure, ``e`` error (a failure)."""
    return [
        SimpleNamespace(
            index=i + 1,
            status="error" if o == "e" else "done",
            outcome="success" if o == "s" else "failure",
            reasons=["sim_error"] if o == "e" else ([] if o == "s" else ["apogee_short"]),
            error="boom" if o == "e" else None,
        )
        for i, o in enumerate(outcomes)
    ]


def _campaign(planned_runs: int) -> SimpleNamespace:
    requirement = {"reliability": 1 - P_DESIGN, "consumer_risk": 0.1}
    return SimpleNamespace(config={"requirement": requirement}, planned_runs=planned_runs)


def test_each_wave_counts_only_the_lowest_indexed_runs() -> None:
    rows = _rows("sfss" + "e" + "sssss" + "ffsss")  # 15 finished dispersed runs
    snaps = wave_snapshots(rows, _campaign(planned_runs=101), [5, 10, 15])
    assert [s["runs"] for s in snaps] == [5, 10, 15]
    assert [s["failures"] for s in snaps] == [2, 2, 4]
    assert [s["errors"] for s in snaps] == [1, 1, 1]
    assert [s["successes"] for s in snaps] == [3, 8, 11]


def test_each_wave_carries_the_binomial_consumer_risk_of_its_count() -> None:
    rows = _rows("s" * 40 + "f" + "s" * 19)
    snaps = wave_snapshots(rows, _campaign(planned_runs=61), [20, 40, 60])
    for s in snaps:
        expected = stats.binom.cdf(s["failures"], s["runs"], P_DESIGN)
        assert abs(s["verdict"]["consumer_risk"] - expected) < 1e-12
        assert s["verdict"]["runs"] == s["runs"]
    # 60 of 60 planned dispersed runs with one failure: β = P(K ≤ 1 | 60, 0.05) ≈ 0.19 > 0.1
    assert snaps[-1]["verdict"]["status"] == "not_qualified"
    assert snaps[0]["verdict"]["status"] == "undecided"
