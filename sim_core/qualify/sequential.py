"""Sequential qualification: Wald's SPRT for the failure probability, with exact and simulated OC.

Looking at a Monte Carlo campaign after every wave and stopping at the first fixed-sample pass
inflates the real consumer risk (docs/references.md §3.2). Wald's sequential probability ratio test
(Wald 1945, *Ann. Math. Statist.* 16:117–186) is built for repeated looks. Hypotheses on the failure
probability p: H0 p = p_good (acceptable design), H1 p = p_design (the largest acceptable failure
rate, 1 − reliability); (p_good, p_design) is the indifference region. After n runs with k failures

    Λ = k ln(p1/p0) + (n − k) ln((1 − p1)/(1 − p0)),

qualify when Λ ≤ ln(β/(1 − α)), reject when Λ ≥ ln((1 − β)/α), otherwise continue; β is the
consumer risk (qualifying a design with p = p_design), α the producer risk (rejecting one with
p = p_good). Both boundaries are straight lines in the (runs, failures) plane. The test is truncated
at ``horizon`` runs; a campaign still undecided there is *not* qualified (conservative: truncation
can only lower the consumer risk).

The decision depends on the counts alone (:func:`sequential_decision`), so a controller can call it
after each wave; with looks only every ``look_every`` runs the error rates change slightly, which
:func:`operating_characteristic` (exact, by forward recursion over the failure count) and
:func:`simulate_sequential` (vectorised Monte Carlo) quantify.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, replace

import numpy as np
from scipy import stats

from sim_core.qualify.risk import Requirement, clopper_pearson

__all__ = [
    "OperatingCharacteristic",
    "default_plan",
    "SequentialDecision",
    "SequentialPlan",
    "fixed_sample_plan",
    "operating_characteristic",
    "sequential_decision",
    "sequential_error_rates",
    "simulate_repeated_looks",
    "simulate_sequential",
    "sprt_boundaries",
]


@dataclass(frozen=True)
class SequentialPlan:
    """SPRT parameters. Default: the thesis's 95 % reliability at 10 % consumer risk, indifference
    region (2.5 %, 5 %) failure probability, 10 % producer risk, horizon 3× the fixed-sample plan.

    ``lower_adjust``/``upper_adjust`` (nats) shift Wald's boundaries ln B and ln A. Wald's bounds
    only promise a real consumer risk ≤ β/(1 − α) (0.111 for the defaults; the exact value of the
    unadjusted default is 0.1009), so :meth:`calibrated` lowers ln B until the *exact* consumer risk
    is ≤ β (and raises ln A if the producer risk then exceeds α).
    """

    p_design: float = 0.05
    p_good: float = 0.025
    consumer_risk: float = 0.10
    producer_risk: float = 0.10
    max_runs: int | None = None
    lower_adjust: float = 0.0
    upper_adjust: float = 0.0

    def __post_init__(self) -> None:
        if not 0 < self.p_good < self.p_design < 1:
            raise ValueError("need 0 < p_good < p_design < 1")
        if not 0 < self.consumer_risk < 0.5 or not 0 < self.producer_risk < 0.5:
            raise ValueError("consumer_risk and producer_risk must lie in (0, 0.5)")

    @classmethod
    def from_requirement(
        cls,
        requirement: Requirement | None = None,
        good_ratio: float = 0.5,
        producer_risk: float = 0.10,
        max_runs: int | None = None,
    ) -> SequentialPlan:
        """Plan for a :class:`Requirement`: p_good = good_ratio · p_design."""
        req = requirement or Requirement()
        return cls(
            req.p_design, good_ratio * req.p_design, req.consumer_risk, producer_risk, max_runs
        )

    def calibrated(self, look_every: int = 1) -> SequentialPlan:
        """This plan with boundary adjustments making the exact error rates ≤ β and ≤ α.

        Raising the qualify boundary can only raise P(qualify) (paths that qualified still do,
        possibly earlier), so the consumer risk is monotone in ``lower_adjust`` and bisection finds
        the least conservative adjustment; the same holds for the producer risk and
        ``upper_adjust``. The two are alternated until both hold (usually one pass).
        """
        return _calibrate(self, look_every)

    @property
    def log_lower(self) -> float:
        """ln B = ln(β/(1 − α)) + lower_adjust: qualify at or below."""
        return math.log(self.consumer_risk / (1.0 - self.producer_risk)) + self.lower_adjust

    @property
    def log_upper(self) -> float:
        """ln A = ln((1 − β)/α) + upper_adjust: reject at or above."""
        return math.log((1.0 - self.consumer_risk) / self.producer_risk) + self.upper_adjust

    @property
    def steps(self) -> tuple[float, float]:
        """(ln(p1/p0), ln((1 − p0)/(1 − p1))): Λ rises by the first per failure, falls by the second
        per success."""
        p0, p1 = self.p_good, self.p_design
        return math.log(p1 / p0), math.log((1.0 - p0) / (1.0 - p1))

    @property
    def horizon(self) -> int:
        """Largest number of runs (``max_runs`` or 3× the equivalent fixed-sample size)."""
        return self.max_runs if self.max_runs is not None else 3 * fixed_sample_plan(self)[0]

    def to_dict(self) -> dict:
        return {**asdict(self), "horizon": self.horizon}


@functools.lru_cache(maxsize=32)
def default_plan(requirement: Requirement | None = None, look_every: int = 1) -> SequentialPlan:
    """Calibrated SPRT for a requirement (default: thesis, 95 % at 10 %): p_good = p_design / 2,
    producer risk 10 %, exact error rates ≤ nominal under looks every ``look_every`` runs (cached).

    Calibrated for looks after every run; exact checks with waves of 10, 50 and 100 runs gave
    lower real consumer risks (0.089, 0.066, 0.055 for the thesis requirement).
    """
    return SequentialPlan.from_requirement(requirement).calibrated(look_every)


def _thresholds(plan: SequentialPlan, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Integer thresholds: qualify if k ≤ a_n, reject if k ≥ r_n (Λ = k(g1 + g2) − n·g2)."""
    g1, g2 = plan.steps
    slope = g1 + g2
    a = np.floor((plan.log_lower + n * g2) / slope + 1e-12).astype(np.int64)
    r = np.ceil((plan.log_upper + n * g2) / slope - 1e-12).astype(np.int64)
    return a, r


def fixed_sample_plan(plan: SequentialPlan) -> tuple[int, int]:
    """Smallest fixed-N plan (N, c) — qualify iff failures ≤ c — meeting the same α and β at
    p_good and p_design: P(K ≤ c | N, p_design) ≤ β and P(K > c | N, p_good) ≤ α."""
    return _fixed_sample_plan(plan.p_good, plan.p_design, plan.producer_risk, plan.consumer_risk)


@functools.lru_cache(maxsize=64)
def _fixed_sample_plan(
    p_good: float, p_design: float, alpha: float, beta: float
) -> tuple[int, int]:
    limit = 1024
    while limit <= 2**27:
        n = np.arange(1, limit + 1)
        c = stats.binom.ppf(1.0 - alpha, n, p_good)  # smallest c: cdf ≥ 1 − α
        c = c + (stats.binom.sf(c, n, p_good) > alpha)  # guard round-off
        ok = stats.binom.cdf(c, n, p_design) <= beta
        if ok.any():
            i = int(np.argmax(ok))
            return int(n[i]), int(c[i])
        limit *= 4
    raise ValueError("no fixed-sample plan below 1.3e8 runs")


@dataclass(frozen=True)
class SequentialDecision:
    """Decision after ``runs`` runs with ``failures`` failures: ``"qualified"``,
    ``"not_qualified"`` or ``"continue"``; thresholds for these runs; ``truncated`` when the horizon
    forced a not-qualified decision."""

    status: str
    runs: int
    failures: int
    llr: float
    qualify_at_most: int
    reject_at_least: int
    truncated: bool

    def to_dict(self) -> dict:
        return asdict(self)


def sequential_decision(
    runs: int, failures: int, plan: SequentialPlan | None = None
) -> SequentialDecision:
    """SPRT decision from the counts alone (errored runs count as failures upstream).

    ``plan=None`` uses :func:`default_plan`.
    """
    plan = plan or default_plan()
    if runs < 0 or not 0 <= failures <= runs:
        raise ValueError("need 0 <= failures <= runs")
    g1, g2 = plan.steps
    llr = failures * (g1 + g2) - runs * g2
    a, r = (int(x) for x in _thresholds(plan, np.array(runs)))
    truncated = False
    if failures >= r:
        status = "not_qualified"
    elif failures <= a:
        status = "qualified"
    elif runs >= plan.horizon:
        status, truncated = "not_qualified", True
    else:
        status = "continue"
    return SequentialDecision(status, runs, failures, llr, a, r, truncated)


def indifference_note(
    runs: int, failures: int, plan: SequentialPlan, confidence: float = 0.95
) -> str | None:
    """A warning when the true failure probability may lie inside the test's indifference region
    (``p_good``, ``p_design``), or ``None``.

    Wald's SPRT controls its error rates only at the region's ends: a design failing at a rate
    between them is qualified with any probability between 1 − producer risk and the consumer
    risk (the thesis design, p ≈ 3.9 % in (2.5 %, 5 %), is qualified about 38 % of the time).
    The region counts as possible when the two-sided Clopper–Pearson interval of the observed
    rate at ``confidence`` overlaps it."""
    if runs == 0:
        return None
    low, high = clopper_pearson(failures, runs, confidence)
    if high <= plan.p_good or low >= plan.p_design:
        return None
    return (
        f"the failure rate ({100 * failures / runs:.2f} %, {100 * confidence:.0f} % interval "
        f"{100 * low:.2f}–{100 * high:.2f} %) may lie inside the test's indifference region "
        f"({100 * plan.p_good:.2f} %, {100 * plan.p_design:.2f} %), where neither verdict's error "
        "rate is controlled: a design failing there is qualified or rejected by chance"
    )


def sprt_boundaries(plan: SequentialPlan | None = None, runs: np.ndarray | None = None) -> dict:
    """Boundaries vs runs for plotting: continuous lines and integer thresholds (JSON lists).

    ``qualify_at_most`` is −1 while no failure count qualifies yet.
    """
    plan = plan or default_plan()
    n = np.arange(0, plan.horizon + 1) if runs is None else np.asarray(runs, dtype=np.int64)
    g1, g2 = plan.steps
    a, r = _thresholds(plan, n)
    return {
        "runs": n.tolist(),
        "qualify_line": ((plan.log_lower + n * g2) / (g1 + g2)).tolist(),
        "reject_line": ((plan.log_upper + n * g2) / (g1 + g2)).tolist(),
        "qualify_at_most": np.maximum(a, -1).tolist(),
        "reject_at_least": r.tolist(),
        "horizon": plan.horizon,
    }


def _looks(plan: SequentialPlan, look_every: int) -> np.ndarray:
    looks = np.arange(look_every, plan.horizon + 1, look_every)
    if looks.size == 0 or looks[-1] != plan.horizon:
        looks = np.append(looks, plan.horizon)
    return looks


@dataclass(frozen=True)
class OperatingCharacteristic:
    """Error rates and run counts of a plan at a true failure probability ``p``.

    ``p_qualify`` is the real consumer risk when p = p_design and the power when p = p_good; the
    ``*_se`` fields are Monte Carlo standard errors (0 for the exact computation).
    """

    p: float
    p_qualify: float
    p_not_qualified: float
    p_truncated: float
    expected_runs: float
    p_qualify_se: float = 0.0
    expected_runs_se: float = 0.0
    n_campaigns: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


def operating_characteristic(
    plan: SequentialPlan, p: float, look_every: int = 1
) -> OperatingCharacteristic:
    """Exact OC by forward recursion: the distribution of the failure count among campaigns still
    running is convolved with Binomial(wave, p) at each look, and the mass beyond the thresholds
    is absorbed (exact up to floating point; no sampling)."""
    looks = _looks(plan, look_every)
    a, r = _thresholds(plan, looks)
    waves = np.diff(np.concatenate([[0], looks]))
    kernels = {int(w): stats.binom.pmf(np.arange(w + 1), w, p) for w in np.unique(waves)}
    alive = np.array([1.0])  # probability of (still running, k failures), k = offset + index
    offset = 0
    q_mass = rej_mass = runs_mass = 0.0
    for n, w, lo, hi in zip(looks.tolist(), waves.tolist(), a.tolist(), r.tolist(), strict=True):
        alive = np.convolve(alive, kernels[w])
        # keep k in (lo, hi); everything at or below lo qualifies, at or above hi is rejected
        first, last = max(lo + 1 - offset, 0), min(hi - offset, alive.size)
        qual = alive[: max(first, 0)].sum() if first > 0 else 0.0
        rej = alive[max(last, 0) :].sum()
        alive = alive[first:last] if last > first else np.array([0.0])
        offset = offset + first if last > first else 0
        q_mass += qual
        rej_mass += rej
        runs_mass += n * (qual + rej)
    truncated = float(alive.sum())
    expected = runs_mass + plan.horizon * truncated
    return OperatingCharacteristic(
        p, float(q_mass), float(rej_mass + truncated), truncated, float(expected)
    )


def _calibrate(plan: SequentialPlan, look_every: int) -> SequentialPlan:
    def beta_of(p: SequentialPlan) -> float:
        return operating_characteristic(p, p.p_design, look_every).p_qualify

    def alpha_of(p: SequentialPlan) -> float:
        return operating_characteristic(p, p.p_good, look_every).p_not_qualified

    def bisect(base: SequentialPlan, field: str, ok, direction: float) -> float:
        """Value of ``field`` closest to base's (moving by ``direction``) with ok(plan) true."""
        good = getattr(base, field)
        bad = None
        step = 0.05
        while not ok(replace(base, **{field: good})):
            bad, good = good, good + direction * step
            step *= 2
        if bad is None:
            return good
        for _ in range(30):
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if ok(replace(base, **{field: mid})) else (good, mid)
        return good

    beta_max, alpha_max = plan.consumer_risk, plan.producer_risk
    for _ in range(5):
        lower = bisect(plan, "lower_adjust", lambda p: beta_of(p) <= beta_max, -1.0)
        plan = replace(plan, lower_adjust=lower)
        upper = bisect(plan, "upper_adjust", lambda p: alpha_of(p) <= alpha_max, 1.0)
        plan = replace(plan, upper_adjust=upper)
        if beta_of(plan) <= beta_max:
            return plan
    raise RuntimeError("sequential plan calibration did not converge")


def simulate_sequential(
    plan: SequentialPlan,
    p: float,
    n_campaigns: int = 20_000,
    seed: int = 0,
    look_every: int = 1,
) -> OperatingCharacteristic:
    """Monte Carlo OC: ``n_campaigns`` campaigns of Bernoulli(p) runs, looked at every
    ``look_every`` runs, vectorised with binomial wave counts and cumulative sums."""
    rng = np.random.default_rng(seed)
    looks = _looks(plan, look_every)
    waves = np.diff(np.concatenate([[0], looks]))
    a, r = _thresholds(plan, looks)
    status = np.zeros(n_campaigns, dtype=np.int8)  # 0 running, 1 qualified, 2 rejected
    stop = np.full(n_campaigns, plan.horizon, dtype=np.int64)
    k = np.zeros(n_campaigns, dtype=np.int64)
    alive = np.arange(n_campaigns)
    block = 128
    for start in range(0, looks.size, block):
        sl = slice(start, start + block)
        counts = k[alive, None] + np.cumsum(
            rng.binomial(waves[sl], p, (alive.size, waves[sl].size)), 1
        )
        q_hit, r_hit = counts <= a[None, sl], counts >= r[None, sl]
        hit = q_hit | r_hit
        first = np.argmax(hit, axis=1)
        done = hit[np.arange(alive.size), first]
        idx = alive[done]
        status[idx] = np.where(q_hit[done, first[done]], 1, 2)
        stop[idx] = looks[sl][first[done]]
        k[alive] = counts[:, -1]
        alive = alive[~done]
        if alive.size == 0:
            break
    qualified = status == 1
    pq = qualified.mean()
    return OperatingCharacteristic(
        p=p,
        p_qualify=float(pq),
        p_not_qualified=float(1.0 - pq),
        p_truncated=float((status == 0).mean()),
        expected_runs=float(stop.mean()),
        p_qualify_se=float(math.sqrt(pq * (1 - pq) / n_campaigns)),
        expected_runs_se=float(stop.std(ddof=1) / math.sqrt(n_campaigns)),
        n_campaigns=n_campaigns,
    )


def sequential_error_rates(
    plan: SequentialPlan | None = None,
    n_campaigns: int = 20_000,
    seed: int = 0,
    look_every: int = 1,
) -> dict:
    """Real consumer risk (p = p_design) and power (p = p_good) of a plan, simulated and exact,
    with the expected runs saved against the equivalent fixed-sample plan (for bench scripts)."""
    plan = plan or default_plan()
    n_fixed, c_fixed = fixed_sample_plan(plan)
    out: dict = {"plan": plan.to_dict(), "look_every": look_every, "fixed_plan": [n_fixed, c_fixed]}
    for name, p, s in (("at_p_design", plan.p_design, seed), ("at_p_good", plan.p_good, seed + 1)):
        sim = simulate_sequential(plan, p, n_campaigns, s, look_every)
        exact = operating_characteristic(plan, p, look_every)
        out[name] = {
            "simulated": sim.to_dict(),
            "exact": exact.to_dict(),
            "runs_saved_fraction": 1.0 - exact.expected_runs / n_fixed,
        }
    return out


def simulate_repeated_looks(
    p_design: float,
    consumer_risk_max: float,
    looks: np.ndarray,
    p: float,
    n_campaigns: int = 20_000,
    seed: int = 0,
) -> OperatingCharacteristic:
    """What *not* to do: apply the fixed-sample rule β(k, n) ≤ β_max at every look and stop at the
    first pass. Returns the real probability of qualifying (inflated above β_max at p_design)."""
    rng = np.random.default_rng(seed)
    looks = np.asarray(looks, dtype=np.int64)
    waves = np.diff(np.concatenate([[0], looks]))
    counts = np.cumsum(rng.binomial(waves, p, (n_campaigns, looks.size)), axis=1)
    # Largest failure count that passes at each look: binom.ppf gives the smallest k with cdf ≥ q.
    kmax = stats.binom.ppf(consumer_risk_max, looks, p_design).astype(np.int64)
    kmax -= stats.binom.cdf(kmax, looks, p_design) > consumer_risk_max
    passed = counts <= kmax[None, :]
    ever = passed.any(axis=1)
    first = np.where(ever, np.argmax(passed, axis=1), looks.size - 1)
    pq = float(ever.mean())
    stop = looks[first]
    return OperatingCharacteristic(
        p,
        pq,
        1.0 - pq,
        0.0,
        float(stop.mean()),
        math.sqrt(pq * (1 - pq) / n_campaigns),
        float(stop.std(ddof=1) / math.sqrt(n_campaigns)),
        n_campaigns,
    )
