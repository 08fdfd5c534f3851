"""Failure maps: the thesis's k-NN classifier and an active-learning limit-state estimator.

k-NN (thesis §3.3.3, Alg. 3.6): the state of a point is the mode of its k nearest observed runs
(Euclidean distance after z-score normalisation, Eq. 3.187, with the *training* mean and standard
deviation); with a maximum radius the point is left unclassified when fewer than k neighbours lie
within it. (Alg. 3.6 as printed compares the k-th neighbour's *state* with r_max; the distance is
meant.) Neighbour search is scikit-learn's ``NearestNeighbors``.

Beyond the thesis:

* :func:`directed_knn` — its own proposal (§4.3.2): fly the unclassified points and add them.
* :func:`active_learning_pf` — AK-MCS (Echard, Gayton & Lemaire 2011, *Struct. Safety* 33:145–154):
  a Gaussian-process surrogate of the limit state g (g ≤ 0 failure) over a Monte Carlo population of
  the inputs, refined where the sign of g is uncertain (learning function U = |μ|/σ), flights chosen
  in batches (k-means over the most uncertain candidates, one flight per cluster), stopping when
  min U ≥ 2 over the population; the population grows until the Monte Carlo coefficient of variation
  of the estimate √((1 − P̂f)/(P̂f·N)) meets its target. It estimates P_f and maps the boundary with
  a small fraction of plain Monte Carlo's flights.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats
from sklearn.cluster import KMeans
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel
from sklearn.neighbors import NearestNeighbors
from threadpoolctl import threadpool_limits

__all__ = [
    "UNCLASSIFIED",
    "ActiveLearningResult",
    "DirectedKnnResult",
    "active_learning_pf",
    "directed_knn",
    "knn_classify",
    "plain_mc_runs",
]

UNCLASSIFIED = -1


def _zscore(train: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Training mean and sample standard deviation per column (Eq. 3.187); zero spread -> 1."""
    mean = train.mean(axis=0)
    std = train.std(axis=0, ddof=1) if len(train) > 1 else np.ones(train.shape[1])
    return mean, np.where(std > 0, std, 1.0)


def knn_classify(
    train_x: np.ndarray,
    train_s: np.ndarray,
    query_x: np.ndarray,
    k: int = 3,
    r_max: float | None = None,
    normalize: bool = True,
    scale: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """States of ``query_x`` by k-NN majority vote (thesis Alg. 3.6).

    ``train_s`` are integer states (thesis Eq. 3.185: 1 success, 0 failure; more classes allowed,
    ties go to the smallest label). ``r_max`` is in normalised units when ``normalize`` (z-scores
    from ``train_x``, or ``scale=(mean, std)``), else in input units; a point whose k-th neighbour
    lies farther than ``r_max`` gets :data:`UNCLASSIFIED` (−1).
    """
    train_x = np.atleast_2d(np.asarray(train_x, float))
    query_x = np.atleast_2d(np.asarray(query_x, float))
    train_s = np.asarray(train_s).astype(int)
    if k > len(train_x):
        raise ValueError(f"k = {k} exceeds the {len(train_x)} training points")
    if normalize:
        mean, std = scale if scale is not None else _zscore(train_x)
        train_x, query_x = (train_x - mean) / std, (query_x - mean) / std
    dist, idx = NearestNeighbors(n_neighbors=k).fit(train_x).kneighbors(query_x)
    states = stats.mode(train_s[idx], axis=1, keepdims=False).mode.astype(int)
    if r_max is not None:
        states = np.where(dist[:, k - 1] <= r_max, states, UNCLASSIFIED)
    return states


@dataclass(frozen=True, eq=False)
class DirectedKnnResult:
    """States of the query points (none unclassified unless the flight budget ran out), the points
    flown and their states."""

    states: np.ndarray
    flown_x: np.ndarray
    flown_s: np.ndarray

    @property
    def n_flights(self) -> int:
        return len(self.flown_s)


def directed_knn(
    train_x: np.ndarray,
    train_s: np.ndarray,
    query_x: np.ndarray,
    fly: Callable[[np.ndarray], np.ndarray],
    k: int = 3,
    r_max: float = 0.5,
    normalize: bool = True,
    batch_size: int = 16,
    max_flights: int | None = None,
) -> DirectedKnnResult:
    """k-NN with directed sampling (thesis §4.3.2): unclassified query points are flown in batches
    (``fly(points) -> states``) and added to the training set, then the rest are re-classified,
    until none is unclassified or ``max_flights`` is spent. The normalisation stays that of the
    initial training set, so ``r_max`` keeps its meaning."""
    train_x = np.atleast_2d(np.asarray(train_x, float))
    query_x = np.atleast_2d(np.asarray(query_x, float))
    scale = _zscore(train_x) if normalize else None
    xs, ss = [train_x], [np.asarray(train_s).astype(int)]
    flown_x: list[np.ndarray] = []
    flown_s: list[np.ndarray] = []
    states = np.full(len(query_x), UNCLASSIFIED)
    known = np.zeros(len(query_x), dtype=bool)  # query points that were flown
    budget = math.inf if max_flights is None else max_flights
    while True:
        todo = ~known
        states[todo] = knn_classify(
            np.vstack(xs), np.concatenate(ss), query_x[todo], k, r_max, normalize, scale
        )
        pending = np.flatnonzero(todo & (states == UNCLASSIFIED))
        n_done = sum(len(s) for s in flown_s)
        if pending.size == 0 or n_done >= budget:
            break
        pick = pending[: int(min(batch_size, budget - n_done))]
        result = np.asarray(fly(query_x[pick])).astype(int)
        states[pick], known[pick] = result, True
        xs.append(query_x[pick])
        ss.append(result)
        flown_x.append(query_x[pick])
        flown_s.append(result)
    d = query_x.shape[1]
    fx = np.vstack(flown_x) if flown_x else np.zeros((0, d))
    fs = np.concatenate(flown_s) if flown_s else np.zeros(0, dtype=int)
    return DirectedKnnResult(states, fx, fs)


def plain_mc_runs(pf: float, cov: float = 0.10) -> int:
    """Runs plain Monte Carlo needs for a P_f estimate with coefficient of variation ``cov``:
    N = (1 − P_f)/(P_f · cov²) (binomial variance)."""
    return math.ceil((1.0 - pf) / (pf * cov * cov))


@dataclass(frozen=True, eq=False)
class ActiveLearningResult:
    """AK-MCS estimate. ``cov``: Monte Carlo coefficient of variation of ``pf`` from the population
    size; ``history``: (flights so far, P_f estimate) after each refit; ``model`` predicts g."""

    pf: float
    cov: float
    n_flights: int
    population_size: int
    converged: bool
    x_flown: np.ndarray
    g_flown: np.ndarray
    history: tuple[tuple[int, float], ...]
    model: Any = field(repr=False)
    x_mean: np.ndarray = field(repr=False)
    x_std: np.ndarray = field(repr=False)

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Surrogate mean and standard deviation of g at ``x`` (input units)."""
        z = (np.atleast_2d(np.asarray(x, float)) - self.x_mean) / self.x_std
        mean, std = self.model.predict(z, return_std=True)
        return mean, std

    def failure_probability(self, x: np.ndarray) -> np.ndarray:
        """P(g(x) ≤ 0) under the surrogate: Φ(−μ/σ) — a soft failure map."""
        mean, std = self.predict(x)
        return stats.norm.cdf(-mean / np.maximum(std, 1e-300))


class _ScaledGP:
    """Zero-mean GP on g / rms(g): far from the flights the prediction reverts to g = 0 with the
    prior variance, so unexplored parts of the population have U ≈ 0 and get flown (a GP with the
    sample mean as prior mean would call them safe with confidence)."""

    def __init__(self, gp: GaussianProcessRegressor, scale: float) -> None:
        self.gp, self.scale = gp, scale

    def predict(self, z: np.ndarray, return_std: bool = False):
        if not return_std:
            return self.gp.predict(z) * self.scale
        mean, std = self.gp.predict(z, return_std=True)
        return mean * self.scale, std * self.scale


def _fit(z: np.ndarray, g: np.ndarray, seed: int, warm: _ScaledGP | None = None) -> _ScaledGP:
    """Matérn-5/2 GP with one length scale per input and a small nugget (flights with weather not
    among the inputs are noisy). ``warm``: start from its hyperparameters without restarts."""
    d = z.shape[1]
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * Matern(
        length_scale=np.ones(d), length_scale_bounds=(1e-2, 1e2), nu=2.5
    ) + WhiteKernel(1e-6, (1e-10, 1e-1))
    restarts = 2
    if warm is not None:
        kernel, restarts = warm.gp.kernel_, 0
    gp = GaussianProcessRegressor(
        kernel, normalize_y=False, n_restarts_optimizer=restarts, random_state=seed
    )
    scale = float(np.sqrt(np.mean(g * g))) or 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        gp.fit(z, g / scale)
    return _ScaledGP(gp, scale)


def _predict(gp: _ScaledGP, z: np.ndarray, chunk: int = 50_000):
    means, stds = [], []
    for start in range(0, len(z), chunk):
        m, s = gp.predict(z[start : start + chunk], return_std=True)
        means.append(m)
        stds.append(s)
    return np.concatenate(means), np.concatenate(stds)


def _mc_cov(pf: float, n: int) -> float:
    """Monte Carlo coefficient of variation of a failure fraction ``pf`` over ``n`` population
    points, √((1 − P̂f)/(P̂f·N)) (binomial); infinite when no point fails."""
    return math.sqrt((1.0 - pf) / (pf * n)) if pf > 0 else math.inf


def _wanted_population(pf: float, n: int, target_cov: float, max_population: int) -> int:
    """Population size whose Monte Carlo CoV would meet ``target_cov`` at the current estimate
    (:func:`plain_mc_runs`; a population with no failing point is treated as P̂f = 1/N),
    capped at ``max_population``."""
    return int(min(max_population, plain_mc_runs(max(pf, 1.0 / n), target_cov)))


def _pick_batch(u: np.ndarray, z_pop: np.ndarray, m: int, u_stop: float, seed: int) -> np.ndarray:
    """Population indices of the next ``m`` flights: k-means (``m`` clusters) over the ``20·m``
    points of smallest U that are still uncertain (U < ``u_stop``), and in each cluster its
    point of smallest U — a batch spread along the boundary instead of m neighbours. Fewer
    uncertain candidates than ``m``: all of them."""
    candidates = np.argsort(u)[: 20 * m]
    candidates = candidates[u[candidates] < u_stop]
    if len(candidates) <= m:
        return np.asarray(candidates, dtype=int)
    km = KMeans(n_clusters=m, n_init=1, random_state=seed).fit(z_pop[candidates])
    pick = [
        candidates[km.labels_ == c][np.argmin(u[candidates[km.labels_ == c]])] for c in range(m)
    ]
    return np.asarray(pick, dtype=int)


def _u_bounded(
    gp: _ScaledGP, z_pop: np.ndarray, flown: np.ndarray, u_stop: float
) -> tuple[np.ndarray, np.ndarray]:
    """Surrogate mean μ over the population and the learning function U = |μ|/σ (∞ at the
    flown points), exact wherever it can matter: the posterior σ never exceeds the prior σ₀
    (stationary kernel), so |μ|/σ₀ is a lower bound of U and σ is computed only where that bound
    is below ``u_stop``; elsewhere U holds the bound (≥ ``u_stop``: such points are neither
    candidates nor able to stop the stopping rule). With n flights the mean costs O(n) per
    population point and σ O(n²), so a population far from the boundary is cheap."""
    chunk = 50_000
    mu = np.concatenate([gp.predict(z_pop[i : i + chunk]) for i in range(0, len(z_pop), chunk)])
    prior_sd = float(np.sqrt(gp.gp.kernel_.diag(z_pop[:1])[0])) * gp.scale
    u = np.abs(mu) / max(prior_sd, 1e-300)
    near = np.flatnonzero(u < u_stop)
    if near.size:
        m, s = _predict(gp, z_pop[near])
        u[near] = np.abs(m) / np.maximum(s, 1e-300)
    u[flown] = np.inf
    return mu, u


def _update_u(gp, z_pop, index, mu: np.ndarray, u: np.ndarray, flown: np.ndarray) -> None:
    """Refresh the surrogate mean and the learning function U = |μ|/σ at ``index`` in place."""
    m, s = _predict(gp, z_pop[index])
    mu[index], u[index] = m, np.abs(m) / np.maximum(s, 1e-300)
    u[flown] = np.inf


def active_learning_pf(
    fly: Callable[[np.ndarray], np.ndarray],
    sample: Callable[[int, np.random.Generator], np.ndarray],
    n_initial: int = 12,
    batch_size: int = 8,
    max_flights: int = 500,
    population: int = 100_000,
    target_cov: float = 0.03,
    u_stop: float = 2.0,
    max_population: int = 2_000_000,
    seed: int = 0,
    blas_threads: int | None = 1,
) -> ActiveLearningResult:
    """AK-MCS estimate of the failure probability P(g(X) ≤ 0) (Echard et al. 2011), in batches.

    ``fly(points)`` flies a batch (array (m, d)) and returns the limit-state values g (finite
    floats, ≤ 0 failure; e.g. :func:`sim_core.qualify.risk.failure_margin`, which gives −1 for a
    simulation error). Pass/fail alone is not enough: a GP of ±1 labels that has seen no failure
    is confidently wrong about rare failures. ``sample(n, rng)`` draws n input points from the input
    distribution. For a dispersion spec: ``sample = lambda n, rng: rng.standard_normal((n, d))`` and
    ``fly`` maps z to the unit cube with ``scipy.stats.norm.cdf`` and flies
    ``resolve_unit_points(spec, vehicle, q, ...)``.

    ``blas_threads`` caps BLAS threads during the call (threadpoolctl; None leaves them alone):
    the matrices are small and extra threads only add overhead (3× slower on 2 cores).
    """
    with threadpool_limits(limits=blas_threads, user_api="blas"):
        rng = np.random.default_rng(seed)
        pop = np.asarray(sample(population, rng), float)
        x_mean, x_std = pop.mean(axis=0), pop.std(axis=0)
        x_std = np.where(x_std > 0, x_std, 1.0)
        z_pop = (pop - x_mean) / x_std

        def run(points: np.ndarray) -> np.ndarray:
            values = np.asarray(fly(points))
            if values.dtype == bool or values.shape != (len(points),):
                raise ValueError(
                    "fly must return one float limit-state value per point (g <= 0 fails)"
                )
            if not np.all(np.isfinite(values)):
                raise ValueError(
                    "fly returned non-finite limit-state values (map errors to e.g. -1)"
                )
            return values.astype(float)

        first = rng.choice(len(pop), size=n_initial, replace=False)
        x_flown, g_flown = pop[first], run(pop[first])
        flown_mask = np.zeros(len(pop), dtype=bool)
        flown_mask[first] = True
        history: list[tuple[int, float]] = []
        converged = False
        # U is recomputed over the whole population every `refresh` fits and before stopping; in
        # between only on the points whose U was below 3·u_stop at the last full pass (the rest keep
        # a sign the surrogate was sure of). Stopping always rests on a full pass.
        refresh, gp = 5, None
        mu, u = np.zeros(len(pop)), np.zeros(len(pop))
        active, since_full = np.arange(len(pop)), refresh
        while True:
            warm = (
                gp if gp is not None and len(history) % 4 else None
            )  # full restarts every 4th fit
            gp = _fit((x_flown - x_mean) / x_std, g_flown, seed, warm)

            full = since_full >= refresh
            _update_u(gp, z_pop, slice(None) if full else active, mu, u, flown_mask)
            if not full and u.min() >= u_stop:
                _update_u(gp, z_pop, slice(None), mu, u, flown_mask)
                full = True
            if full:
                active, since_full = np.flatnonzero(u < 3.0 * u_stop), 0
            since_full += 1
            pf = float(np.mean(mu <= 0.0))
            history.append((len(g_flown), pf))
            if u.min() >= u_stop:
                cov = _mc_cov(pf, len(pop))
                if cov <= target_cov or len(pop) >= max_population:
                    converged = True
                    break
                extra = _wanted_population(pf, len(pop), target_cov, max_population) - len(pop)
                new = np.asarray(sample(extra, rng), float)
                pop, z_pop = np.vstack([pop, new]), np.vstack([z_pop, (new - x_mean) / x_std])
                flown_mask = np.concatenate([flown_mask, np.zeros(extra, dtype=bool)])
                mu, u = np.concatenate([mu, np.zeros(extra)]), np.concatenate([u, np.zeros(extra)])
                since_full = refresh  # the new points need a full pass
                continue
            if len(g_flown) >= max_flights:
                break
            m = int(min(batch_size, max_flights - len(g_flown)))
            pick = _pick_batch(u, z_pop, m, u_stop, seed)
            x_flown = np.vstack([x_flown, pop[pick]])
            g_flown = np.concatenate([g_flown, run(pop[pick])])
            flown_mask[pick] = True
        cov = _mc_cov(pf, len(pop))
        return ActiveLearningResult(
            pf,
            cov,
            len(g_flown),
            len(pop),
            converged,
            x_flown,
            g_flown,
            tuple(history),
            gp,
            x_mean,
            x_std,
        )
