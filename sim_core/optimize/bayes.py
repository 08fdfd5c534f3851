"""Bayesian optimisation (thesis Alg. 3.5) with ``bayesian-optimization``, rebuilt from history.

Each call builds a fresh :class:`bayes_opt.BayesianOptimization` over the unit cube of the free
variables, registers every finished evaluation (target = −objective, since the package
maximises; failures carry :func:`~.problem.failure_value`) and asks it ``n`` times for the
maximum of expected improvement (Eq. 3.180). Nothing persists between calls
(docs/references.md §4.1: rebuilding avoids stale dummies of failed runs and the package's
constrained/categorical limits); the package's random state is seeded from (seed,
len(history), len(pending)), so the same history and seed give the same proposals.

Designs in flight (``pending``) and those already chosen for this batch are told to the model
before the next suggestion, so a batch never repeats itself:

* ``liar="kriging"`` (default, *kriging believer*): each is registered at the model's own
  predicted mean, which leaves the mean unchanged and removes the variance there;
* ``liar="mean" | "min" | "max"``: the package's ``ConstantLiar`` dummies at that statistic of
  the observed targets (docs/references.md §4.1).

In both cases the GP hyperparameters are fitted once, to the real evaluations only, and then
frozen: refitting them with invented observations (a "mean" dummy next to the real optimum)
drove the length scales down and made batches of 4 on Branin need many more evaluations.

Before the model: until ``n_initial`` designs are known (finished or pending), proposals come
from a space-filling design (:meth:`~.problem.Space.sample`: ``space.initial`` then scrambled
Sobol points); the model is used once at least ``max(3, dim + 1)`` finished evaluations with
finite objectives exist (until then the Sobol sequence continues).

Guarantees and choices:

* no proposal lies within ``min_separation`` (unit coordinates, default 1e-4) of a finished,
  pending or already-proposed design; should the acquisition's optimum land there, the
  proposal is replaced by the candidate of a seeded Sobol set farthest from all known points;
* discrete and integer variables are searched as continuous and rounded to the nearest
  allowed value before the separation check (the rounded point is what is told to the model);
* the surrogate is the package's Gaussian process (Matérn 5/2, normalised targets, 5
  optimiser restarts) but with one length scale per variable (``ard=True``);
* ``transform`` changes what the model sees: ``"none"`` the objective; ``"log"``
  log(f − f_min + δ) with δ = ``log_offset``·(max f − min f), which stops the huge values of
  badly violated square penalties from flattening the model where the optimum is (needed on
  the rocket problem, harmful on Branin); ``"rank"`` normal quantiles of the ranks.
* BLAS runs single-threaded during a proposal (``blas_threads``): the matrices are small and
  threads on a busy machine made proposals several times slower.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from bayes_opt import BayesianOptimization, acquisition
from scipy.stats import norm, qmc, rankdata
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import Matern
from threadpoolctl import threadpool_limits

from .problem import (
    Design,
    DesignIndex,
    Evaluation,
    Space,
    if_unseen,
    known_designs,
    objective_values,
)

__all__ = ["BayesOptions", "propose"]


@dataclass(frozen=True)
class BayesOptions:
    """Tuning of the Bayesian optimiser (module docstring)."""

    n_initial: int | None = None  # space-filling points first; default 2·dim + 3
    xi: float = 0.01  # EI exploration margin, in (transformed) objective units
    liar: str = "kriging"  # "kriging" (believer) or a ConstantLiar strategy: "mean", "min", "max"
    min_separation: float = 1e-4  # unit coordinates
    transform: str = "none"  # "none", "log" or "rank"
    log_offset: float = 0.01  # δ of the log transform, as a fraction of max(f) − min(f)
    ard: bool = True
    length_scale_bounds: tuple[float, float] = (1e-5, 1e5)  # unit coordinates (sklearn's)
    blas_threads: int | None = 1  # the model's matrices are small: threads only add overhead


def _initial_count(space: Space, opts: BayesOptions) -> int:
    return opts.n_initial if opts.n_initial is not None else 2 * space.dim + 3


def _targets(history: Sequence[Evaluation], transform: str, offset: float) -> np.ndarray:
    f = objective_values(history)
    if transform == "log":
        delta = max(1e-9, offset * float(f.max() - f.min()))
        return -np.log(f - f.min() + delta)
    if transform == "rank":
        # Gaussian copula: ranks mapped to normal quantiles, ties share their mean rank.
        return -norm.ppf((rankdata(f) - 0.5) / f.size)
    if transform != "none":
        raise ValueError(f"unknown transform {transform!r}")
    return -f


def _farthest(space: Space, index: DesignIndex, seed: int, salt: int) -> Design:
    """The seeded Sobol candidate (snapped) farthest from every known design."""
    cand = qmc.Sobol(space.dim, scramble=True, seed=np.random.default_rng([seed, 0xFA, salt]))
    best, best_d = None, -1.0
    for u in cand.random_base2(10):
        d = space.from_unit(u)
        dist = index.min_distance(space.to_unit(d))
        if dist > best_d:
            best, best_d = d, dist
    assert best is not None
    return best


def propose(
    history: Sequence[Evaluation],
    pending: Sequence[Mapping[str, float]],
    n: int,
    seed: int,
    space: Space,
    *,
    options: BayesOptions | None = None,
) -> list[Design]:
    """``n`` new designs (unit-cube EI maxima with constant-liar dummies; module docstring)."""
    opts = options or BayesOptions()
    if opts.blas_threads is None:
        return _propose(history, pending, n, seed, space, opts)
    # On a busy machine, multi-threaded BLAS on matrices this small is several times slower.
    with threadpool_limits(limits=opts.blas_threads):
        return _propose(history, pending, n, seed, space, opts)


def _propose(
    history: Sequence[Evaluation],
    pending: Sequence[Mapping[str, float]],
    n: int,
    seed: int,
    space: Space,
    opts: BayesOptions,
) -> list[Design]:
    index, _ = known_designs(space, history, pending)
    if n <= 0:
        return []
    if space.dim == 0:
        return if_unseen(index, space.from_unit([]), n)

    out: list[Design] = []

    def take(d: Design) -> None:
        out.append(d)
        index.add(d, -1)

    n_init = _initial_count(space, opts)
    n_known = len(history) + len(pending)
    for d in space.sample(n_init, seed):
        # Fill the space only until n_init designs are known (a warm start may bring its own).
        if len(out) >= n or n_known + len(out) >= n_init:
            break
        if d not in index:
            take(d)
    n_ok = sum(e.ok for e in history)
    if len(out) < n and n_ok < max(3, space.dim + 1):
        # Not enough data for a model: keep filling the space (the Sobol sequence continues).
        extra = space.sample(n_init + len(history) + len(pending) + n, seed)[n_init:]
        for d in extra:
            if len(out) < n and d not in index:
                take(d)
    if len(out) >= n:
        return out

    state = np.random.SeedSequence([seed & 0xFFFFFFFF, len(history), len(pending)])
    rs = np.random.RandomState(state.generate_state(1)[0])
    names = [f"x{i:03d}" for i in range(space.dim)]  # zero-padded: the package may sort keys
    units = np.array([np.clip(space.to_unit(e.design), 0.0, 1.0) for e in history])
    targets = _targets(history, opts.transform, opts.log_offset)

    # Hyperparameters come from the real evaluations only and are then frozen: refitting them
    # with lies in the data (a point "observed" at the mean next to the real optimum) drives
    # the length scales down and wrecks the batch (measured on Branin, batches of 4).
    kernel = Matern(
        length_scale=np.full(space.dim, 0.3) if opts.ard else 0.3,
        length_scale_bounds=opts.length_scale_bounds,
        nu=2.5,
    )
    gp = GaussianProcessRegressor(
        kernel=kernel, alpha=1e-6, normalize_y=True, n_restarts_optimizer=5, random_state=rs
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # sklearn's convergence chatter on tiny data
        gp.fit(units, targets)

    base = acquisition.ExpectedImprovement(xi=opts.xi)
    believer = opts.liar == "kriging"
    acq = base if believer else acquisition.ConstantLiar(base, strategy=opts.liar)
    opt = BayesianOptimization(
        f=None,
        pbounds={k: (0.0, 1.0) for k in names},
        acquisition_function=acq,
        random_state=rs,
        verbose=0,
        allow_duplicate_points=True,
    )
    opt.set_gp_params(kernel=gp.kernel_, optimizer=None)
    for u, y in zip(units, targets, strict=True):
        opt.register(params=dict(zip(names, u, strict=True)), target=float(y))

    def as_array(d: Mapping[str, float]) -> np.ndarray:
        u = np.clip(space.to_unit(d), 0.0, 1.0)
        return opt.space.params_to_array(dict(zip(names, u, strict=True)))

    def lie(d: Mapping[str, float]) -> None:
        """Tell the model about a design in flight (kriging believer: its own prediction)."""
        x = as_array(d)
        if believer:
            opt.register(params=x, target=float(gp.predict(x.reshape(1, -1))[0]))
        else:
            acq.dummies.append(x)  # type: ignore[union-attr]

    for d in [*pending, *out]:
        lie(d)
    while len(out) < n:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            raw = opt.suggest()
        u = np.array([raw[k] for k in names], dtype=float)
        d = space.from_unit(u)
        if index.min_distance(space.to_unit(d)) < opts.min_separation:
            d = _farthest(space, index, seed, len(history) + len(pending) + len(out))
        if not believer:
            acq.dummies.pop()  # type: ignore[union-attr]  # replaced by the point to be flown
        lie(d)
        take(d)
    return out
