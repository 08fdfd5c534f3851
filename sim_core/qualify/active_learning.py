"""AK-MCS as a stateless, deterministic step: for a service that flies the chosen points
elsewhere and calls back with their limit-state values (``worker.active_learning``).

The algorithm is :func:`sim_core.qualify.failure_map.active_learning_pf` (Echard, Gayton & Lemaire
2011, *Struct. Safety* 33:145–154) with the same GP fit, learning function U = |μ|/σ, k-means batch
choice and stopping rule (min U ≥ ``u_stop``, then grow the population until the Monte Carlo
coefficient of variation √((1 − P̂f)/(P̂f·N)) meets ``target_cov``), but nothing is kept between
calls: each :func:`step` rebuilds the population and refits the surrogate from the flights so far.

Coordinates. The population lives in standard-normal space, z ~ N(0, I_d) with d the number of
unit-hypercube dimensions of the dispersion spec (``DispersionSpec.n_dims``); the GP is fitted in z
(a normal dispersion is linear in z, where the unit cube would squash its tails). Points handed
out for flying are in the **unit hypercube**, q = Φ(z) (``scipy.stats.norm.cdf``), ready for
:func:`sim_core.qualify.sampling.resolve_unit_points`.

Population. Block b = 0, 1, … is ``block_size`` points drawn by
``np.random.default_rng([seed, POPULATION_TAG, b]).standard_normal((block_size, d))``; the
population is blocks 0..n_blocks−1 concatenated. A point is named by its population index
b·block_size + row, and growing the population means adding blocks, so no random-generator state
is stored anywhere: the caller keeps only the flown indices, their g values and the block count.

Determinism. Same arguments, same answer: the GP restarts and k-means are seeded from ``seed``,
BLAS and OpenMP are held to one thread during the step (the matrices are small, and the result
then does not depend on the machine's core count), and ``flown`` is taken in the order the points
were flown (the order the fit sees them in).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import stats
from threadpoolctl import threadpool_limits

from sim_core.qualify.failure_map import (
    _fit,
    _mc_cov,
    _pick_batch,
    _u_bounded,
    _wanted_population,
)
from sim_core.qualify.risk import Requirement, clopper_pearson

__all__ = [
    "POPULATION_TAG",
    "ActiveLearningSettings",
    "Batch",
    "Estimate",
    "HistoryEntry",
    "al_verdict",
    "population",
    "step",
    "unit_points",
]

#: Second word of every population block's seed, so the blocks never share a stream with the
#: campaign's runs (``SeedSequence(seed, spawn_key=(index,))``).
POPULATION_TAG = 0x414B4D43  # "AKMC"


@dataclass(frozen=True)
class ActiveLearningSettings:
    """Settings of one AK-MCS estimate (frozen with the campaign).

    ``n_dims``: dimensions of the input space; ``n_initial``: flights of the first (random) batch;
    ``batch_size``: flights per later batch; ``max_flights``: budget; ``block_size``: points per
    population block (the initial population); ``max_population``: cap on the population;
    ``target_cov``: Monte Carlo coefficient of variation the population must reach;
    ``u_stop``: the surrogate is trusted when U ≥ u_stop everywhere (2: P(wrong sign) ≤ Φ(−2)).
    """

    n_dims: int
    n_initial: int = 12
    batch_size: int = 8
    max_flights: int = 500
    block_size: int = 100_000
    max_population: int = 2_000_000
    target_cov: float = 0.05
    u_stop: float = 2.0

    def __post_init__(self) -> None:
        if self.n_dims < 1:
            raise ValueError("active learning needs at least one input dimension")
        if self.n_initial < 2 or self.batch_size < 1 or self.max_flights < 2:
            raise ValueError("need n_initial >= 2, batch_size >= 1, max_flights >= 2")
        if self.block_size < 1 or self.max_population < self.block_size:
            raise ValueError("need block_size >= 1 and max_population >= block_size")
        if not 0 < self.target_cov < 1 or not self.u_stop > 0:
            raise ValueError("need 0 < target_cov < 1 and u_stop > 0")

    @property
    def max_blocks(self) -> int:
        return max(1, self.max_population // self.block_size)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ActiveLearningSettings:
        return cls(**{k: data[k] for k in cls.__dataclass_fields__ if k in data})


@dataclass(frozen=True)
class HistoryEntry:
    """The estimate after one fit: flights so far, P̂f over the population, its Monte Carlo CoV,
    the population size and min U (a lower bound where U ≥ u_stop)."""

    n_flights: int
    pf: float
    cov: float
    population_size: int
    min_u: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class Batch:
    """The next points to fly: population ``indices``, their unit-hypercube ``points`` (one row
    per index), the population ``n_blocks`` they were chosen from (pass it to the next step), and
    the estimate of the fit that chose them (None for the initial random batch)."""

    indices: tuple[int, ...]
    points: np.ndarray
    n_blocks: int
    entry: HistoryEntry | None


@dataclass(frozen=True)
class Estimate:
    """The final AK-MCS estimate. ``n_failing``: population points the surrogate calls failures
    (μ ≤ 0), so ``pf = n_failing / population_size``; ``converged``: min U ≥ u_stop and the CoV
    target (or the population cap) was reached, False when the flight budget ran out first."""

    pf: float
    cov: float
    n_flights: int
    population_size: int
    n_blocks: int
    n_failing: int
    converged: bool
    min_u: float
    reason: str
    entry: HistoryEntry

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["entry"] = self.entry.to_dict()
        return out


def _block(seed: int, settings: ActiveLearningSettings, b: int) -> np.ndarray:
    rng = np.random.default_rng([int(seed), POPULATION_TAG, int(b)])
    return rng.standard_normal((settings.block_size, settings.n_dims))


def population(seed: int, settings: ActiveLearningSettings, n_blocks: int) -> np.ndarray:
    """The population in standard-normal space: blocks 0..n_blocks−1, shape (N, n_dims)."""
    return np.vstack([_block(seed, settings, b) for b in range(int(n_blocks))])


def unit_points(seed: int, settings: ActiveLearningSettings, indices: Sequence[int]) -> np.ndarray:
    """Unit-hypercube coordinates Φ(z) of the population points ``indices`` (only their blocks
    are drawn)."""
    idx = np.asarray(indices, dtype=np.int64).reshape(-1)
    out = np.zeros((len(idx), settings.n_dims))
    for b in np.unique(idx // settings.block_size):
        rows = np.flatnonzero(idx // settings.block_size == b)
        out[rows] = _block(seed, settings, int(b))[idx[rows] % settings.block_size]
    return stats.norm.cdf(out)


def _fit_seed(seed: int) -> int:
    """A 32-bit seed for scikit-learn (GP restarts, k-means) derived from the campaign seed."""
    return int(np.random.SeedSequence([int(seed), POPULATION_TAG]).generate_state(1)[0])


def _checked(
    flown: Sequence[int], g: Sequence[float], settings: ActiveLearningSettings
) -> tuple[np.ndarray, np.ndarray]:
    idx = np.asarray(flown, dtype=np.int64).reshape(-1)
    values = np.asarray(g)
    if values.dtype == bool or values.shape != idx.shape:
        raise ValueError("g needs one float limit-state value per flown point (g <= 0 fails)")
    values = values.astype(float)
    if not np.all(np.isfinite(values)):
        raise ValueError("g must be finite (map simulation errors to e.g. -1)")
    if idx.size and (idx.min() < 0 or idx.max() >= settings.max_blocks * settings.block_size):
        raise ValueError("flown indices must lie in the population")
    if len(np.unique(idx)) != len(idx):
        raise ValueError("a population point was flown twice")
    return idx, values


def step(
    flown: Sequence[int],
    g: Sequence[float],
    seed: int,
    settings: ActiveLearningSettings,
    n_blocks: int = 1,
) -> Batch | Estimate:
    """One AK-MCS step from the flights so far: the next :class:`Batch` or the :class:`Estimate`.

    ``flown``: population indices of the points flown, in flight order; ``g``: their limit-state
    values (finite, ≤ 0 failure; e.g. :func:`sim_core.qualify.risk.failure_margin`); ``n_blocks``:
    the population size the last batch was chosen from (raised to cover every flown index).

    Until ``n_initial`` points are flown the batch is the first ``n_initial`` population points
    (an i.i.d. sample). Then the GP is fitted to all flights and U evaluated over the population:
    while some point has U < ``u_stop`` (and the budget allows) the batch is chosen by k-means
    over the least certain points; once none has, the population grows by blocks until the CoV
    target is met (or the cap is reached) — refitting is not needed for that, only the new points'
    U — and the estimate is returned.
    """
    idx, values = _checked(flown, g, settings)
    needed = int(idx.max()) // settings.block_size + 1 if idx.size else 1
    n_blocks = min(max(int(n_blocks), needed), settings.max_blocks)
    first = min(settings.n_initial, settings.max_flights)
    if len(idx) < first:
        done = set(idx.tolist())
        todo = tuple(i for i in range(first) if i not in done)
        return Batch(todo, unit_points(seed, settings, todo), n_blocks, None)
    with threadpool_limits(limits=1):  # BLAS and OpenMP (k-means): the same result anywhere
        return _refine(idx, values, seed, settings, n_blocks)


def _estimate(
    e: HistoryEntry, n_blocks: int, n_failing: int, converged: bool, reason: str
) -> Estimate:
    return Estimate(
        e.pf, e.cov, e.n_flights, e.population_size, n_blocks, n_failing, converged, e.min_u,
        reason, e,
    )  # fmt: skip


def _refine(
    idx: np.ndarray,
    values: np.ndarray,
    seed: int,
    settings: ActiveLearningSettings,
    n_blocks: int,
) -> Batch | Estimate:
    """Fit, evaluate U over the population, grow it while the surrogate is sure but the CoV is
    not met; return the next batch or the estimate."""
    fit_seed = _fit_seed(seed)
    z_pop = population(seed, settings, n_blocks)
    gp = _fit(z_pop[idx], values, fit_seed)
    u_stop = settings.u_stop
    while True:
        mu, u = _u_bounded(gp, z_pop, idx, u_stop)
        n_failing = int(np.count_nonzero(mu <= 0.0))
        pf = n_failing / len(z_pop)
        entry = HistoryEntry(len(idx), pf, _mc_cov(pf, len(z_pop)), len(z_pop), float(u.min()))
        if entry.min_u >= u_stop:
            if entry.cov <= settings.target_cov:
                why = f"min U >= {u_stop:g} and CoV <= {settings.target_cov:g}"
                return _estimate(entry, n_blocks, n_failing, True, why)
            if n_blocks >= settings.max_blocks:
                why = f"min U >= {u_stop:g}; the population is at its maximum"
                return _estimate(entry, n_blocks, n_failing, True, why)
            want = _wanted_population(pf, len(z_pop), settings.target_cov, settings.max_population)
            grown = max(n_blocks + 1, math.ceil(want / settings.block_size))
            grown = min(settings.max_blocks, grown)
            new = [_block(seed, settings, b) for b in range(n_blocks, grown)]
            z_pop, n_blocks = np.vstack([z_pop, *new]), grown
            continue
        if len(idx) >= settings.max_flights:
            why = f"flight budget of {settings.max_flights} spent first"
            return _estimate(entry, n_blocks, n_failing, False, why)
        m = int(min(settings.batch_size, settings.max_flights - len(idx)))
        pick = _pick_batch(u, z_pop, m, u_stop, fit_seed)
        return Batch(tuple(int(i) for i in pick), stats.norm.cdf(z_pop[pick]), n_blocks, entry)


def al_verdict(est: Estimate, requirement: Requirement | None = None) -> dict[str, Any]:
    """Qualification verdict from an AK-MCS estimate (not the binomial consumer risk).

    The flights were chosen, not drawn, so no binomial test of the flown runs applies. The
    estimate is the fraction k/N of the Monte Carlo population that the converged surrogate calls
    failures; its error is the population's Monte Carlo error (the surrogate is taken as exact
    at the population points, which the stopping rule min U ≥ u_stop supports: each point's sign
    is wrong with probability ≤ Φ(−u_stop)). With confidence c = 1 − consumer_risk, the
    one-sided Clopper–Pearson bounds of k out of N give P_f ≤ ``pf_upper`` and P_f ≥ ``pf_lower``
    each with confidence c: ``qualified`` when pf_upper ≤ p_design (reliability 1 − pf_upper ≥
    the requirement), ``not_qualified`` when pf_lower > p_design, otherwise — or when the
    surrogate did not converge within the flight budget — ``undecided``.
    """

    req = requirement or Requirement()
    conf = 1.0 - req.consumer_risk
    k, n = est.n_failing, est.population_size
    upper = 1.0 if k >= n else float(stats.beta.ppf(conf, k + 1, n - k))
    lower = 0.0 if k == 0 else float(stats.beta.ppf(1.0 - conf, k, n - k + 1))
    ci_low, ci_high = clopper_pearson(k, n, 0.95)
    p_d = req.p_design
    if not est.converged:
        status, reason = "undecided", f"surrogate not converged: {est.reason}"
    elif upper <= p_d:
        status = "qualified"
        reason = f"P_f <= {upper:.3g} <= {p_d:g} at {conf:.0%} confidence"
    elif lower > p_d:
        status = "not_qualified"
        reason = f"P_f >= {lower:.3g} > {p_d:g} at {conf:.0%} confidence"
    else:
        status = "undecided"
        reason = f"P_f in [{lower:.3g}, {upper:.3g}] straddles {p_d:g}: lower target_cov"
    return {
        "status": status,
        "method": "active_learning",
        "pf": est.pf,
        "cov": None if math.isinf(est.cov) else est.cov,
        "pf_upper": upper,
        "pf_lower": lower,
        "reliability": 1.0 - est.pf,
        "reliability_lower": 1.0 - upper,
        "confidence": conf,
        "ci_low": ci_low,
        "ci_high": ci_high,
        "converged": est.converged,
        "reason": reason,
        "requirement": req.to_dict(),
    }
